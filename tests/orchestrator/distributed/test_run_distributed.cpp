// The chain as real processes on loopback DDS (shipped profiles), against the in-process chain
// (`busride simulate`, i.e. run_in_process): one-way and two-way lockstep, both vendors, mixed
// vendors, concurrent runs, component crashes, and the floor-sensor replay.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <google/protobuf/util/json_util.h>

#include "busride/evaluator/metrics.hpp"
#include "run_summary.pb.h"
#include "test_run_helpers.hpp"

namespace busride::test {
namespace {

std::vector<std::string> scenario_at(const std::string& speed_kmh) {
  return {"--seats",      "front_passenger,row3",
          "--speed-kmh",  speed_kmh,
          "--duration-s", "1.5",
          "--rate-hz",    "1000"};
}
const std::vector<std::string> scenario_args = scenario_at("40");

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// The in-process reference of a scenario.
csv_table simulate(const std::vector<std::string>& extra, const std::filesystem::path& dir) {
  std::string log;
  const auto csv = dir / "simulate.csv";
  EXPECT_EQ(
      run(with(with({"simulate"}, scenario_args), with(extra, {"--out", csv.string()})), dir, log),
      0)
      << log;
  return read_numeric_csv(csv);
}

struct comparison {
  double max_relative = 0;    // max |a − b| / r.m.s. of the reference column
  std::size_t differing = 0;  // values not bit-identical
  std::size_t compared = 0;
};

comparison compare(const csv_table& got, const csv_table& ref,
                   const std::vector<std::string>& only = {}) {
  comparison c;
  EXPECT_EQ(got.header, ref.header);
  EXPECT_EQ(got.rows.size(), ref.rows.size());
  if (got.header != ref.header || got.rows.size() != ref.rows.size()) {
    c.max_relative = INFINITY;
    return c;
  }
  for (std::size_t j = 0; j < ref.header.size(); ++j) {
    if (!only.empty() && std::find(only.begin(), only.end(), ref.header[j]) == only.end()) continue;
    double ss = 0;
    for (const auto& r : ref.rows) ss += r[j] * r[j];
    const double scale = std::max(std::sqrt(ss / ref.rows.size()), 1e-300);
    for (std::size_t i = 0; i < ref.rows.size(); ++i) {
      const double a = got.rows[i][j], b = ref.rows[i][j];
      ++c.compared;
      if (a != b) ++c.differing;
      c.max_relative = std::max(c.max_relative, std::abs(a - b) / scale);
    }
  }
  return c;
}

void expect_matches_in_process(const std::vector<std::string>& run_extra,
                               const std::vector<std::string>& scenario_extra,
                               const std::string& name) {
  const auto dir = fresh_dir(name);
  const auto ref = simulate(scenario_extra, dir);
  std::string log;
  ASSERT_EQ(run(with(with(with({"run"}, scenario_args), scenario_extra),
                     with(run_extra, {"--timeseries", "--out", dir.string()})),
                dir, log),
            0)
      << log;
  const auto got = read_numeric_csv(dir / "timeseries.csv");
  const auto c = compare(got, ref);
  std::cout << "[ " << name << " ] " << c.compared << " values, " << c.differing
            << " not bit-identical, max relative difference " << c.max_relative << "\n";
  EXPECT_LE(c.max_relative, 1e-9);
  EXPECT_GT(c.compared, 1000u);

  // metrics.csv: 2 seats × (4 points × 5 metrics + the floor's 5 + the seat surface's 4 SEAT and
  // travel figures and 6 ISO 2631-5 ones), each a_w equal to the evaluator library applied to the
  // in-process signal.
  const auto metrics = slurp(dir / "metrics.csv");
  std::stringstream lines(metrics);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "seat,point,metric,value,unit");
  int rows = 0, floor_rows = 0;
  while (std::getline(lines, line)) {
    ++rows;
    std::stringstream f(line);
    std::string seat, point, metric, value, unit;
    std::getline(f, seat, ',');
    std::getline(f, point, ',');
    std::getline(f, metric, ',');
    std::getline(f, value, ',');
    std::getline(f, unit, ',');
    if (point == "floor") {  // the three-axis floor, rated from the series' own columns
      if (metric != "a_wx" && metric != "a_wy" && metric != "a_wz") continue;
      const char axis = metric.back();
      const int col = ref.column(seat + ".floor.acc_" + axis);
      ASSERT_GE(col, 0) << line;
      std::vector<double> acc;
      for (const auto& r : ref.rows) acc.push_back(r[col]);
      const auto m = evaluator::evaluate_channel(
          acc, 1000.0, axis == 'z' ? evaluator::weighting::wk : evaluator::weighting::wd);
      EXPECT_NEAR(std::strtod(value.c_str(), nullptr), m.a_w, 1e-9 * m.a_w) << line;
      ++floor_rows;
      continue;
    }
    if (metric != "a_w") continue;
    const int col = ref.column(seat + "." + point + ".acc_z");
    ASSERT_GE(col, 0) << line;
    std::vector<double> acc;
    for (const auto& r : ref.rows) acc.push_back(r[col]);
    const auto m = evaluator::evaluate_channel(acc, 1000.0, evaluator::weighting::wk);
    EXPECT_NEAR(std::strtod(value.c_str(), nullptr), m.a_w, 1e-9 * m.a_w) << line;
    EXPECT_EQ(unit, "m/s^2");
  }
  EXPECT_EQ(rows, 2 * 4 * 5 + 2 * 5 + 2 * (4 + 6));
  EXPECT_EQ(floor_rows, 2 * 3);
}

TEST(RunDistributed, OneWayStrictLockstepFastEqualsInProcess) {
  expect_matches_in_process({"--dds", "fast", "--grant-window", "1"}, {}, "oneway-fast-w1");
}

TEST(RunDistributed, OneWayWindow16CycloneEqualsInProcess) {
  expect_matches_in_process({"--dds", "cyclone", "--grant-window", "16"}, {}, "oneway-cyc-w16");
}

TEST(RunDistributed, TwoWayEqualsInProcessTwoWay) {
  // The explicit coupling (seat force of t_k held over the interval) is the same arithmetic in
  // both, so the distributed two-way run repeats run_in_process two-way exactly.
  expect_matches_in_process({"--dds", "cyclone", "--grant-window", "4"}, {"--coupling", "two-way"},
                            "twoway-cyc");
}

TEST(RunDistributed, PinnedToTwoCpusEqualsInProcess) {
  // --pin-cpus (issue 9) moves processes between CPUs, never a result.
  expect_matches_in_process({"--dds", "cyclone", "--pin-cpus"}, {}, "pinned");
}

// BUSRIDE_STEP_THREAD for the processes this test starts (they inherit it), reset at the end.
class step_thread_env {
 public:
  explicit step_thread_env(const char* value) { ::setenv("BUSRIDE_STEP_THREAD", value, 1); }
  ~step_thread_env() { ::unsetenv("BUSRIDE_STEP_THREAD"); }
};

TEST(RunDistributed, StepsOnTheComponentsOwnThreadsEqualInProcess) {
  // The steps are taken on the DDS receive thread by default (issue 9); on the components' own
  // threads (the baseline) the results are the same, mixed vendors and two-way included.
  const step_thread_env own("own");
  expect_matches_in_process({"--dds", "cyclone", "--dds-vehicle", "fast"}, {}, "own-thread");
  expect_matches_in_process({"--dds", "fast", "--dds-occupant", "cyclone"},
                            {"--coupling", "two-way"}, "own-thread-two-way");
}

// The shipped Cyclone profile with writer-history watermarks far below one 16-step batch, named
// for the processes a test starts (BUSRIDE_CYCLONEDDS_CONFIG, inherited), reset at the end.
class tiny_cyclone_watermarks {
 public:
  explicit tiny_cyclone_watermarks(const std::filesystem::path& dir) {
    std::string xml = slurp(BUSRIDE_SOURCE_DIR "/configs/dds/cyclonedds-loopback.xml");
    const auto at = xml.find("</Domain>");
    EXPECT_NE(at, std::string::npos);
    xml.insert(at,
               "  <Internal><Watermarks><WhcLow>256B</WhcLow><WhcHigh>1kB</WhcHigh>"
               "<WhcHighInit>1kB</WhcHighInit><WhcAdaptive>false</WhcAdaptive></Watermarks>"
               "</Internal>\n  ");
    const auto path = dir / "cyclonedds-tiny-whc.xml";
    std::ofstream(path) << xml;
    ::setenv("BUSRIDE_CYCLONEDDS_CONFIG", path.c_str(), 1);
  }
  ~tiny_cyclone_watermarks() { ::unsetenv("BUSRIDE_CYCLONEDDS_CONFIG"); }
};

TEST(RunDistributed, ACycloneWriterAtItsHighMarkDoesNotStallTheStepsOnTheReceiveThread) {
  // Steps run on the DDS receive thread (the default). A Cyclone writer at its writer-history
  // high mark waits for acknowledgements that only that thread can take: such a write used to
  // wait for itself and fail the run ("write on 'busride_body_response' failed: Timeout"). With
  // a mark of 1 kB nearly every batch written finds its writer there, in every process.
  const tiny_cyclone_watermarks tiny(fresh_dir("tiny-whc-profile"));
  expect_matches_in_process({"--dds", "cyclone", "--grant-window", "16"}, {}, "tiny-whc-w16");
  expect_matches_in_process({"--dds", "cyclone", "--grant-window", "1"}, {"--coupling", "two-way"},
                            "tiny-whc-two-way");
}

TEST(RunDistributed, AnUnknownStepThreadIsNamedBeforeAnythingStarts) {
  const step_thread_env bad("listener");
  const auto dir = fresh_dir("bad-step-thread");
  std::string log;
  EXPECT_NE(run(with(with({"run"}, scenario_args), {"--dds", "cyclone", "--out", dir.string()}),
                dir, log),
            0);
  EXPECT_NE(log.find("BUSRIDE_STEP_THREAD: is 'listener': expected 'receive'"), std::string::npos)
      << log;
  EXPECT_EQ(log.find("busride component"), std::string::npos) << log;  // nothing was spawned
  EXPECT_FALSE(std::filesystem::exists(dir / "metrics.csv"));
}

TEST(RunDistributed, AnOccupantModelWithItsOwnPointNamesRunsOverDds) {
  // BodyResponse carries the model's own point names: a model whose points are not the source
  // model's (seat, pelvis, chest, head) runs, is rated and streams as in process, mixed vendors.
  const auto model = fresh_dir("own-points-model") / "named-points.textproto";
  std::ofstream(model) << R"(name: "named-points"
masses { name: "seat" mass_kg: 12 }
masses { name: "hip" mass_kg: 35 }
masses { name: "torso" mass_kg: 20 }
masses { name: "skull" mass_kg: 5 }
links { mass: "seat" parent: "floor" stiffness_n_per_m: 8000 damping_n_s_per_m: 800 }
links { mass: "hip" parent: "seat" stiffness_n_per_m: 45000 damping_n_s_per_m: 2000 }
links { mass: "torso" parent: "hip" stiffness_n_per_m: 30000 damping_n_s_per_m: 700 }
links { mass: "skull" parent: "torso" stiffness_n_per_m: 100000 damping_n_s_per_m: 300 }
)";
  expect_matches_in_process({"--dds", "cyclone", "--dds-occupant", "fast"},
                            {"--occupant", model.string()}, "own-points");
  const auto metrics =
      slurp(std::filesystem::temp_directory_path() /
            ("busride-rt-" + std::to_string(::getpid()) + "-own-points") / "metrics.csv");
  for (const char* point : {",hip,a_w,", ",torso,a_w,", ",skull,a_w,"})
    EXPECT_NE(metrics.find(std::string("row3") + point), std::string::npos) << point;
}

