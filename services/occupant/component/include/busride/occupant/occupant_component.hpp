#pragma once
// The occupant process of a distributed run (`busride component occupant`): the DDS side of the
// occupant stage, run inside the component host (busride/component/component_host.hpp).
#include "busride/scenario/run_setup.hpp"
#include "busride/dds/transport.hpp"
#include "busride/runtime/lockstep.hpp"

namespace busride::occupant {

// Runs the occupant of the assigned run until its shutdown. Throws common::input_error for bad
// input and runtime::run_failure when the run fails.
void run_occupant_component(dds::participant& p, runtime::component_runtime& rt,
                            const common::distributed_setup& d);

}  // namespace busride::occupant
