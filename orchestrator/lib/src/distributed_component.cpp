// `busride component KIND`: one process of a distributed run.
#include <spdlog/spdlog.h>

#include "busride/common/error.hpp"
#include "busride/orchestration/adapters.hpp"
#include "busride/orchestration/distributed.hpp"

namespace busride::orchestration {

void run_component(const component_options& o) {
  static const std::vector<std::string> kinds{"road", "vehicle", "occupant", "evaluator", "sensor"};
  if (std::find(kinds.begin(), kinds.end(), o.kind) == kinds.end())
    throw common::input_error(
        "component kind",
        "unknown '" + o.kind + "' (road | vehicle | occupant | evaluator | sensor)");
  if (o.run.empty()) throw common::input_error("--run", "a run id is required");
  if (o.kind == "sensor" && (o.csv.empty() || o.seat.empty()))
    throw common::input_error("component sensor", "needs --csv FILE and --seat ID");
  const std::string id = !o.id.empty() ? o.id : o.kind == "sensor" ? "sensor-" + o.seat : o.kind;

  auto p = dds::make_participant(o.vendor, o.domain, runtime::participant_name(id, o.run));
  runtime::component_runtime rt(*p, id, o.kind, o.run, o.timeouts);
  try {
    const auto a = rt.wait_assignment();
    const auto d = from_config_text(a.config_text, "scenario assignment of run '" + o.run + "'");
    spdlog::debug("{}: run {} on domain {} ({}), {} steps", id, o.run, o.domain,
                  dds::to_string(o.vendor), d.s.steps());
    if (o.kind == "road")
      adapter::road(*p, rt, d);
    else if (o.kind == "vehicle")
      adapter::vehicle(*p, rt, d);
    else if (o.kind == "occupant")
      adapter::occupant(*p, rt, d);
    else if (o.kind == "evaluator")
      adapter::evaluator(*p, rt, d);
    else
      adapter::sensor(*p, rt, d, o);
  } catch (const std::exception& e) {
    rt.fail(e.what());
    throw;
  }
}

}  // namespace busride::orchestration
