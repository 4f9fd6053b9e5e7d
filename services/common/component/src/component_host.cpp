// `busride component KIND`: one process of a distributed run, whatever its kind.
#include "busride/component/component_host.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "busride/common/cpu_affinity.hpp"
#include "busride/common/error.hpp"

namespace busride::component {

namespace {
runtime::pacing pacing_of_one(const std::string& kind) {
  runtime::pacing p;
  // The vehicle reads grants too: the road may lead them (set_lead), the vehicle may not.
  p.reads_grants = kind == "road" || kind == "sensor" || kind == "vehicle";
  p.leads = kind == "road";  // a simulated road leads the grant (road_component.cpp)
  if (kind == "occupant") {
    p.slack = 0;
  } else if (kind == "evaluator" || kind == "sink") {
    p.slack = 64;  // off the critical path of a strict step; bounded, so queues stay finite
    p.report_every = 16;
  } else {
    p.slack = -1;  // road, vehicle, sensor: the occupant cannot be ahead of them
    p.report_every = 64;
  }
  return p;
}
}  // namespace

runtime::pacing pacing_of(const std::string& kind) {
  const auto kinds = common::kinds_of(kind);
  if (kinds.size() == 1) return pacing_of_one(kind);
  // Co-located stages step together: the process reads grants if a stage of it does, never
  // leads (a stage that follows its inputs may not run ahead), and reports as its last stage
  // that bounds the grant would (the occupant: every step; a group that ends upstream of the
  // occupant: never holds the grant back).
  runtime::pacing p;
  p.reads_grants = false;
  p.slack = -1;
  p.report_every = 64;
  for (const auto& k : kinds) {
    const auto one = pacing_of_one(k);
    p.reads_grants = p.reads_grants || one.reads_grants;
    if (one.slack >= 0) p.slack = p.slack < 0 ? one.slack : std::min(p.slack, one.slack);
    p.report_every = std::min(p.report_every, one.report_every);
  }
  return p;
}

common::step_index steps_per_sample(const common::distributed_setup& d) {
  return d.realtime.factor > 0 ? 1 : 16;
}

std::string component_id(const component_options& o) {
  if (!o.id.empty()) return o.id;
  return o.kind == "sensor" ? "sensor-" + o.seat : o.kind;
}

void host_component(const component_options& o, const component_body& body) {
  if (o.run.empty()) throw common::input_error("--run", "a run id is required");
  const std::string id = component_id(o);
  if (o.cpu >= 0) common::pin_to_cpu(o.cpu, "--cpu");  // before the participant's threads exist
  auto p = dds::make_participant(o.vendor, o.domain, runtime::participant_name(id, o.run));
  runtime::component_runtime rt(*p, id, o.kind, o.run, o.timeouts, pacing_of(o.kind));
  try {
    const auto a = rt.wait_assignment();
    const auto d =
        common::decode_run_setup(a.config_text, "scenario assignment of run '" + o.run + "'");
    spdlog::debug("{}: run {} on domain {} ({}), {} steps", id, o.run, o.domain,
                  dds::to_string(o.vendor), d.s.steps());
    runtime::enter_realtime(d.realtime.rt_priority, id);  // issue 25: its threads on SCHED_FIFO
    body(*p, rt, d);
  } catch (const std::exception& e) {
    rt.fail(e.what());
    throw;
  }
}

}  // namespace busride::component