TEST(RunDistributed, MixedVendorsGiveTheSameResults) {
  expect_matches_in_process({"--dds", "fast", "--dds-vehicle", "fast", "--dds-occupant", "cyclone"},
                            {"--coupling", "two-way"}, "mixed-fast-cyc");
  expect_matches_in_process({"--dds", "cyclone", "--dds-vehicle", "cyclone", "--dds-occupant",
                             "fast", "--dds-orchestrator", "fast"},
                            {"--coupling", "two-way"}, "mixed-cyc-fast");
}

// Every component's peak resident memory (summary.json) after a strict run of `seconds`.
std::map<std::string, double> peak_memory_mb(const std::vector<std::string>& vendors,
                                             const std::string& seconds, const std::string& name) {
  const auto dir = fresh_dir(name);
  std::string log;
  std::vector<std::string> args{
      "run", "--seats", "front_passenger,row3", "--duration-s", seconds, "--out", dir.string()};
  args.insert(args.end(), vendors.begin(), vendors.end());
  EXPECT_EQ(run(args, dir, log, std::chrono::seconds(120)), 0) << log;
  config::RunSummary summary;
  EXPECT_TRUE(
      google::protobuf::util::JsonStringToMessage(slurp(dir / "summary.json"), &summary).ok());
  std::map<std::string, double> peaks;
  for (const auto& c : summary.components()) peaks[c.component()] = c.peak_rss_mb();
  return peaks;
}

