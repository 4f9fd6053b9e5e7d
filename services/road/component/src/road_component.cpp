// Road process: publishes the wheel inputs of every granted step (no inputs).
#include "busride/road/road_component.hpp"

#include <algorithm>

#include "busride/component/component_host.hpp"
#include "busride/road/road_stage.hpp"

namespace busride::road {

component::stage_process road_process(const common::distributed_setup& d) {
  component::stage_process p;
  // The road samples the profile under the vehicle's tyres: the orchestrator ships their
  // positions from the vehicle model.
  p.stage = std::make_unique<road_stage>(d.s, contacts_of(d.contacts));
  // A simulated road depends on nothing: it runs ahead of the grant by two batches, so the
  // vehicle always holds the next step's input when its grant comes, and it writes a batch of
  // steps per sample. In real time, where a sink of the road topic must see it on the clock, it
  // writes each step when it is granted. It hears of the grant every lead_grant_stride steps.
  const auto batch = component::steps_per_sample(d);
  if (batch > 1) p.lead = 2 * std::max(batch, runtime::lead_grant_stride);
  p.outputs.push_back({std::string(stage::topic::wheel_input), std::nullopt, "road", batch});
  return p;
}

}  // namespace busride::road
