// Sweeps: parallel workers, sharding + merge = unsharded, resume without recomputation, SIGINT
// mid-sweep, failures, and the DDS executor against the in-process one.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "busride/chain/chain.hpp"
#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"
#include "busride/evaluator/metrics.hpp"
#include "busride/farm/sweep.hpp"
#include "test_util.hpp"

namespace orch = busride::orchestration;
namespace fs = std::filesystem;
using busride::test::read_file;
using busride::test::temp_dir;
using busride::test::write_file;

namespace {

// Two roads × three speeds = six scenarios of two seats, 2 s each.
std::string small_study(double duration_s = 2.0) {
  return R"(name: "small"
sweeps {
  name: "s"
  roads { name: "wavy" road { sine { amplitude_m: 0.01 wavelength_m: 4 } } }
  roads { name: "pulse" preset: "pulse-bump" }
  speeds_kmh: [20, 40, 60]
  seats: ["front_passenger", "row3"]
  points: ["head", "chest", "thigh"]
  duration_s: )" +
         std::to_string(duration_s) + R"(
  timeseries_speed_kmh: -1
}
)";
}

// A summary.json without its lines of measured times (setup_s, stepping_s).
std::string without_timing(const std::string& json) {
  std::istringstream in(json);
  std::string out, line;
  while (std::getline(in, line))
    if (line.find("\"setup_s\"") == std::string::npos &&
        line.find("\"stepping_s\"") == std::string::npos)
      out += line + "\n";
  return out;
}

orch::study write_and_load(const fs::path& file, const std::string& text) {
  write_file(file, text);
  return orch::load_study(file);
}

orch::sweep_outcome sweep(const orch::study& st, const fs::path& out, int workers,
                          orch::shard part = {}) {
  auto exec = orch::make_in_process_executor();
  orch::sweep_options o;
  o.out = out;
  o.workers = workers;
  o.part = part;
  o.report = false;
  return orch::run_sweep(st, *exec, o);
}

struct file_identity {
  ino_t inode;
  std::int64_t mtime_ns;
  std::string content;
};
file_identity identity(const fs::path& p) {
  struct stat s {};
  ::stat(p.c_str(), &s);
  return {s.st_ino, static_cast<std::int64_t>(s.st_mtim.tv_sec) * 1'000'000'000 + s.st_mtim.tv_nsec,
          read_file(p)};
}

std::vector<std::string> finished_ids(const fs::path& out) {
  std::vector<std::string> ids;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(out / "scenarios", ec)) {
    const auto name = e.path().filename().string();
    if (!name.starts_with(".")) ids.push_back(name);
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

std::size_t count_lines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

}  // namespace

TEST(Sweep, ParallelInProcessSweepEqualsTheDirectChain) {
  temp_dir dir("sweep-direct");
  const auto st = write_and_load(dir.path / "small.textproto", small_study());
  ASSERT_EQ(st.scenarios.size(), 6u);
  const auto outcome = sweep(st, dir.path / "out", 2);
  EXPECT_EQ(outcome.ran, 6u);
  EXPECT_EQ(outcome.failed, 0u);
  EXPECT_FALSE(outcome.interrupted);
  // Header + 6 scenarios × 2 seats × ((3 points + the floor) × 5 metrics + 10 seat surface).
  const auto csv = read_file(dir.path / "out" / "results.csv");
  EXPECT_EQ(count_lines(csv), 1u + 6 * 2 * (4 * 5 + 10));
  EXPECT_NE(csv.find("s.pulse.40kmh,s,pulse,40,county29,source-4dof,row3,pelvis,a_w,"),
            std::string::npos);
  // The worker's figure is the chain's a_w, computed here independently of the sweep.
  const auto* cell = st.find("s.wavy.40kmh");
  const auto series = orch::run_in_process(cell->spec);
  const auto m = busride::evaluator::evaluate_channel(series.column("row3.head.acc_z"), 1000.0,
                                                      busride::evaluator::weighting::wk);
  const auto rows =
      orch::read_metrics_csv(dir.path / "out" / "scenarios" / "s.wavy.40kmh" / "metrics.csv");
  bool found = false;
  for (const auto& r : rows)
    if (r.seat == "row3" && r.point == "head" && r.metric == "a_w") {
      EXPECT_EQ(r.value, m.a_w);
      found = true;
    }
  EXPECT_TRUE(found);
  EXPECT_GT(m.a_w, 0.0);
  const auto json = read_file(dir.path / "out" / "summary.json");
  EXPECT_NE(json.find("\"complete\": 6"), std::string::npos);
  EXPECT_NE(json.find("\"bands\""), std::string::npos);
}

