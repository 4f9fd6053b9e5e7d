#pragma once
// The occupant process of a distributed run (`busride component occupant`): the occupant stage
// as the component host runs it (busride/component/stage_host.hpp).
#include "busride/component/stage_host.hpp"

namespace busride::occupant {

// The occupant stage of the assigned run (every seat without a body sensor in its place) and
// how its body responses and seat forces travel. Throws common::input_error for a bad model.
component::stage_process occupant_process(const common::distributed_setup& d);

}  // namespace busride::occupant
