#pragma once
// Warm component pools (issue 32): one orchestrator participant and one set of component
// processes (`busride component KIND --pool NAME`) that run scenario after scenario. Each
// scenario is a run of its own (a new run id "<pool>.<n>", its own lockstep runtime, stages set up
// and initialized again) on the participants every process has long discovered, and on the
// readers and writers the first run made and every run takes back (dds::participant::
// keep_endpoints): no process is spawned, no participant or endpoint created and nothing
// discovered per scenario, and a run on the endpoints and matches of the one before skips the
// probe handshake (runtime::endpoint_marks). The processes are replaced when a scenario needs other
// ones (another vendor, another occupant FMU, other components), and after a failed run (a dead
// process, a lost lease, an error): a pool never carries the state a failure left into the next
// run.
#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "busride/distributed/distributed.hpp"
#include "busride/distributed/process.hpp"
#include "busride/farm/sweep.hpp"

namespace busride::orchestration {

struct pool_options {
  std::string name = "pool";                  // the prefix of its participant groups and run ids
  int domain = 0;                             // the pool's own domain (a sweep: its worker's)
  std::map<std::string, dds::vendor> vendor;  // kind (or "orchestrator") → vendor
  dds::vendor default_vendor = dds::vendor::fast;
  std::string executable = "/proc/self/exe";  // spawned as `<exe> component KIND --pool ...`
  runtime::timeouts timeouts{};
  // The folder where each component process writes its output (<id>.log, truncated when a new
  // set of processes starts); empty: inherited.
  std::filesystem::path log_dir;
};

class component_pool {
 public:
  explicit component_pool(pool_options options);
  ~component_pool();
  component_pool(const component_pool&) = delete;
  component_pool& operator=(const component_pool&) = delete;

  // Runs one scenario on the pool, starting (or replacing) its processes first when they are
  // not the ones `setup` needs or one of them has exited. Throws as run_distributed does; after
  // a failure the next run starts a new set of processes. Live sensors, output sinks, real time,
  // DDS Security and other networks than loopback are refused (common::input_error).
  run_result run(const distributed_setup& setup, timeseries_sink* series = nullptr,
                 config::RunSummary* summary = nullptr);

  // The component processes running now: component id → pid.
  std::map<std::string, pid_t> pids() const { return children_.pids(); }
  // How many sets of processes it has started, and runs it has made.
  std::uint64_t generations() const { return generation_; }
  std::uint64_t runs() const { return runs_; }
  // Ends its processes (the next run starts new ones).
  void stop();

 private:
  void restart(const std::vector<std::vector<std::string>>& argv,
               const std::vector<std::string>& ids, dds::vendor orchestrator);
  pool_options o_;
  child_processes children_;
  std::unique_ptr<dds::participant> p_;
  std::string group_;  // "<name>-g<generation>": the current set's participant group
  std::string key_;    // what the current set was started for
  std::uint64_t generation_ = 0, runs_ = 0;
  std::optional<runtime::endpoint_marks> last_run_;  // its participant after its last good run
};

// The sweep's DDS executor on warm pools: each worker slot keeps a pool in a process of its own
// (forked from the sweep, in the worker's domain) and runs its scenarios on it one after the
// other, writing what `busride run` writes into the scenario's folder. A pool process that dies is
// started again for the next scenario.
std::unique_ptr<scenario_executor> make_pool_executor(const dds_executor_options& options);

}  // namespace busride::orchestration
