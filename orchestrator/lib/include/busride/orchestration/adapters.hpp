#pragma once
// The process adapters: one DDS component process of a run (`busride component KIND`). Each
// reads the scenario from the run's ScenarioAssignment and calls the same stage objects as
// run_in_process (chain.hpp), so the distributed run repeats its arithmetic exactly.
#include <string>

#include "busride/dds/transport.hpp"
#include "busride/runtime/lockstep.hpp"

namespace busride::orchestration {

struct component_options {
  std::string kind;  // road | vehicle | occupant | evaluator | sensor
  std::string id;    // empty: the kind (sensor: "sensor-<seat>")
  std::string run;
  int domain = 0;
  dds::vendor vendor = dds::vendor::fast;
  std::string csv;     // sensor: recorded floor acceleration
  std::string seat;    // sensor: the seat it stands in for
  std::string column;  // sensor: CSV column (empty: "<seat>.floor.acc_z" or the only z channel)
  runtime::timeouts timeouts{};
};

// Runs the component until the run's shutdown. Throws common::input_error for bad input
// and runtime::run_failure (after reporting it) when the run fails.
void run_component(const component_options& options);

struct distributed_setup;
namespace adapter {
// The bodies of the component kinds, on an already started participant and runtime.
void road(dds::participant& p, runtime::component_runtime& rt, const distributed_setup& d);
void vehicle(dds::participant& p, runtime::component_runtime& rt, const distributed_setup& d);
void occupant(dds::participant& p, runtime::component_runtime& rt, const distributed_setup& d);
void evaluator(dds::participant& p, runtime::component_runtime& rt, const distributed_setup& d);
void sensor(dds::participant& p, runtime::component_runtime& rt, const distributed_setup& d,
            const component_options& o);
}  // namespace adapter

}  // namespace busride::orchestration