TEST(Sweep, ShardedAndMergedEqualsUnshardedAndRerunSkipsFinished) {
  temp_dir dir("sweep-shard");
  const auto st = write_and_load(dir.path / "small.textproto", small_study());
  sweep(st, dir.path / "all", 2);
  std::vector<fs::path> parts;
  for (int i = 1; i <= 3; ++i) {
    parts.push_back(dir.path / ("part" + std::to_string(i)));
    const auto o = sweep(st, parts.back(), 1, {i, 3});
    EXPECT_EQ(o.selected, 2u);
    EXPECT_EQ(o.ran, 2u);
  }
  // A shard alone reports only its own scenarios.
  EXPECT_EQ(count_lines(read_file(parts[0] / "results.csv")), 1u + 2 * 2 * (4 * 5 + 10));
  const auto merged = orch::merge_results(parts, dir.path / "merged", false);
  EXPECT_EQ(merged.complete(), 6u);
  EXPECT_EQ(merged.missing_size(), 0);
  EXPECT_EQ(read_file(dir.path / "merged" / "results.csv"),
            read_file(dir.path / "all" / "results.csv"));
  // The same summary but for the times measured (each scenario's set-up and stepping seconds,
  // which the shards measured in runs of their own).
  const auto merged_json = read_file(dir.path / "merged" / "summary.json");
  EXPECT_NE(merged_json.find("\"setup_s\""), std::string::npos);
  EXPECT_EQ(without_timing(merged_json),
            without_timing(read_file(dir.path / "all" / "summary.json")));

  // A merge of only two shards says what is missing.
  const auto partial = orch::merge_results({parts[0], parts[1]}, dir.path / "partial", false);
  EXPECT_EQ(partial.complete(), 4u);
  EXPECT_EQ(partial.missing_size(), 2);

  // Rerun: nothing is recomputed, the files are not even rewritten.
  const auto before = identity(dir.path / "all" / "scenarios" / "s.pulse.60kmh" / "metrics.csv");
  const auto again = sweep(st, dir.path / "all", 2);
  EXPECT_EQ(again.skipped, 6u);
  EXPECT_EQ(again.ran, 0u);
  const auto after = identity(dir.path / "all" / "scenarios" / "s.pulse.60kmh" / "metrics.csv");
  EXPECT_EQ(before.inode, after.inode);
  EXPECT_EQ(before.mtime_ns, after.mtime_ns);
  EXPECT_EQ(before.content, after.content);

  // A changed configuration is recomputed, never mixed with the old results.
  const auto changed = write_and_load(dir.path / "small.textproto", small_study(1.5));
  const auto redo = sweep(changed, dir.path / "all", 2);
  EXPECT_EQ(redo.skipped, 0u);
  EXPECT_EQ(redo.ran, 6u);
  EXPECT_NE(read_file(dir.path / "all" / "scenarios" / "s.pulse.60kmh" / "metrics.csv"),
            before.content);

  // Shards of different studies do not merge.
  try {
    orch::merge_results({parts[0], dir.path / "all"}, dir.path / "bad", false);
    FAIL() << "merged different studies";
  } catch (const busride::common::input_error& e) {
    EXPECT_NE(std::string(e.what()).find("different study"), std::string::npos) << e.what();
  }
}

TEST(Sweep, AFailingScenarioIsReportedAndLeavesNoFolder) {
  temp_dir dir("sweep-fail");
  const auto st = write_and_load(dir.path / "small.textproto", small_study());
  orch::dds_executor_options d;
  d.busride = "/bin/false";  // exits 1 whatever it is given
  auto exec = orch::make_dds_executor(d);
  orch::sweep_options o;
  o.out = dir.path / "out";
  o.workers = 2;
  o.report = false;
  const auto outcome = orch::run_sweep(st, *exec, o);
  EXPECT_EQ(outcome.failed, 6u);
  EXPECT_EQ(outcome.ran, 0u);
  ASSERT_EQ(outcome.failures.size(), 6u);
  EXPECT_NE(outcome.failures[0].find("exit code 1"), std::string::npos) << outcome.failures[0];
  EXPECT_TRUE(finished_ids(o.out).empty());
  EXPECT_EQ(outcome.results.missing_size(), 6);
}