// A run's memory does not depend on its length (issue 9): 20 000 strict steps end at the peak of
// 2 000 in every process, for both vendors and both mixed pairings. A Cyclone writer asks for
// acknowledgements only once half its high watermark is unacknowledged, so with a high mark of
// 16 MB each writer held 8 MB of samples and the vehicle grew by about 5 kB a step (75 → 148 MB
// in six seconds). The 20 s mixed runs also write several times the 512 kB mark from Cyclone to
// Fast DDS, which only works if the Fast DDS readers answer the heartbeats (fastdds_backend.cpp).
TEST(RunDistributed, MemoryOfEachProcessDoesNotGrowWithTheRunsLength) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> pairings{
      {"cyclone", {"--dds", "cyclone"}},
      {"fast", {"--dds", "fast"}},
      {"cyc+fast-veh", {"--dds", "cyclone", "--dds-vehicle", "fast"}},
      {"fast+cyc-veh", {"--dds", "fast", "--dds-vehicle", "cyclone"}}};
  for (const auto& [label, vendors] : pairings) {
    const auto short_run = peak_memory_mb(vendors, "2", "memory-short-" + label);
    const auto long_run = peak_memory_mb(vendors, "20", "memory-long-" + label);
    ASSERT_EQ(short_run.size(), 4u) << label;  // road, vehicle, occupant, evaluator
    ASSERT_EQ(long_run.size(), 4u) << label;
    for (const auto& [component, mb] : long_run) {
      std::cout << "[ " << label << " ] " << component << ": peak " << short_run.at(component)
                << " MB after 2 s, " << mb << " MB after 20 s\n";
      EXPECT_GT(short_run.at(component), 1.0) << label << " " << component;  // it was reported
      EXPECT_LT(mb - short_run.at(component), 8.0) << label << " " << component;
    }
  }
}

