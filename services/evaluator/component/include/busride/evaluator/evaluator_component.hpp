#pragma once
// The evaluator process of a distributed run (`busride component evaluator`): the DDS side of the
// evaluator stage, run inside the component host (busride/component/component_host.hpp).
#include "busride/scenario/run_setup.hpp"
#include "busride/dds/transport.hpp"
#include "busride/runtime/lockstep.hpp"

namespace busride::evaluator {

// Name of the evaluator's probe metric (path sync before the start, see runtime/lockstep.hpp).
inline constexpr const char* probe_metric_name = "probe";

// Runs the evaluator of the assigned run until its shutdown. Throws common::input_error for bad
// input and runtime::run_failure when the run fails.
void run_evaluator_component(dds::participant& p, runtime::component_runtime& rt,
                             const common::distributed_setup& d);

}  // namespace busride::evaluator