// Fails every scenario's first attempt (a stand-in for a DDS lease lost on a loaded machine).
class flaky_executor final : public orch::scenario_executor {
 public:
  std::string name() const override { return "flaky"; }
  pid_t launch(const orch::study_scenario& cell, const fs::path& dir, int worker,
               bool timeseries) override {
    if (seen_.insert(cell.spec.id).second) {
      const pid_t pid = ::fork();
      if (pid == 0) ::_exit(3);
      return pid;
    }
    return inner_->launch(cell, dir, worker, timeseries);
  }

 private:
  std::set<std::string> seen_;
  std::unique_ptr<orch::scenario_executor> inner_ = orch::make_in_process_executor();
};

TEST(Sweep, AFailedScenarioIsRetried) {
  temp_dir dir("sweep-retry");
  const auto st = write_and_load(dir.path / "small.textproto", small_study(1.0));
  for (int retries : {1, 0}) {
    flaky_executor exec;
    orch::sweep_options o;
    o.out = dir.path / ("out" + std::to_string(retries));
    o.workers = 2;
    o.report = false;
    o.retries = retries;
    const auto outcome = orch::run_sweep(st, exec, o);
    EXPECT_EQ(outcome.retried, retries ? 6u : 0u);
    EXPECT_EQ(outcome.ran, retries ? 6u : 0u);
    EXPECT_EQ(outcome.failed, retries ? 0u : 6u);
    if (!retries) {
      EXPECT_NE(outcome.failures.at(0).find("exit code 3"), std::string::npos);
    }
  }
}

// Runs every scenario in this process, but the scenarios named in `child_blocked` cannot write
// their own metrics.csv (a non-empty folder stands where it goes, as a vanished or full disk
// makes the write fail in the scenario's process), and those in `parent_blocked` finish (run to
// the end before launch returns a process that exits with the scenario's status) but the sweep
// then cannot write their finished marker (scenario.textproto) into the scenario's folder.
class blocking_executor final : public orch::scenario_executor {
 public:
  std::set<std::string> child_blocked, parent_blocked;
  std::string name() const override { return "blocking"; }
  pid_t launch(const orch::study_scenario& cell, const fs::path& dir, int worker,
               bool timeseries) override {
    if (child_blocked.count(cell.spec.id)) fs::create_directories(dir / "metrics.csv" / "blocker");
    const pid_t pid = inner_->launch(cell, dir, worker, timeseries);
    if (!parent_blocked.count(cell.spec.id)) return pid;
    int status = 0;
    ::waitpid(pid, &status, 0);
    fs::remove(dir / "scenario.textproto");
    fs::create_directories(dir / "scenario.textproto" / "blocker");
    const pid_t done = ::fork();
    if (done == 0) ::_exit(WIFEXITED(status) ? WEXITSTATUS(status) : 1);
    return done;
  }

 private:
  std::unique_ptr<orch::scenario_executor> inner_ = orch::make_in_process_executor();
};