TEST(RunDistributed, TwoRunsStartedTogetherDoNotSeeEachOther) {
  const auto dir_a = fresh_dir("pair-a"), dir_b = fresh_dir("pair-b");
  std::string log;
  // Different scenarios, so a crossed sample would show; references from the in-process chain.
  ASSERT_EQ(
      run(with(with({"simulate"}, scenario_at("40")), {"--out", (dir_a / "sim.csv").string()}),
          dir_a, log),
      0)
      << log;
  ASSERT_EQ(
      run(with(with({"simulate"}, scenario_at("30")), {"--out", (dir_b / "sim.csv").string()}),
          dir_b, log),
      0)
      << log;
  // Same vendor, default domains (picked from each pid) and run ids (run-<pid>).
  const auto a = start(with(with({"run"}, scenario_at("40")),
                            {"--timeseries", "--dds", "cyclone", "--out", dir_a.string()}),
                       dir_a / "log.txt");
  const auto b = start(with(with({"run"}, scenario_at("30")),
                            {"--timeseries", "--dds", "cyclone", "--out", dir_b.string()}),
                       dir_b / "log.txt");
  ASSERT_EQ(wait_for(a, std::chrono::seconds(60)), 0) << slurp(dir_a / "log.txt");
  ASSERT_EQ(wait_for(b, std::chrono::seconds(60)), 0) << slurp(dir_b / "log.txt");
  const auto ca =
      compare(read_numeric_csv(dir_a / "timeseries.csv"), read_numeric_csv(dir_a / "sim.csv"));
  const auto cb =
      compare(read_numeric_csv(dir_b / "timeseries.csv"), read_numeric_csv(dir_b / "sim.csv"));
  EXPECT_EQ(ca.differing, 0u);
  EXPECT_EQ(cb.differing, 0u);
  EXPECT_GT(ca.compared, 1000u);
}

