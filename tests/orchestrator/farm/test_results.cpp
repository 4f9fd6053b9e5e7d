// Per-scenario metrics against ISO 2631-1 closed forms, file round trips, and the vehicle
// frequency response used by the report.
#include <gtest/gtest.h>

#include <cmath>

#include "busride/common/error.hpp"
#include "busride/report/report.hpp"
#include "busride/farm/results.hpp"
#include "test_util.hpp"

namespace orch = busride::orchestration;
namespace fs = std::filesystem;

namespace {

// A run with one seat whose head sees a sine of amplitude `a` at f Hz, chest twice that.
orch::timeseries sine_run(double f_hz, double a, double seconds, double fs_hz) {
  orch::timeseries ts;
  ts.names = {"row3.floor.z", "row3.head.acc_z", "row3.chest.acc_z", "row3.seat.force_z"};
  const auto n = static_cast<std::size_t>(seconds * fs_hz);
  const auto h = static_cast<busride::common::time_ns>(1e9 / fs_hz);
  for (std::size_t k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) / fs_hz;
    ts.time.push_back(static_cast<busride::common::time_ns>(k) * h);
    const double s = a * std::sin(2 * M_PI * f_hz * t);
    ts.values.insert(ts.values.end(), {0.001, s, 2 * s, 100.0});
  }
  return ts;
}

// The evaluator stage's rating of a run's body points, as the in-process chain and the evaluator
// process rate them: every `<seat>.<point>.acc_z` column but the floor's, step by step.
std::vector<orch::metric_row> rate_series(const orch::timeseries& ts, double fs_hz) {
  std::vector<std::string> seats, points;
  std::vector<std::size_t> columns;
  for (std::size_t c = 0; c < ts.names.size(); ++c) {
    const auto& name = ts.names[c];
    if (!name.ends_with(".acc_z")) continue;
    const auto dot = name.find('.');
    if (seats.empty()) seats.push_back(name.substr(0, dot));
    points.push_back(name.substr(dot + 1, name.size() - dot - 1 - 6));
    columns.push_back(c);
  }
  busride::evaluator::evaluator_stage stage(seats, points, fs_hz);
  for (std::size_t r = 0; r < ts.rows(); ++r)
    for (std::size_t j = 0; j < columns.size(); ++j)
      stage.record(0, j, ts.values[r * ts.columns() + columns[j]]);
  return stage.finish();
}

}  // namespace

// ISO 2631-1 Table 3: Wk at 4 Hz is 0.967 (x1000: 967) — hand value of the standard; a_w of a
// steady sine is its amplitude/√2 times the weighting.
TEST(Results, WeightedRmsOfASineFollowsTheIsoTable) {
  const double a = 0.5, f = 4.0, wk_4hz = 0.967;
  const auto rows = rate_series(sine_run(f, a, 30.0, 1000.0), 1000.0);
  // Two acceleration columns × five metrics.
  ASSERT_EQ(rows.size(), 10u);
  for (const auto& r : rows) {
    EXPECT_EQ(r.seat, "row3");
    EXPECT_TRUE(r.point == "head" || r.point == "chest") << r.point;
  }
  auto find = [&](const std::string& point, const std::string& metric) {
    for (const auto& r : rows)
      if (r.point == point && r.metric == metric) return r;
    ADD_FAILURE() << point << "." << metric << " missing";
    return orch::metric_row{};
  };
  const double expected = a / std::sqrt(2.0) * wk_4hz;
  EXPECT_NEAR(find("head", "a_w").value, expected, 0.02 * expected);
  EXPECT_NEAR(find("chest", "a_w").value, 2 * expected, 0.04 * expected);
  EXPECT_EQ(find("head", "a_w").unit, "m/s^2");
  // Steady sine: crest factor √2, VDV = a_w·(3/2)^(1/4)... per unit of time: VDV⁴ = (3/8)A⁴T.
  EXPECT_NEAR(find("head", "crest_factor").value, std::sqrt(2.0), 0.05);
  const double amp_w = a * wk_4hz;
  EXPECT_NEAR(find("head", "vdv").value, amp_w * std::pow(3.0 / 8.0 * 30.0, 0.25), 0.03 * amp_w);
  EXPECT_EQ(find("head", "vdv").unit, "m/s^1.75");
  // Unweighted r.m.s. of a sine: amplitude/√2.
  EXPECT_NEAR(find("head", "rms").value, a / std::sqrt(2.0), 1e-3 * a);
  // MTVV of a steady sine equals its a_w (1 s windows hold whole periods).
  EXPECT_NEAR(find("head", "mtvv").value, expected, 0.03 * expected);
}

TEST(Results, MetricsFileRoundTripsExactly) {
  busride::test::temp_dir dir("metrics");
  const std::vector<orch::metric_row> rows{
      {"row3", "head", "a_w", 0.1 + 0.2, "m/s^2"},
      {"front_passenger", "pelvis", "vdv", 1.0 / 3.0, "m/s^1.75"}};
  orch::write_metrics_csv(rows, dir.path / "metrics.csv");
  const auto back = orch::read_metrics_csv(dir.path / "metrics.csv");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].value, 0.1 + 0.2);  // bit for bit
  EXPECT_EQ(back[1].value, 1.0 / 3.0);
  EXPECT_EQ(back[1].point, "pelvis");
  busride::test::write_file(dir.path / "bad.csv",
                            "seat,point,metric,value,unit\nrow3,head,a_w,zero,m/s^2\n");
  try {
    orch::read_metrics_csv(dir.path / "bad.csv");
    FAIL();
  } catch (const busride::common::input_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:2"), std::string::npos) << e.what();
  }
}

TEST(Results, TimeSeriesFileRoundTrips) {
  busride::test::temp_dir dir("series");
  const auto ts = sine_run(2.0, 1.0, 0.1, 1000.0);
  orch::write_csv(ts, dir.path / "ts.csv");
  const auto back = orch::read_timeseries_csv(dir.path / "ts.csv");
  EXPECT_EQ(back.names, ts.names);
  EXPECT_EQ(back.time, ts.time);
  EXPECT_EQ(back.values, ts.values);
}

// Quasi-static limit: the whole coach follows a slow in-phase road motion (transmissibility 1);
// far above the wheel-hop modes the tyres and suspension isolate the floor.
TEST(Results, FloorTransmissibilityLimits) {
  const auto h = orch::floor_transmissibility("county29", 1.1, 0.2, {0.001, 100.0});
  EXPECT_NEAR(h[0], 1.0, 1e-4);
  EXPECT_LT(h[1], 0.01);
}

// Issue 14: every results file checks its writes. A full device fails naming the path (and stays
// a device: nothing is renamed over it); a folder standing where the file goes fails naming it,
// and no partial file is left beside it.
TEST(Results, AFullDiskOrAnUnwritablePathFailsNamingItAndLeavesNoPartialFile) {
  try {
    orch::write_metrics_csv({{"row3", "head", "a_w", 0.5, "m/s^2"}}, "/dev/full");
    ADD_FAILURE() << "writing /dev/full succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
  busride::test::temp_dir dir("results-unwritable");
  const auto blocked = dir.path / "summary.json";
  fs::create_directories(blocked / "x");
  try {
    orch::write_file_atomically(blocked, "{}");
    ADD_FAILURE() << "writing over a folder succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(blocked.string()), std::string::npos) << e.what();
  }
  std::size_t entries = 0;
  for (auto it = fs::directory_iterator(dir.path); it != fs::directory_iterator(); ++it) ++entries;
  EXPECT_EQ(entries, 1u) << "a partial file was left beside " << blocked;
}
