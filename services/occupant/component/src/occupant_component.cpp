// Occupant process (all seats of the run): integrates seat i over [t_k, t_k+1] once it holds the
// floor motion of k and k+1 of that seat; publishes the body responses of every modelled seat in
// one sample per step (and their seat forces, two-way).
#include "busride/occupant/occupant_component.hpp"

#include "busride/component/component_host.hpp"
#include "busride/occupant/occupant_stage.hpp"

namespace busride::occupant {

component::stage_process occupant_process(const common::distributed_setup& d) {
  // The seats the model integrates: a body sensor stands in for the others.
  auto modelled = d.s;
  modelled.seats = common::occupant_seats(d);
  component::stage_process p;
  p.stage = std::make_unique<occupant_stage>(modelled, *load_occupant_model(d.s.occupant));
  // Body responses go to sinks only (the evaluator, output devices), which may lag the grant:
  // they travel a batch of steps per sample, and a step is reported done before its batch is
  // written (a batch written before the report made every 16th strict step 100 µs slower). The
  // seat forces of two-way coupling feed the vehicle's next step: one per step, written after the
  // report, which is the longer way to the vehicle's next step (occupant → orchestrator → grant
  // → vehicle) than the seat force (occupant → vehicle).
  if (d.s.coupling_mode == common::coupling::two_way)
    p.outputs.push_back(
        {std::string(stage::topic::seat_force), std::nullopt, "occupant", 1, false});
  p.outputs.push_back({std::string(stage::topic::body_response),
                       {},
                       "occupant:" + d.s.occupant,
                       component::steps_per_sample(d),
                       false,
                       false});
  return p;
}

}  // namespace busride::occupant