TEST(RunDistributed, SensorReplayOfTheChainsFloorGivesTheChainsOccupantResponse) {
  // The chain's occupant is driven by floor acceleration (first-order hold), so replaying the
  // chain's own floor acceleration, written with 17 digits, reproduces its responses to round-off.
  const auto dir = fresh_dir("sensor");
  const auto ref = simulate({}, dir);
  std::string log;
  ASSERT_EQ(run(with(with({"run"}, scenario_args),
                     {"--floor-from-csv", (dir / "simulate.csv").string(), "--floor-seat", "row3",
                      "--timeseries", "--out", dir.string()}),
                dir, log),
            0)
      << log;
  const auto got = read_numeric_csv(dir / "timeseries.csv");
  const auto c =
      compare(got, ref,
              {"row3.floor.acc_z", "row3.seat.acc_z", "row3.pelvis.acc_z", "row3.chest.acc_z",
               "row3.head.acc_z", "row3.seat.force_z", "front_passenger.head.acc_z"});
  std::cout << "[ sensor ] " << c.compared << " values, " << c.differing
            << " not bit-identical, max relative difference " << c.max_relative << "\n";
  EXPECT_LE(c.max_relative, 1e-9);
  // The sensor has no displacement: the series says 0 there, not the vehicle's value.
  EXPECT_EQ(got.rows.back()[got.column("row3.floor.z")], 0.0);
}

TEST(RunDistributed, AnFmuOccupantRunsInsideTheOccupantProcess) {
  // The FMU equals the built-in model in process (test_fmu_occupant); here the occupant process
  // instantiates it once per seat, mixed vendors, and the run equals the in-process FMU run.
  const std::string fmu = BUSRIDE_TEST_FMU_DIR "/source4dof.fmu";
  expect_matches_in_process({"--dds", "fast", "--dds-occupant", "cyclone"}, {"--occupant", fmu},
                            "fmu");
}

TEST(RunDistributed, AFailingFmuStepFailsTheRunWithTheFmusMessage) {
  const auto dir = fresh_dir("fmu-fails");
  std::string log;
  EXPECT_NE(run(with(with({"run"}, scenario_args),
                     {"--occupant", BUSRIDE_TEST_FMU_DIR "/source4dof_fails.fmu", "--dds",
                      "cyclone", "--out", dir.string()}),
                dir, log),
            0);
  EXPECT_NE(log.find("occupant"), std::string::npos) << log;
  EXPECT_NE(log.find("the test FMU fails on purpose at t = 0.050 s"), std::string::npos) << log;
}

