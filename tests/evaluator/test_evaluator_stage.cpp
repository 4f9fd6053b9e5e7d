// The evaluator stage: what the evaluator process and the in-process path rate per body point.
// Expected values come from the analytic Wk weighting of ISO 2631-1 (|H(j2πf)|), not from the
// stage's own earlier output.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "busride/common/error.hpp"
#include "busride/evaluator/evaluator_stage.hpp"
#include "busride/evaluator/weighting.hpp"

namespace busride::evaluator {
namespace {

// A study may rate the body points with BS 6841's Wb (body_weighting "wb"): the a_w of a sine is
// then Wb's analytic gain at its frequency, not Wk's: at the frequency of 1-50 Hz where the two
// differ most.
TEST(EvaluatorStage, BodyWeightingWbRatesWithBs6841sWeighting) {
  const double fs = 1000.0;
  double f = 1.0, most = 0.0;
  for (double g = 1.0; g <= 50.0; g += 0.5) {
    const double a = std::abs(analytic_response(weighting::wb, g));
    const double b = std::abs(analytic_response(weighting::wk, g));
    if (std::abs(a - b) / b > most) most = std::abs(a - b) / b, f = g;
  }
  const double wb = std::abs(analytic_response(weighting::wb, f));
  ASSERT_GT(most, 0.02) << "Wb and Wk too alike to tell apart, at " << f << " Hz";
  common::scenario s;
  s.body_weighting = "wb";
  evaluator_stage stage({"row3"}, {"seat"}, fs, {}, {}, 0.0, body_weighting_of(s));
  for (int k = 0; k < 20 * 1000; ++k)
    stage.record(0, 0, std::sin(2 * std::numbers::pi * f * k / fs));
  for (const auto& r : stage.rate())
    if (r.metric == "a_w") {
      EXPECT_NEAR(r.value, wb / std::sqrt(2.0), 5e-3 * wb) << r.point;
    }
  s.body_weighting = "wz";
  EXPECT_THROW(body_weighting_of(s), common::input_error);
}

TEST(EvaluatorStage, RatesEverySeatAndPointInOrderAgainstTheAnalyticWeighting) {
  const double fs = 1000.0, f = 5.0;
  const double amplitude[2][2] = {{1.0, 0.5}, {0.25, 2.0}};  // [seat][point], m/s²
  evaluator_stage stage({"front", "row3"}, {"seat", "head"}, fs);
  const int n = 20 * 1000;  // 20 s: the weighting's start transient is negligible in the r.m.s.
  for (int k = 0; k < n; ++k)
    for (std::size_t i = 0; i < 2; ++i)
      for (std::size_t j = 0; j < 2; ++j)
        stage.record(i, j, amplitude[i][j] * std::sin(2 * std::numbers::pi * f * k / fs));
  const auto rows = stage.rate();
  const auto& defs = body_point_metrics();
  ASSERT_EQ(rows.size(), 4 * defs.size());
  const double gain = std::abs(analytic_response(weighting::wk, f));
  for (std::size_t i = 0; i < 2; ++i)
    for (std::size_t j = 0; j < 2; ++j)
      for (std::size_t q = 0; q < defs.size(); ++q) {
        const auto& r = rows[(i * 2 + j) * defs.size() + q];
        EXPECT_EQ(r.seat, i == 0 ? "front" : "row3");
        EXPECT_EQ(r.point, j == 0 ? "seat" : "head");
        EXPECT_EQ(r.metric, defs[q].name);
        EXPECT_EQ(r.unit, defs[q].unit);
        const double rms = amplitude[i][j] / std::sqrt(2.0);
        if (r.metric == "rms") {
          EXPECT_NEAR(r.value, rms, 1e-3 * rms);
        } else if (r.metric == "a_w") {
          EXPECT_NEAR(r.value, gain * rms, 5e-3 * gain * rms);
        }
      }
}

TEST(EvaluatorStage, AChannelItCannotRateIsNamedBySeatAndPoint) {
  evaluator_stage stage({"row3"}, {"chest"}, 1000.0);  // nothing recorded: an empty signal
  try {
    stage.rate();
    FAIL() << "an empty channel was rated";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("row3.chest"), std::string::npos) << e.what();
  }
}

// Floor x, y and z sines at different frequencies: each axis's a_w is the analytic |W(j2πf)|
// times the r.m.s. (Wd on x and y, Wk on z), and the vector sums follow ISO 2631-1 formula 10
// with the seat-surface factors.
TEST(EvaluatorStage, RatesTheThreeAxisFloorWithWdWkAndTheVectorSums) {
  const double fs = 1000.0;
  const double f[3] = {1.5, 3.0, 6.0}, amplitude[3] = {0.4, 0.3, 0.8};
  // The floor of the first seat: its rows follow that seat's body points (seat-major, as the
  // in-process rating orders them), before the next seat's.
  evaluator_stage stage({"row3", "rear"}, {"head"}, fs, {"row3"});
  const int n = 40 * 1000;  // 40 s: the start transient of the Wd filter is negligible
  for (int k = 0; k < n; ++k) {
    for (std::size_t i = 0; i < 2; ++i) stage.record(i, 0, 0.1 * std::sin(0.02 * k));
    double a[3];
    for (int ax = 0; ax < 3; ++ax)
      a[ax] = amplitude[ax] * std::sin(2 * std::numbers::pi * f[ax] * k / fs);
    stage.record_floor(0, a[0], a[1], a[2]);
  }
  const auto rows = stage.rate();
  const auto& body = body_point_metrics();
  const auto& floor = floor_metrics();
  ASSERT_EQ(rows.size(), 2 * body.size() + floor.size());
  double a_w[3];
  for (int ax = 0; ax < 3; ++ax)
    a_w[ax] = amplitude[ax] / std::sqrt(2.0) *
              std::abs(analytic_response(ax < 2 ? weighting::wd : weighting::wk, f[ax]));
  const double comfort = std::sqrt(a_w[0] * a_w[0] + a_w[1] * a_w[1] + a_w[2] * a_w[2]);
  const double health =
      std::sqrt(std::pow(1.4 * a_w[0], 2) + std::pow(1.4 * a_w[1], 2) + a_w[2] * a_w[2]);
  const double expected[] = {a_w[0], a_w[1], a_w[2], comfort, health};
  for (std::size_t q = 0; q < floor.size(); ++q) {
    const auto& r = rows[body.size() + q];
    EXPECT_EQ(r.seat, "row3");
    EXPECT_EQ(r.point, "floor");
    EXPECT_EQ(r.metric, floor[q].name);
    EXPECT_NEAR(r.value, expected[q], 5e-3 * expected[q]) << r.metric;
  }
  EXPECT_EQ(rows[body.size() + floor.size()].seat, "rear");
  EXPECT_GT(health, comfort * 1.05);  // the x/y factors matter for this record
}

const metric_row& find_row(const std::vector<metric_row>& rows, const std::string& seat,
                           const std::string& point, const std::string& metric) {
  for (const auto& r : rows)
    if (r.seat == seat && r.point == point && r.metric == metric) return r;
  throw std::logic_error("no row " + seat + "." + point + "." + metric);
}

// A rigid seat moves with the floor: the seat point's acceleration is the floor's, so SEAT is
// 100 % (both ratios, the same weighted signal over and under the fraction) and nothing travels.
TEST(EvaluatorStage, ARigidSeatGivesSeat100PercentAndNoTravel) {
  const double fs = 1000.0;
  evaluator_stage stage({"row3"}, {"seat", "head"}, fs, {"row3"});
  for (int k = 0; k < 10 * 1000; ++k) {
    const double t = k / fs;
    const double z = 0.7 * std::sin(2 * std::numbers::pi * 4.0 * t) + 0.2 * std::sin(11.0 * t);
    stage.record(0, 0, z);
    stage.record(0, 1, 1.3 * z);
    stage.record_floor(0, 0.1, -0.1, z);
  }
  const auto rows = stage.rate();
  const auto& surface = seat_surface_metrics();
  // Added right after the seat point's own rows; the others are those of a stage without a seat
  // surface (body points, then floor).
  const auto& shock = shock_metrics();
  ASSERT_EQ(rows.size(), 2 * body_point_metrics().size() + floor_metrics().size() + surface.size() +
                             shock.size());
  const auto first = body_point_metrics().size();
  for (std::size_t q = 0; q < surface.size() + shock.size(); ++q) {
    const auto& r = rows[first + q];
    EXPECT_EQ(r.metric, q < surface.size() ? surface[q].name : shock[q - surface.size()].name);
    EXPECT_EQ(r.point, "seat");
  }
  EXPECT_DOUBLE_EQ(find_row(rows, "row3", "seat", "seat_pct").value, 100.0);
  EXPECT_DOUBLE_EQ(find_row(rows, "row3", "seat", "seat_vdv_pct").value, 100.0);
  EXPECT_EQ(find_row(rows, "row3", "seat", "travel_peak_m").value, 0.0);
  EXPECT_EQ(find_row(rows, "row3", "seat", "travel_rms_m").value, 0.0);
}

// A seat that halves the floor's motion rates SEAT = 50 %; its travel d(t) = A (1 − cos ωt) (at
// rest at t = 0) has the peak 2A and, over whole periods, the r.m.s. A·√1.5.
TEST(EvaluatorStage, SeatRatiosAndTravelFollowTheClosedForm) {
  const double fs = 1000.0, f = 2.0, amp = 0.01, w = 2 * std::numbers::pi * f;
  evaluator_stage stage({"s"}, {"seat"}, fs, {"s"});
  const int n = 10 * 1000;  // 20 whole periods
  for (int k = 0; k < n; ++k) {
    const double t = k / fs;
    const double floor_z = 3.0 * std::sin(2 * std::numbers::pi * 5.0 * t);
    // Half of the floor's motion, plus the relative acceleration of the travel above.
    stage.record(0, 0, 0.5 * floor_z);
    stage.record_floor(0, 0, 0, floor_z);
  }
  auto rows = stage.rate();
  EXPECT_NEAR(find_row(rows, "s", "seat", "seat_pct").value, 50.0, 1e-9);
  EXPECT_NEAR(find_row(rows, "s", "seat", "seat_vdv_pct").value, 50.0, 1e-9);

  evaluator_stage travel({"s"}, {"seat"}, fs, {"s"});
  for (int k = 0; k < n; ++k) {
    const double t = k / fs;
    travel.record(0, 0, amp * w * w * std::cos(w * t));
    travel.record_floor(0, 0, 0, 0.0);
  }
  rows = travel.rate();
  // Trapezoidal integration: relative error about (ωh)²/12 = 1.3e-5 here.
  EXPECT_NEAR(find_row(rows, "s", "seat", "travel_peak_m").value, 2 * amp, 2e-4 * amp);
  EXPECT_NEAR(find_row(rows, "s", "seat", "travel_rms_m").value, amp * std::sqrt(1.5), 2e-4 * amp);
}

// A seat whose travel d(t) = A (1 − cos ωt) reaches 2A against a limit of 1.5A: beyond it by
// 0.5A, once per period; without a limit the rows are not there.
TEST(EvaluatorStage, TravelBeyondTheSeatsLimitIsReportedPerSeat) {
  const double fs = 1000.0, f = 2.0, amp = 0.01, w = 2 * std::numbers::pi * f;
  evaluator_stage stage({"a", "b"}, {"seat"}, fs, {"a", "b"}, {}, 1.5 * amp);
  for (int k = 0; k < 5000; ++k) {  // 10 periods
    stage.record(0, 0, amp * w * w * std::cos(w * k / fs));
    stage.record(1, 0, 0.0);
    stage.record_floor(0, 0, 0, 0.0);
    stage.record_floor(1, 0, 0, 0.0);
  }
  const auto rows = stage.rate();
  EXPECT_EQ(find_row(rows, "a", "seat", "travel_limit_m").value, 1.5 * amp);
  EXPECT_NEAR(find_row(rows, "a", "seat", "travel_over_limit_m").value, 0.5 * amp, 1e-4 * amp);
  EXPECT_EQ(find_row(rows, "a", "seat", "travel_limit_exceedances").value, 10.0);
  EXPECT_EQ(find_row(rows, "b", "seat", "travel_over_limit_m").value, 0.0);
  EXPECT_EQ(find_row(rows, "b", "seat", "travel_limit_exceedances").value, 0.0);
  evaluator_stage unlimited({"a"}, {"seat"}, fs, {"a"});
  unlimited.record(0, 0, 1.0);
  unlimited.record_floor(0, 0, 0, 0.0);
  EXPECT_THROW(find_row(unlimited.rate(), "a", "seat", "travel_limit_m"), std::logic_error);
}

TEST(EvaluatorStage, ANonFiniteFloorSampleNamesTheSeatAndAxis) {
  evaluator_stage stage({"row3"}, {"head"}, 1000.0, {"row3"});
  try {
    stage.record_floor(0, 0.0, std::nan(""), 0.0);
    FAIL() << "a NaN floor sample was taken";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("row3: floor y"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace busride::evaluator

// Model = measurement + 0.1, and 3 · measurement − 1: the errors and the correlation follow in
// closed form.
TEST(EvaluatorStage, ComparisonOfModelAndMeasurementFollowsTheClosedForm) {
  const int n = 10000;  // a whole number of periods of both sines
  std::vector<double> measured(n), model(n), scaled(n);
  for (int i = 0; i < n; ++i) {
    const double t = i / 1000.0;
    measured[i] = 2.0 * std::sin(2 * M_PI * 3 * t);
    model[i] = measured[i] + 0.1;
    scaled[i] = 3.0 * measured[i] - 1.0;
  }
  const auto offset = busride::evaluator::comparison_rows("row3", "head", model, measured);
  ASSERT_EQ(offset.size(), 5u);
  EXPECT_EQ(offset[0].metric, "mae");
  EXPECT_NEAR(offset[0].value, 0.1, 1e-12);
  EXPECT_NEAR(offset[1].value, 0.01, 1e-12);  // mse
  EXPECT_NEAR(offset[2].value, 0.1, 1e-12);   // rmse
  EXPECT_EQ(offset[3].metric, "mape");
  EXPECT_EQ(offset[3].unit, "%");
  EXPECT_GT(offset[3].value, 0.0);
  EXPECT_EQ(offset[4].metric, "r");
  EXPECT_NEAR(offset[4].value, 1.0, 1e-12);  // an offset does not change the correlation
  // A linear map: r = 1 still; the error 2 · measured − 1 = 4 sin − 1.
  const auto linear = busride::evaluator::comparison_rows("row3", "head", scaled, measured);
  EXPECT_NEAR(linear[4].value, 1.0, 1e-12);
  EXPECT_NEAR(linear[1].value, 4.0 * 2.0 + 1.0, 1e-9);  // mse = E[(4 sin − 1)²] = 16/2 + 1
  // A constant measurement has no correlation: r is left out, not NaN.
  const std::vector<double> flat(n, 1.0);
  const auto rows = busride::evaluator::comparison_rows("row3", "head", model, flat);
  for (const auto& r : rows) EXPECT_NE(r.metric, "r");
}
