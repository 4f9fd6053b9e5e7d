// Warm component pools (issue 32): scenarios one after the other on one set of component
// processes give what fresh processes give, bit for bit; the default study through the pool
// gives the bytes of the per-scenario processes and of the in-process executor; a pooled
// component killed mid-sweep is restarted and its scenario retried.
//
// The sweep tests come first: their pool processes are forked from this program, which must not
// hold a DDS participant yet (the direct pool test at the end makes one).
#include <google/protobuf/text_format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <thread>

#include "busride/chain/timeseries.hpp"
#include "busride/distributed/pool.hpp"
#include "busride/farm/results.hpp"
#include "busride/farm/study.hpp"
#include "busride/farm/sweep.hpp"
#include "busride/scenario/run_setup.hpp"
#include "test_run_helpers.hpp"

namespace orch = busride::orchestration;
namespace fs = std::filesystem;
using busride::test::fresh_dir;
using busride::test::slurp;

namespace {

orch::dds_executor_options dds_options(int workers) {
  orch::dds_executor_options d;
  d.busride = busride::test::busride_exe;
  d.workers = workers;
  d.environment = orch::loopback_dds_environment();
  return d;
}

orch::sweep_outcome sweep_with(orch::scenario_executor& exec, const orch::study& st,
                               const fs::path& out, int workers) {
  orch::sweep_options o;
  o.out = out;
  o.workers = workers;
  o.report = false;
  return orch::run_sweep(st, exec, o);
}

// Four roads at one speed of the default study's grid (as the study has them, 5 s each).
orch::study small_study() {
  auto st = orch::load_study(orch::default_study_path());
  std::vector<orch::study_scenario> kept;
  for (const auto& c : st.scenarios)
    if (c.sweep == "grid" && c.spec.speed_kmh == 40.0 && kept.size() < 4) kept.push_back(c);
  st.scenarios = kept;
  return st;
}

// The pool's process ids of one kind, found by the pool's name in their command lines.
pid_t pooled_pid(const std::string& pool, const std::string& kind) {
  for (const pid_t p : busride::test::processes_with("--pool " + pool)) {
    std::string cmd = slurp("/proc/" + std::to_string(p) + "/cmdline");
    for (auto& ch : cmd)
      if (ch == '\0') ch = ' ';
    if (cmd.find(" component " + kind + " ") != std::string::npos) return p;
  }
  return -1;
}

std::size_t finished_scenarios(const fs::path& out) {
  std::size_t n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(out / "scenarios", ec))
    if (!e.path().filename().string().starts_with(".tmp-")) ++n;
  return n;
}

// Whether a scenario under way (a .tmp- folder) has started stepping.
bool granting(const fs::path& out) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(out / "scenarios", ec))
    if (e.path().filename().string().starts_with(".tmp-") &&
        slurp(e.path() / "log.txt").find("ready, granting") != std::string::npos)
      return true;
  return false;
}

}  // namespace

// results.csv of the default study (2 workers) through the pool (its stages co-located, as by
// default, and each in a process of its own), byte for byte that of a process set per scenario
// and of the in-process executor; summary.json has each one's set-up time.
TEST(ComponentPool, DefaultStudyThroughThePoolEqualsProcessesAndInProcess) {
  busride::test::use_loopback_profiles();
  const auto dir = fresh_dir("pool-default");
  const auto st = orch::load_study(orch::default_study_path());
  auto pool = orch::make_pool_executor(dds_options(2));
  const auto a = sweep_with(*pool, st, dir / "pool", 2);
  for (const auto& f : a.failures) ADD_FAILURE() << f;
  ASSERT_EQ(a.ran, st.scenarios.size());
  auto processes = orch::make_dds_executor(dds_options(2));
  const auto b = sweep_with(*processes, st, dir / "processes", 2);
  for (const auto& f : b.failures) ADD_FAILURE() << f;
  ASSERT_EQ(b.ran, st.scenarios.size());
  auto local = orch::make_in_process_executor();
  const auto c = sweep_with(*local, st, dir / "local", 2);
  ASSERT_EQ(c.ran, st.scenarios.size());
  // The default pool co-locates the four stages; this one runs each in a process of its own.
  auto separate_options = dds_options(2);
  separate_options.separate = true;
  auto separate = orch::make_pool_executor(separate_options);
  const auto e = sweep_with(*separate, st, dir / "separate", 2);
  for (const auto& f : e.failures) ADD_FAILURE() << f;
  ASSERT_EQ(e.ran, st.scenarios.size());
  const auto pooled = slurp(dir / "pool" / "results.csv");
  EXPECT_GT(pooled.size(), 1000u);
  EXPECT_EQ(pooled, slurp(dir / "processes" / "results.csv"));
  EXPECT_EQ(pooled, slurp(dir / "local" / "results.csv"));
  EXPECT_EQ(pooled, slurp(dir / "separate" / "results.csv"));
  ASSERT_EQ(a.results.results_size(), static_cast<int>(st.scenarios.size()));
  for (const auto& r : a.results.results()) {
    EXPECT_GT(r.setup_s(), 0.0) << r.id();
    EXPECT_GT(r.stepping_s(), 0.0) << r.id();
  }
  const auto json = slurp(dir / "pool" / "summary.json");
  EXPECT_NE(json.find("\"setup_s\""), std::string::npos);
  EXPECT_NE(json.find("\"stepping_s\""), std::string::npos);
}

