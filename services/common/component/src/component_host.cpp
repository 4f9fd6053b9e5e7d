// `busride component KIND`: one process of a distributed run, whatever its kind.
#include "busride/component/component_host.hpp"

#include <spdlog/spdlog.h>

#include "busride/common/error.hpp"

namespace busride::component {

std::string component_id(const component_options& o) {
  if (!o.id.empty()) return o.id;
  return o.kind == "sensor" ? "sensor-" + o.seat : o.kind;
}

void host_component(const component_options& o, const component_body& body) {
  if (o.run.empty()) throw common::input_error("--run", "a run id is required");
  const std::string id = component_id(o);
  auto p = dds::make_participant(o.vendor, o.domain, runtime::participant_name(id, o.run));
  runtime::component_runtime rt(*p, id, o.kind, o.run, o.timeouts);
  try {
    const auto a = rt.wait_assignment();
    const auto d =
        common::from_config_text(a.config_text, "scenario assignment of run '" + o.run + "'");
    spdlog::debug("{}: run {} on domain {} ({}), {} steps", id, o.run, o.domain,
                  dds::to_string(o.vendor), d.s.steps());
    body(*p, rt, d);
  } catch (const std::exception& e) {
    rt.fail(e.what());
    throw;
  }
}

}  // namespace busride::component