// The same failure in a stage that runs as a thread of the orchestrator's process (--colocate-in
// orchestrator): the run ends with the FMU's message, says where, and keeps its summary.
TEST(RunDistributed, AFailingStageInTheOrchestratorsProcessFailsTheRunWithItsMessage) {
  for (const std::string vendor : {"cyclone", "fast"}) {
    const auto dir = fresh_dir("fmu-fails-inside-" + vendor);
    std::string log;
    EXPECT_EQ(run(with(with({"run"}, scenario_args),
                       {"--occupant", BUSRIDE_TEST_FMU_DIR "/source4dof_fails.fmu", "--colocate",
                        "road,vehicle,occupant,evaluator", "--colocate-in", "orchestrator", "--dds",
                        vendor, "--out", dir.string()}),
                  dir, log),
              1)
        << log;
    EXPECT_NE(log.find("road+vehicle+occupant+evaluator"), std::string::npos) << log;
    EXPECT_NE(log.find("the test FMU fails on purpose at t = 0.050 s"), std::string::npos) << log;
    const auto summary = slurp(dir / "summary.json");
    EXPECT_NE(summary.find("\"status\": \"failed\""), std::string::npos) << summary;
  }
}

TEST(RunDistributed, BadSensorCsvLineIsReportedWithFileLineColumn) {
  const auto dir = fresh_dir("badcsv");
  const auto csv = dir / "floor.csv";
  {
    std::ofstream out(csv);
    out << "time_s,row3.floor.acc_z\n0,0\n0.001,0.1\n0.002,abc\n";
  }
  std::string log;
  EXPECT_EQ(run(with(with({"run"}, scenario_args), {"--floor-from-csv", csv.string(),
                                                    "--floor-seat", "row3", "--out", dir.string()}),
                dir, log),
            2);
  EXPECT_NE(log.find("floor.csv:4:"), std::string::npos) << log;
}

// Kills one component with SIGKILL mid-run: the run must stop within 2 s naming the component
// and its step, exit non-zero, and leave no process of the run behind.
void kill_mid_run(const std::string& kind, const std::string& vendor) {
  const std::string run_id = "kill-" + kind + "-" + std::to_string(::getpid());
  const auto dir = fresh_dir(run_id);
  std::vector<std::string> args =
      with({"run"}, {"--seats", "front_passenger,row3", "--duration-s", "60", "--rate-hz", "1000",
                     "--dds", vendor, "--run-id", run_id, "--out", dir.string()});
  if (kind == "sensor") {
    std::ofstream out(dir / "floor.csv");
    out << "time_s,row3.floor.acc_z\n";
    for (int i = 0; i <= 60000; ++i) out << i / 1000.0 << "," << std::sin(i * 0.01) << "\n";
    args = with(args, {"--floor-from-csv", (dir / "floor.csv").string(), "--floor-seat", "row3"});
  }
  const auto orchestrator = start(args, dir / "log.txt");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (slurp(dir / "log.txt").find("components ready") == std::string::npos) {
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << slurp(dir / "log.txt");
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // well into the run
  const pid_t victim = component_pid(run_id, kind);
  ASSERT_GT(victim, 0);
  const auto killed_at = std::chrono::steady_clock::now();
  ::kill(victim, SIGKILL);
  const int rc = wait_for(orchestrator, std::chrono::seconds(10));
  const double stop_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - killed_at).count();
  const auto log = slurp(dir / "log.txt");
  std::cout << "[ kill " << kind << " ] stopped in " << stop_s
            << " s: " << log.substr(log.rfind("error"), 200);
  EXPECT_EQ(rc, 1) << log;
  EXPECT_LT(stop_s, 2.0);
  const std::string id = kind == "sensor" ? "sensor-row3" : kind;
  EXPECT_NE(log.find("'" + id + "' after step"), std::string::npos) << log;
  EXPECT_TRUE(processes_with("--run " + run_id).empty()) << "orphans of " << run_id;
}

