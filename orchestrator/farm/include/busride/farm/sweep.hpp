#pragma once
// Parallel, resumable, shardable sweeps over the scenarios of a study.
//
// Every scenario runs as a child process (its own process group, so an interrupt kills the
// whole set of component processes) writing into out/scenarios/.tmp-<id>-<pid>/; when it
// succeeds the folder is renamed to out/scenarios/<id>/ — a rename is atomic, so a scenario is
// either finished with all its files or absent. A rerun skips finished scenarios.
//
// Executors (how one scenario runs):
//   in-process  fork; the child runs the chain and the evaluator in memory (the baseline)
//   dds         `busride run --scenario F --out D --domain N [--dds V] [--timeseries]`: the
//               component processes of one worker talk over DDS in that worker's own domain,
//               with the loopback-only profiles passed explicitly in the environment.
#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "busride/farm/results.hpp"
#include "busride/farm/study.hpp"

namespace busride::orchestration {

// Part i of N (1-based): scenarios i-1, i-1+N, i-1+2N, ... of the study's expansion order.
struct shard {
  int index = 1;
  int count = 1;
};
shard parse_shard(const std::string& text);  // "i/N"; throws common::input_error
std::vector<std::size_t> shard_selection(std::size_t scenarios, shard part);

// Runs the scenario in this process and writes dir/{scenario.textproto,metrics.csv} (and
// timeseries.csv when asked). The reference path, used by the in-process executor's children.
void run_scenario_here(const study_scenario& cell, const std::filesystem::path& dir,
                       bool timeseries);

class scenario_executor {
 public:
  virtual ~scenario_executor() = default;
  virtual std::string name() const = 0;
  // Starts the scenario in a child process (a new process group) writing into `dir`, which
  // exists and is empty; `worker` is the slot in [0, workers). Returns the child's pid.
  // (An executor that runs its scenarios otherwise overrides start, poll and stop instead.)
  virtual pid_t launch(const study_scenario& cell, const std::filesystem::path& dir, int worker,
                       bool timeseries);
  // How the sweep drives a scenario; by default as the child process launch() returns.
  // start: the scenario begins on `worker` (idle). poll: nullopt while it runs; once it has
  // ended, "" when it succeeded (its files are then checked) or what went wrong.
  virtual void start(const study_scenario& cell, const std::filesystem::path& dir, int worker,
                     bool timeseries);
  virtual std::optional<std::string> poll(int worker);
  // Ends the scenarios still running on `workers` (an interrupted sweep): SIGTERM, then SIGKILL
  // after grace_s.
  virtual void stop(const std::vector<int>& workers, double grace_s);

