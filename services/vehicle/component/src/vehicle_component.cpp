// Vehicle process: integrates [t_k, t_k+1] once it holds the wheel inputs of k and k+1 and, in
// two-way coupling, the seat force of t_k of every seat; publishes the floor motion of k+1 of
// every seat it serves in one sample.
#include "busride/vehicle/vehicle_component.hpp"

#include "busride/component/component_host.hpp"
#include "busride/vehicle/vehicle_stage.hpp"

namespace busride::vehicle {

component::stage_process vehicle_process(const common::distributed_setup& d) {
  const auto model = vehicle_model::load(d.s.vehicle);
  component::stage_process p;
  // Two-way, the occupant model coupled at each seat carries its own mass (with_seat_forces):
  // the orchestrator ships it (0 when the vehicle keeps the mass), so no FMU is opened here.
  p.stage =
      std::make_unique<vehicle_stage>(d.s, model, scenario_mounts(d.s, model), d.coupled_mass_kg);
  // The seats whose floor it publishes: a floor sensor stands in for the others.
  std::vector<std::string> served;
  for (const auto& seat : d.s.seats)
    if (!common::floor_from_sensor(d, seat)) served.push_back(seat);
  // Steps computed from inputs already in go out together (up to a batch); what it holds is
  // written before it waits, so the occupant never waits for a step that is computed.
  p.outputs.push_back(
      {std::string(stage::topic::floor_motion), served, "vehicle", component::steps_per_sample(d)});
  return p;
}

}  // namespace busride::vehicle