TEST(RunDistributed, KilledRoadStopsTheRun) {
  kill_mid_run("road", "fast");
}
TEST(RunDistributed, KilledVehicleStopsTheRun) {
  kill_mid_run("vehicle", "cyclone");
}
TEST(RunDistributed, KilledOccupantStopsTheRun) {
  kill_mid_run("occupant", "fast");
}
TEST(RunDistributed, KilledEvaluatorStopsTheRun) {
  kill_mid_run("evaluator", "cyclone");
}
TEST(RunDistributed, KilledSensorStopsTheRun) {
  kill_mid_run("sensor", "fast");
}

TEST(RunDistributed, KilledOrchestratorLeavesNoOrphans) {
  const std::string run_id = "kill-orch-" + std::to_string(::getpid());
  const auto dir = fresh_dir(run_id);
  const auto orchestrator = start(
      {"run", "--duration-s", "60", "--run-id", run_id, "--out", dir.string()}, dir / "log.txt");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (slurp(dir / "log.txt").find("components ready") == std::string::npos) {
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << slurp(dir / "log.txt");
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_FALSE(processes_with("--run " + run_id).empty());
  // The components show up as what they are (not as "exe" through /proc/self/exe), so
  // `pgrep -f "busride component"` finds every one of them.
  const auto named = processes_with("busride component ");
  for (pid_t p : processes_with("--run " + run_id)) {
    EXPECT_EQ(slurp("/proc/" + std::to_string(p) + "/comm"), "busride\n") << "pid " << p;
    EXPECT_NE(std::find(named.begin(), named.end(), p), named.end()) << "pid " << p;
  }
  ::kill(orchestrator.pid, SIGKILL);
  wait_for(orchestrator, std::chrono::seconds(5));
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (!processes_with("--run " + run_id).empty() && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_TRUE(processes_with("--run " + run_id).empty());
}

}  // namespace
}  // namespace busride::test

namespace busride::test {
namespace {

// --connect: the orchestrator spawns nothing and joins components started elsewhere (a rig,
// another host). A SIGKILLed component it did not spawn is noticed through its DDS lease.
TEST(RunDistributed, ConnectModeNoticesALostComponentThroughItsLease) {
  const std::string run_id = "connect-" + std::to_string(::getpid());
  const auto dir = fresh_dir(run_id);
  const std::string domain = "41";
  std::map<std::string, child> parts;
  for (const char* kind : {"road", "vehicle", "occupant", "evaluator"})
    parts[kind] = start({"component", kind, "--run", run_id, "--domain", domain, "--dds", "fast"},
                        dir / (std::string(kind) + ".log"));
  const auto orchestrator = start({"run", "--connect", "--run-id", run_id, "--domain", domain,
                                   "--dds", "fast", "--duration-s", "60", "--out", dir.string()},
                                  dir / "log.txt");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (slurp(dir / "log.txt").find("components ready") == std::string::npos) {
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << slurp(dir / "log.txt");
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto killed_at = std::chrono::steady_clock::now();
  ::kill(parts["vehicle"].pid, SIGKILL);
  const int rc = wait_for(orchestrator, std::chrono::seconds(10));
  const double stop_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - killed_at).count();
  const auto log = slurp(dir / "log.txt");
  std::cout << "[ connect, lease ] stopped in " << stop_s << " s\n";
  EXPECT_EQ(rc, 1) << log;
  EXPECT_LT(stop_s, 2.0);  // lease 1 s plus the vendor's check period
  EXPECT_NE(log.find("'vehicle' after step"), std::string::npos) << log;
  EXPECT_NE(log.find("lease"), std::string::npos) << log;
  // The others are told to abort and exit non-zero.
  for (const char* kind : {"road", "occupant", "evaluator"})
    EXPECT_EQ(wait_for(parts[kind], std::chrono::seconds(5)), 1) << kind;
  wait_for(parts["vehicle"], std::chrono::seconds(1));
}

}  // namespace
}  // namespace busride::test