// Issue 14: a scenario whose results cannot be written fails by name; every other scenario is
// finished and kept, and a rerun computes only the blocked ones.
TEST(Sweep, KeepsEveryFinishedScenarioAndNamesTheOneThatCouldNotBeWritten) {
  temp_dir dir("sweep-unwritable");
  const auto st = write_and_load(dir.path / "small.textproto", small_study(0.5));
  ASSERT_EQ(st.scenarios.size(), 6u);
  const std::string child_id = st.scenarios[1].spec.id, parent_id = st.scenarios[4].spec.id;
  blocking_executor exec;
  exec.child_blocked = {child_id};
  exec.parent_blocked = {parent_id};
  orch::sweep_options o;
  o.out = dir.path / "out";
  o.workers = 2;
  o.report = false;
  const auto outcome = orch::run_sweep(st, exec, o);
  EXPECT_EQ(outcome.ran, 4u);
  EXPECT_EQ(outcome.failed, 2u);
  ASSERT_EQ(outcome.failures.size(), 2u);
  std::string child_failure, parent_failure;
  for (const auto& f : outcome.failures) {
    if (f.starts_with(child_id + ": ")) child_failure = f;
    if (f.starts_with(parent_id + ": ")) parent_failure = f;
  }
  // The scenario's own error names the file it could not write (its log's tail).
  EXPECT_NE(child_failure.find("metrics.csv"), std::string::npos) << child_failure;
  EXPECT_NE(parent_failure.find("results could not be written"), std::string::npos)
      << parent_failure;
  EXPECT_NE(parent_failure.find("scenario.textproto"), std::string::npos) << parent_failure;

  std::vector<std::string> kept_ids;
  for (const auto& c : st.scenarios)
    if (c.spec.id != child_id && c.spec.id != parent_id) kept_ids.push_back(c.spec.id);
  std::sort(kept_ids.begin(), kept_ids.end());
  EXPECT_EQ(finished_ids(o.out), kept_ids);
  for (const auto& e : fs::directory_iterator(o.out / "scenarios"))
    EXPECT_FALSE(e.path().filename().string().starts_with(".tmp")) << "left " << e.path();
  std::set<std::string> missing(outcome.results.missing().begin(), outcome.results.missing().end());
  EXPECT_EQ(missing, (std::set<std::string>{child_id, parent_id}));
  // results.csv holds the four finished scenarios: 2 seats × ((3 points + the floor) × 5 metrics
  // + the seat surface's 10).
  EXPECT_EQ(count_lines(read_file(o.out / "results.csv")), 1u + 4 * 2 * (4 * 5 + 10));

  const auto rerun = sweep(st, o.out, 2);
  EXPECT_EQ(rerun.skipped, 4u);
  EXPECT_EQ(rerun.ran, 2u);
  EXPECT_EQ(rerun.failed, 0u);
  EXPECT_EQ(finished_ids(o.out).size(), 6u);
}

