// What each component kind runs once its run is assigned: a stage kind's declaration in the
// generic stage host, co-located stages in one host, a sensor's or a sink's own body. Shared by
// `busride component` (a process of its own) and `busride run --colocate-in orchestrator` (a
// thread of the run's own process).
#include "cli/component_bodies.hpp"

#include "busride/common/error.hpp"
#include "busride/component/stage_host.hpp"
#include "busride/evaluator/evaluator_component.hpp"
#include "busride/occupant/occupant_component.hpp"
#include "busride/road/road_component.hpp"
#include "busride/sensors/output_component.hpp"
#include "busride/sensors/sensor_component.hpp"
#include "busride/vehicle/vehicle_component.hpp"

namespace busride::cli {
namespace {

using declaration = component::stage_process (*)(const common::distributed_setup&);

// A stage's kind runs in the generic stage host: its declaration is all it adds.
declaration declaration_of(const std::string& kind) {
  if (kind == "road") return road::road_process;
  if (kind == "vehicle") return vehicle::vehicle_process;
  if (kind == "occupant") return occupant::occupant_process;
  if (kind == "evaluator") return evaluator::evaluator_process;
  return nullptr;
}

}  // namespace

// `o.kind`: a stage kind, co-located stages joined by '+' in chain order, a sensor or a sink.
component::component_body component_body_of(const component::component_options& o) {
  if (o.kind == "sensor") return sensors::sensor_component(o);
  if (o.kind == "sink") return sensors::run_output_component;
  std::vector<declaration> stages;
  for (const auto& kind : common::kinds_of(o.kind)) {
    stages.push_back(declaration_of(kind));
    if (!stages.back())
      throw common::input_error("component kind",
                                "unknown '" + o.kind +
                                    "' (road | vehicle | occupant | evaluator | sensor | sink, "
                                    "or stages joined by '+')");
  }
  return [process = o.kind, stages](dds::participant& p, runtime::component_runtime& rt,
                                    const common::distributed_setup& d) {
    // Co-located stages (`busride run --colocate`) run in one host, the stages in chain order.
    if (common::process_of(d, common::kinds_of(process).front()) != process) {
      std::string groups;
      for (const auto& g : d.colocate) groups += (groups.empty() ? "" : ", ") + g;
      throw common::input_error("component " + process,
                                "the run does not co-locate these stages (its --colocate: " +
                                    (groups.empty() ? "none" : groups) + ")");
    }
    std::vector<component::stage_process> declared;
    for (const auto declare : stages) declared.push_back(declare(d));
    component::run_stages(p, rt, d, std::move(declared));
  };
}

}  // namespace busride::cli