// A pooled process SIGKILLed by its pid during the second scenario (the vehicle among separate
// processes; the one process of the four stages on a default, co-located pool): that scenario
// fails, the pool starts a new set of processes, the scenario runs again and the sweep completes
// with the in-process results.
// `duration_s`: long enough for the killer to find the second scenario under way.
void kill_and_retry(bool separate, const std::string& killed_kind, const std::string& label,
                    double duration_s) {
  busride::test::use_loopback_profiles();
  const auto dir = fresh_dir("pool-kill-" + label);
  auto st = small_study();
  for (auto& c : st.scenarios)
    c.spec.duration_ns = static_cast<busride::common::time_ns>(duration_s * 1e9);
  ASSERT_EQ(st.scenarios.size(), 4u);
  auto options = dds_options(1);
  options.separate = separate;
  auto pool = orch::make_pool_executor(options);
  const std::string name = "sweep" + std::to_string(::getpid()) + "w0-g";
  std::atomic<pid_t> killed{-1};
  std::atomic<bool> done{false};
  std::thread killer([&] {
    while (!done.load()) {
      // In the second scenario's run, once it is granting steps (its log says so): a kill
      // between two runs would only make the pool start afresh, with nothing to retry.
      if (finished_scenarios(dir / "pool") >= 1 && granting(dir / "pool")) {
        const pid_t p = pooled_pid(name + "1", killed_kind);
        if (p > 0 && ::kill(p, SIGKILL) == 0) {
          killed.store(p);
          return;
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  std::vector<std::string> retries;
  orch::sweep_options o;
  o.out = dir / "pool";
  o.workers = 1;
  o.report = false;
  o.on_retry = [&](const std::string& what) { retries.push_back(what); };
  const auto outcome = orch::run_sweep(st, *pool, o);
  done.store(true);
  killer.join();
  ASSERT_GT(killed.load(), 0) << "the " << killed_kind << " of the pool was never found";
  for (const auto& f : outcome.failures) ADD_FAILURE() << f;
  EXPECT_EQ(outcome.ran, 4u);
  EXPECT_EQ(outcome.failed, 0u);
  ASSERT_EQ(outcome.retried, 1u);
  ASSERT_EQ(retries.size(), 1u);
  EXPECT_NE(retries[0].find(killed_kind), std::string::npos) << retries[0];
  // The second set of processes took over (the first one's is gone).
  EXPECT_GT(pooled_pid(name + "2", killed_kind), 0) << "no second set of processes";
  auto local = orch::make_in_process_executor();
  const auto ref = sweep_with(*local, st, dir / "local", 1);
  ASSERT_EQ(ref.ran, 4u);
  EXPECT_EQ(slurp(dir / "pool" / "results.csv"), slurp(dir / "local" / "results.csv"));
  pool.reset();  // ends the pool process and its components
  EXPECT_LT(pooled_pid(name + "2", killed_kind), 0) << "a pooled process outlived its pool";
}

TEST(ComponentPool, AKilledPooledComponentIsRestartedAndItsScenarioRetried) {
  kill_and_retry(true, "vehicle", "separate", 6);
}

TEST(ComponentPool, AKilledColocatedPoolProcessIsRestartedAndItsScenarioRetried) {
  kill_and_retry(false, busride::common::colocation_group(orch::pool_colocation, "the test"),
                 "colocated", 40);
}

namespace {

busride::common::distributed_setup setup_of(const std::string& road_text, double speed_kmh,
                                            busride::common::coupling mode) {
  busride::common::distributed_setup d;
  d.s.id = "pool-test";
  if (!google::protobuf::TextFormat::ParseFromString(road_text, &d.s.road))
    throw std::runtime_error("bad road text " + road_text);
  d.s.speed_kmh = speed_kmh;
  d.s.duration_ns = busride::common::ns_per_second;
  d.s.coupling_mode = mode;
  d.grant_window = mode == busride::common::coupling::one_way ? 16 : 1;
  d.timeseries = true;
  return d;
}

struct outcome {
  std::vector<busride::dds::metric> metrics;
  busride::orchestration::timeseries series;
  std::uint64_t endpoints_created = 0;  // by the orchestrator for this run
  bool warm_start = false;
};

outcome run_on(orch::component_pool& pool, const busride::common::distributed_setup& d) {
  orch::timeseries_collector rows;
  auto r = pool.run(d, &rows);
  return {std::move(r.metrics), std::move(rows.series()), r.endpoints_created, r.warm_start};
}

// Equal to the bit: every metric and every sample of the series.
void expect_identical(const outcome& x, const outcome& y, const std::string& what) {
  ASSERT_EQ(x.metrics.size(), y.metrics.size()) << what;
  EXPECT_GT(x.metrics.size(), 10u) << what;
  for (std::size_t i = 0; i < x.metrics.size(); ++i) {
    const auto& a = x.metrics[i];
    const auto& b = y.metrics[i];
    EXPECT_EQ(a.seat + a.point + a.name, b.seat + b.point + b.name) << what;
    EXPECT_EQ(std::memcmp(&a.value, &b.value, sizeof a.value), 0)
        << what << " " << a.seat << "." << a.point << "." << a.name << ": " << a.value << " vs "
        << b.value;
  }
  EXPECT_EQ(x.series.names, y.series.names) << what;
  EXPECT_EQ(x.series.time, y.series.time) << what;
  ASSERT_EQ(x.series.values.size(), y.series.values.size()) << what;
  EXPECT_GT(x.series.values.size(), 1000u) << what;
  std::size_t differ = 0;
  for (std::size_t i = 0; i < x.series.values.size(); ++i)
    if (std::memcmp(&x.series.values[i], &y.series.values[i], sizeof(double)) != 0) ++differ;
  EXPECT_EQ(differ, 0u) << what << ": samples that differ";
}

// A, A, B, A on one pool: the As are bit-identical, nothing of B (another road, speed and
// coupling) leaks into the last A; B on a fresh pool equals B on the used one. The runs share one
// set of processes and, after the first, its endpoints: the orchestrator makes none for them, and
// the second A starts warm (every process on the endpoints and matches of the run before, so
// without the probe handshake). B makes the seat-force endpoints of two-way coupling (so it is
// not warm), which the last A keeps unused: it starts warm again.
// `colocated`: the four stages in one process, as a sweep's pool has them by default; there B's
// seat forces stay inside the process, so B makes no endpoint and starts warm too.
void one_pool_runs(bool colocated) {
  busride::test::use_loopback_profiles();
  const std::string label = colocated ? "colocated" : "separate";
  const auto dir = fresh_dir("pool-aba-" + label);
  auto a = setup_of("sine { amplitude_m: 0.01 wavelength_m: 4 }", 20.0,
                    busride::common::coupling::one_way);
  auto b = setup_of("sine { amplitude_m: 0.02 wavelength_m: 7 }", 60.0,
                    busride::common::coupling::two_way);
  if (colocated)
    for (auto* d : {&a, &b})
      d->colocate.push_back(busride::common::colocation_group(orch::pool_colocation, "the test"));
  const std::uint64_t seed = static_cast<std::uint64_t>(::getpid()) * 7u + (colocated ? 2u : 0u);
  orch::pool_options po;
  po.name = "aba" + label + std::to_string(::getpid());
  po.domain = busride::dds::pick_domain_id(seed);
  po.executable = busride::test::busride_exe;
  po.log_dir = dir;
  orch::component_pool pool(po);
  const auto a1 = run_on(pool, a);
  const auto pids = pool.pids();
  // road, vehicle, occupant, evaluator; or the one process of the four
  EXPECT_EQ(pids.size(), colocated ? 1u : 4u);
  EXPECT_GT(a1.endpoints_created, 0u);
  EXPECT_FALSE(a1.warm_start) << "the first run on a pool has nothing to be warm from";
  const auto a_again = run_on(pool, a);
  EXPECT_EQ(a_again.endpoints_created, 0u) << "a second run made endpoints of its own";
  EXPECT_TRUE(a_again.warm_start) << "a second run did not start on the first one's endpoints";
  const auto b1 = run_on(pool, b);
  EXPECT_EQ(b1.endpoints_created, 0u);
  EXPECT_EQ(b1.warm_start, colocated) << (colocated ? "B changed nothing, yet started cold"
                                                    : "two-way coupling's new endpoints went "
                                                      "unproven");
  const auto a2 = run_on(pool, a);
  EXPECT_EQ(a2.endpoints_created, 0u);
  EXPECT_TRUE(a2.warm_start);
  EXPECT_EQ(pool.pids(), pids) << "the pool started processes between scenarios";
  EXPECT_EQ(pool.generations(), 1u);
  EXPECT_EQ(pool.runs(), 4u);
  expect_identical(a1, a_again, label + ": A then A");
  expect_identical(a1, a2, label + ": A then A after B");
  pool.stop();

  po.name = "fresh" + label + std::to_string(::getpid());
  po.domain = busride::dds::pick_domain_id(seed + 1);
  orch::component_pool fresh(po);
  const auto b2 = run_on(fresh, b);
  expect_identical(b1, b2, label + ": B after A on a pool, B on a fresh pool");
  // And the two scenarios differ (the comparison could fail).
  ASSERT_EQ(a1.metrics.size(), b1.metrics.size());
  EXPECT_NE(a1.metrics[0].value, b1.metrics[0].value);
}

}  // namespace

TEST(ComponentPool, ScenariosOnOnePoolEqualFreshProcessesBitForBit) {
  one_pool_runs(false);
}

TEST(ComponentPool, ScenariosOnOneColocatedPoolEqualFreshProcessesBitForBit) {
  one_pool_runs(true);
}
