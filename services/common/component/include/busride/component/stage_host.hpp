#pragma once
// One host for every stage that runs as a component process of a distributed run. It subscribes
// each input port of the stage on the port's DDS topic and publishes the output ports it is told
// to, waits for a step's grant and inputs, steps the stage through its interface (initialize at
// step 0, do_step over [t_k-1, t_k] after), reports the step, and at the end sends the stage's
// finish() figures as metrics. A kind adds only a declaration (stage_process): its stage, which
// outputs travel and how. The host knows the topics' layouts, no physics
// (docs/time-and-lockstep.md).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "busride/dds/transport.hpp"
#include "busride/runtime/lockstep.hpp"
#include "busride/scenario/run_setup.hpp"
#include "busride/stage/stage.hpp"

namespace busride::component {

// The name of the metric sample that probes the metric path (never a figure of the run).
inline constexpr const char* probe_metric_name = "probe";

// How one output port of the stage travels.
struct output_flow {
  std::string topic;  // the stage's output port on this topic (stage::topic)
  // A per-seat port: the seats it publishes (none is allowed: a sensor may stand in for every
  // seat, and the writer still takes part); nullopt: every seat.
  std::optional<std::vector<std::string>> items;
  std::string source;            // the samples' source name ("vehicle", "occupant:<model>")
  common::step_index batch = 1;  // the most steps per sample
  // Written before the step is reported: the port is on the way of the next step (a floor, a
  // wheel input). Else after the report: a sink's topic, or a feedback whose report is the longer
  // way round (the occupant's seat force).
  bool before_report = true;
  // What a part-filled batch holds goes out before the host waits, so no reader waits for a step
  // that is computed (a sinks-only topic keeps filling its batch instead).
  bool flush_before_wait = true;
};

struct stage_process {
  std::unique_ptr<stage::stage> stage;
  std::vector<output_flow> outputs;  // in the order they are written; other ports stay home
  // A source that depends on nothing but the scenario (a simulated road) runs this many steps
  // ahead of the grant (component_runtime::set_lead); 0: it follows the grant.
  common::step_index lead = 0;
  bool publishes_metrics = false;  // finish()'s rows go out on the metric topic
};

// Runs `process` in the assigned run `d` until the run's shutdown. Throws runtime::run_failure
// when the run fails, common::input_error for a malformed sample.
void run_stage(dds::participant& p, runtime::component_runtime& rt,
               const common::distributed_setup& d, stage_process process);
// Runs several stages in one process (`busride run --colocate`), in chain order: stages that
// feed each other hand their values over directly, as in the in-process chain (the same holds),
// and every declared output still goes out on its topic for the readers elsewhere. The process
// reports its steps as the last of its stages would.
void run_stages(dds::participant& p, runtime::component_runtime& rt,
                const common::distributed_setup& d, std::vector<stage_process> processes);

}  // namespace busride::component
