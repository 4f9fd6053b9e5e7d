#pragma once
// The host of one component process of a distributed run (`busride component KIND`): it creates
// the participant and the lockstep runtime, waits for the run's ScenarioAssignment, decodes it
// and hands everything to the component's body (services/<name>/component). A failure of the
// body is reported to the orchestrator (runtime::component_runtime::fail) before it propagates.
// Knows no physics: the bodies do.
#include <cstdint>
#include <functional>
#include <string>

#include "busride/dds/transport.hpp"
#include "busride/runtime/lockstep.hpp"
#include "busride/scenario/run_setup.hpp"

namespace busride::component {

struct component_options {
  std::string kind;  // road | vehicle | occupant | evaluator | sensor
  std::string id;    // empty: the kind (sensor: "sensor-<seat>")
  std::string run;
  // Non-empty: a pooled process (issue 32) that serves run after run on one participant
  // ("<id>@<pool>"): each assignment on the domain whose run id starts with "<pool>." is a run
  // of its own, with the stage set up and initialized again; `run` is then unused.
  std::string pool;
  int domain = 0;
  dds::vendor vendor = dds::vendor::fast;
  std::string csv;     // sensor: recorded floor acceleration
  std::string seat;    // sensor: the seat it stands in for
  std::string column;  // sensor: CSV column (empty: "<seat>.floor.acc_z" or the only z channel)
  runtime::timeouts timeouts{};
  int cpu = -1;  // >= 0: runs on this CPU only (common/cpu_affinity.hpp)
  // A thread of the run's orchestrator (`busride run --colocate-in orchestrator`), not a process
  // of its own: its steps run on its own thread (component_runtime::set_steps_on_own_thread).
  bool in_orchestrator = false;
};

// What a component does once its run is assigned, on an already started participant.
using component_body = std::function<void(dds::participant&, runtime::component_runtime&,
                                          const common::distributed_setup&)>;

// How a component of this kind takes part in the lockstep (runtime::pacing): the road and the
// sensors read step grants (they have no step inputs); the occupant, the end of the chain,
// bounds the grant; the evaluator, a sink, may lag 64 steps; the others follow their inputs.
// The orchestrator and the component process both take it from here.
runtime::pacing pacing_of(const std::string& kind);

// The most steps a component puts in one sample of WheelInput, FloorMotion or BodyResponse: one
// in real time (a sink or device downstream sees every step on the clock), else a batch, so a
// pipelined chain sends a sample per batch instead of per step. Writers on the critical path
// still write what they hold before they wait (component_runtime::poll).
common::step_index steps_per_sample(const common::distributed_setup& d);

// The id a component of these options takes part under (also its participant name).
std::string component_id(const component_options& options);

// Runs `body` until the run's shutdown (a pooled process: for every run assigned to its pool,
// until the orchestrator's participant is gone or a run fails). Throws common::input_error for bad
// options or a bad assignment, and rethrows whatever the body throws after reporting it to the
// orchestrator.
void host_component(const component_options& options, const component_body& body);

// The run ids of a pool: "<pool>.<n>".
std::string pool_run_id(const std::string& pool, std::uint64_t n);

}  // namespace busride::component
