#pragma once
// The evaluator process of a distributed run (`busride component evaluator`): the evaluator
// stage as the component host runs it (busride/component/stage_host.hpp).
#include "busride/component/stage_host.hpp"

namespace busride::evaluator {

// The evaluator stage of the assigned run: every seat's body points, the floor of the seats
// where both models run, and the measurement of body sensors beside the model. Its figures go
// out as metrics at the end.
component::stage_process evaluator_process(const common::distributed_setup& d);

}  // namespace busride::evaluator
