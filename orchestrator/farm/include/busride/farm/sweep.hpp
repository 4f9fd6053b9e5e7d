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
#include <filesystem>
#include <functional>
#include <memory>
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
  virtual pid_t launch(const study_scenario& cell, const std::filesystem::path& dir, int worker,
                       bool timeseries) = 0;
};

std::unique_ptr<scenario_executor> make_in_process_executor();

struct dds_executor_options {
  std::filesystem::path busride;  // the busride executable
  std::string vendor;             // --dds value; empty = the run command's default
  bool secure = false;            // `busride run --secure`: DDS Security, credentials per run
  int workers = 1;                // one distinct safe domain id per worker slot
  std::uint64_t domain_seed = 0;  // 0 = from the pid (two sweeps on a host get other domains)
  // --grant-window of one-way scenarios (steps granted ahead, results identical, ~4x faster at
  // 16 than strict lockstep); 0 = the run command's default. Two-way runs keep the default.
  int grant_window = 16;
  // Environment of the children on top of this process's: by default the loopback-only
  // profiles of configs/dds (CYCLONEDDS_URI, FASTRTPS/FASTDDS_DEFAULT_PROFILES_FILE).
  std::vector<std::pair<std::string, std::string>> environment;
  // Further options of every `busride run` (e.g. calibrate's --floor-from-csv REC --floor-seat S).
  std::vector<std::string> extra_arguments;
};
std::unique_ptr<scenario_executor> make_dds_executor(const dds_executor_options& options);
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