 private:
  std::map<int, pid_t> pids_;  // worker → the child process of its scenario
};

// What a scenario's run leaves for the sweep's timing (timing.textproto, summary.json): the
// CLOCK_MONOTONIC time of its first step and the seconds from there to its last step, in
// dir/stepping.txt ("<ns> <s>").
void write_stepping_file(const std::filesystem::path& dir,
                         std::chrono::steady_clock::time_point first_step, double stepping_s);

std::unique_ptr<scenario_executor> make_in_process_executor();

struct dds_executor_options {
  std::filesystem::path busride;  // the busride executable
  std::string vendor;             // --dds value; empty = the run command's default
  bool secure = false;            // `busride run --secure`: DDS Security, credentials per run
  int workers = 1;                // one distinct safe domain id per worker slot
  std::uint64_t domain_seed = 0;  // 0 = from the pid (two sweeps on a host get other domains)
  // --grant-window of one-way scenarios (steps granted ahead; the results are the same at any
  // window; default_grant_window(vendor)). 0 = the run command's default. Two-way runs keep the
  // default.
  int grant_window = 256;
  // Environment of the children on top of this process's: by default the loopback-only
  // profiles of configs/dds (CYCLONEDDS_URI, FASTRTPS/FASTDDS_DEFAULT_PROFILES_FILE).
  std::vector<std::pair<std::string, std::string>> environment;
  // Further options of every `busride run` (e.g. calibrate's --floor-from-csv REC --floor-seat S).
  std::vector<std::string> extra_arguments;
  // Stages run together in one process, each group as `busride run --colocate` takes it
  // ("road,vehicle,occupant,evaluator"). Empty on a pool (make_pool_executor): its four stages
  // share one process (pool_colocation), unless `separate` or the runs replay a recorded floor.
  std::vector<std::string> colocate;
  bool separate = false;  // `sweep --colocate none`: a pool's stages each in a process of its own
};
// What a pool co-locates when told nothing (issue 32): every stage of a scenario in one host
// process. Its runs give the bytes of separate processes (the stages hand each other the same
// values in the same order, as `busride simulate` does) at a fraction of the messages; the
// sweep's one vendor serves all of them, and a pool refuses what would need them apart (live
// sensors, output sinks, real time).
inline constexpr const char* pool_colocation = "road,vehicle,occupant,evaluator";
std::unique_ptr<scenario_executor> make_dds_executor(const dds_executor_options& options);
// The grant window of a sweep's one-way scenarios with this --dds vendor (empty: Fast DDS): 256
// for Fast DDS (the default study on its pools on 2 cores took half the wall time of 16, measured
// side by side; 4096 stalled, 4x slower than 256); 16 for Cyclone, whose writers hold at most a
// 512 kB high watermark unacknowledged (dds.md) and a 29-seat scenario's body responses of 256
// steps are about that much.
int default_grant_window(const std::string& vendor);
// The loopback-only profile variables for child processes.
std::vector<std::pair<std::string, std::string>> loopback_dds_environment();
// Distinct safe DDS domain ids, one per worker.
std::vector<int> worker_domains(int workers, std::uint64_t seed);

struct sweep_progress {
  std::size_t total = 0;    // scenarios of this run (after sharding)
  std::size_t done = 0;     // finished, including those skipped as already done
  std::size_t skipped = 0;  // finished before this run
  std::size_t failed = 0;
  std::size_t running = 0;
  double elapsed_s = 0;
  double eta_s = -1;     // < 0 while unknown
  std::string last;      // id of the scenario that just finished
  bool last_ok = false;  // it finished with its results (not failed, not retried)
  int workers = 1;
  std::vector<std::size_t> worker_done;     // scenarios each worker slot finished in this run
  std::vector<std::string> worker_running;  // the id each worker slot runs now ("": idle)
};

struct sweep_options {
  std::filesystem::path out;
  int workers = 1;
  shard part;
  bool all_timeseries = false;  // time series of every scenario, not just the report's
  bool report = true;           // write report.html (with plots) at the end
  std::function<void(const sweep_progress&)> on_progress;
  std::function<void(const sweep_progress&)> on_launch;  // scenarios were just started
  std::function<void(const std::string&)> on_retry;      // "id: reason" of a scenario run again
  const std::atomic<bool>* stop = nullptr;               // set (e.g. by SIGINT) to stop cleanly
  double kill_grace_s = 3.0;                             // SIGTERM, then SIGKILL after this long
  int retries = 1;  // a failed scenario is run again this many times (e.g. a lost DDS lease)
};

struct sweep_outcome {
  std::size_t selected = 0, skipped = 0, ran = 0, failed = 0, retried = 0;
  bool interrupted = false;
  double wall_s = 0;
  std::vector<std::string> failures;  // "id: reason"
  config::Results results;
};

sweep_outcome run_sweep(const study& st, scenario_executor& executor, const sweep_options& options);

// Writes results.csv, summary.json (and the report) of every finished scenario in `layout`.
config::Results write_outputs(const study& st, const results_layout& layout,
                              const std::vector<std::size_t>& selection, bool report);

// `busride merge`: gathers the scenario folders of several (shard) output folders of the same
// study into `out` and writes the combined outputs. Throws common::input_error when the folders
// hold different studies.
config::Results merge_results(const std::vector<std::filesystem::path>& dirs,
                              const std::filesystem::path& out, bool report = true);

}  // namespace busride::orchestration
