#pragma once
// The vehicle process of a distributed run (`busride component vehicle`): the DDS side of the
// vehicle stage, run inside the component host (busride/component/component_host.hpp).
#include "busride/scenario/run_setup.hpp"
#include "busride/dds/transport.hpp"
#include "busride/runtime/lockstep.hpp"

namespace busride::vehicle {

// Runs the vehicle of the assigned run until its shutdown. Throws common::input_error for bad
// input and runtime::run_failure when the run fails.
void run_vehicle_component(dds::participant& p, runtime::component_runtime& rt,
                           const common::distributed_setup& d);

}  // namespace busride::vehicle