// The study's results table cannot be written: the sweep fails naming it, and every scenario it
// finished stays on disk for the rerun.
TEST(Sweep, UnwritableResultsTableIsNamedAndTheScenariosAreKept) {
  temp_dir dir("sweep-unwritable-results");
  const auto st = write_and_load(dir.path / "small.textproto", small_study(0.5));
  const fs::path out = dir.path / "out";
  fs::create_directories(out / "results.csv" / "blocker");
  try {
    sweep(st, out, 2);
    ADD_FAILURE() << "the sweep succeeded without its results.csv";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find((out / "results.csv").string()), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(finished_ids(out).size(), 6u);
  fs::remove_all(out / "results.csv");
  const auto rerun = sweep(st, out, 2);
  EXPECT_EQ(rerun.skipped, 6u);
  EXPECT_EQ(rerun.ran, 0u);
  EXPECT_EQ(count_lines(read_file(out / "results.csv")), 1u + 6 * 2 * (4 * 5 + 10));
}

TEST(Sweep, WorkerDomainsAreDistinctAndSafe) {
  const auto d = orch::worker_domains(16, 12345);
  std::set<int> unique(d.begin(), d.end());
  EXPECT_EQ(unique.size(), 16u);
  for (int id : d) EXPECT_TRUE((id >= 0 && id <= 101) || (id >= 215 && id <= 232)) << id;
  EXPECT_THROW(orch::worker_domains(0, 1), busride::common::input_error);
}

// SIGINT mid-sweep stops cleanly (exit 130, no temporary folder, no child left); the rerun
// computes only what was missing and leaves every finished result untouched.
TEST(Sweep, InterruptThenResume) {
  temp_dir dir("sweep-sigint");
  // Eight scenarios of every seat (29), each about a quarter of a second in process.
  write_file(dir.path / "study.textproto", R"(name: "interrupt"
sweeps {
  name: "m"
  roads { name: "iso" preset: "iso-c" }
  speeds_kmh: [30, 35, 40, 45, 50, 55, 60, 65]
  seats: ["all"]
  points: ["seat", "head"]
  duration_s: 8
  timeseries_speed_kmh: -1
}
)");
  const fs::path out = dir.path / "out";
  const std::vector<std::string> args{busride::test::busride_exe().string(),
                                      "sweep",
                                      (dir.path / "study.textproto").string(),
                                      "--out",
                                      out.string(),
                                      "--workers",
                                      "1",
                                      "--executor",
                                      "in-process",
                                      "--progress",
                                      "lines",
                                      "--no-report"};
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int null_fd = ::open("/dev/null", O_WRONLY);
    ::dup2(null_fd, 1);
    ::dup2(null_fd, 2);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (finished_ids(out).size() < 2 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_GE(finished_ids(out).size(), 2u) << "the sweep did not finish two scenarios in 60 s";
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);

  const auto kept = finished_ids(out);
  ASSERT_LT(kept.size(), 8u) << "the sweep finished before the interrupt; make scenarios longer";
  for (const auto& e : fs::directory_iterator(out / "scenarios"))
    EXPECT_FALSE(e.path().filename().string().starts_with(".tmp")) << "left " << e.path();
  // No process of this sweep survives (the children carry the same command line).
  for (const auto& p : fs::directory_iterator("/proc")) {
    const auto cmd = read_file(p.path() / "cmdline");
    EXPECT_EQ(cmd.find(out.string()), std::string::npos) << "process " << p.path() << " survived";
  }
  std::map<std::string, file_identity> before;
  for (const auto& id : kept) {
    const auto metrics = out / "scenarios" / id / "metrics.csv";
    EXPECT_NO_THROW(orch::read_metrics_csv(metrics)) << id;
    before[id] = identity(metrics);
  }

  std::string log;
  const int rc = busride::test::run_process(args, log);
  EXPECT_EQ(rc, 0) << log;
  EXPECT_NE(log.find("skipped " + std::to_string(kept.size()) + " scenario(s)"), std::string::npos)
      << log;
  EXPECT_NE(log.find("8 scenario(s): " + std::to_string(8 - kept.size()) + " run"),
            std::string::npos)
      << log;
  EXPECT_EQ(finished_ids(out).size(), 8u);
  for (const auto& [id, was] : before) {
    const auto now = identity(out / "scenarios" / id / "metrics.csv");
    EXPECT_EQ(now.inode, was.inode) << id;
    EXPECT_EQ(now.mtime_ns, was.mtime_ns) << id;
    EXPECT_EQ(now.content, was.content) << id;
  }
  // Header + 8 scenarios × 29 seats × ((2 points + the floor) × 5 metrics + 10 seat surface).
  EXPECT_EQ(count_lines(read_file(out / "results.csv")), 1u + 8 * 29 * (3 * 5 + 10));
}

// Through DDS (`busride run` per scenario, one domain per worker, loopback-only profiles passed
// explicitly): the same figures as in process, to round-off (one-way coupling).
TEST(Sweep, DdsExecutorMatchesInProcess) {
  if (!busride::test::busride_has("run")) GTEST_SKIP() << "this build has no `busride run` yet";
  temp_dir dir("sweep-dds");
  const auto st = write_and_load(dir.path / "small.textproto", small_study(1.0));
  orch::dds_executor_options d;
  d.busride = busride::test::busride_exe();
  d.workers = 2;
  d.environment = orch::loopback_dds_environment();
  auto exec = orch::make_dds_executor(d);
  orch::sweep_options o;
  o.out = dir.path / "dds";
  o.workers = 2;
  o.report = false;
  const auto outcome = orch::run_sweep(st, *exec, o);
  for (const auto& f : outcome.failures) ADD_FAILURE() << f;
  ASSERT_EQ(outcome.ran, 6u);
  sweep(st, dir.path / "local", 2);
  for (const auto& cell : st.scenarios) {
    const auto a =
        orch::read_metrics_csv(dir.path / "dds" / "scenarios" / cell.spec.id / "metrics.csv");
    const auto b =
        orch::read_metrics_csv(dir.path / "local" / "scenarios" / cell.spec.id / "metrics.csv");
    std::map<std::string, double> local;
    for (const auto& r : b) local[r.seat + "." + r.point + "." + r.metric] = r.value;
    int compared = 0;
    for (const auto& r : a) {
      const auto key = r.seat + "." + r.point + "." + r.metric;
      if (!local.count(key)) continue;
      EXPECT_NEAR(r.value, local[key], 1e-9 * std::max(1.0, std::abs(local[key])))
          << cell.spec.id << " " << key;
      ++compared;
    }
    EXPECT_GT(compared, 0) << cell.spec.id;
  }
}
