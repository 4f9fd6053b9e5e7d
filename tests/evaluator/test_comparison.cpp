// Model against measurement over whole records: closed-form errors of a sine against a scaled,
// shifted and delayed copy of itself, the delay found by cross-correlation, and different rates.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "busride/evaluator/comparison.hpp"

namespace busride::evaluator {
namespace {

std::vector<double> sine(double fs, double seconds, double amplitude, double f, double delay_s,
                         double gain = 1.0, double offset = 0.0) {
  std::vector<double> x(static_cast<std::size_t>(seconds * fs + 0.5) + 1);
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = gain * amplitude * std::sin(2 * std::numbers::pi * f * (i / fs - delay_s)) + offset;
  return x;
}

TEST(Comparison, ARecordAgainstItselfHasNoErrorAndFullCorrelation) {
  const auto x = sine(1000, 10, 1.0, 2.0, 0.0);
  const auto c = compare_signals({x, 1000, 0}, {x, 1000, 0}, {true, 2.0, weighting::wk});
  EXPECT_EQ(c.offset_s, 0.0);
  EXPECT_EQ(c.errors.mae, 0.0);
  EXPECT_EQ(c.errors.rmse, 0.0);
  EXPECT_NEAR(c.errors.correlation, 1.0, 1e-12);
  EXPECT_NEAR(c.r2, 1.0, 1e-12);
  EXPECT_EQ(c.reference_a_w, c.model_a_w);
}

TEST(Comparison, GainOffsetAndDelayGiveTheClosedFormErrorsAndTheDelayIsFound) {
  // model(t) = g · ref(t − d) + c. After alignment the error is (g − 1)·A sin θ + c over 20 whole
  // periods: MSE = (g − 1)²A²/2 + c², MAE = (2/π)(√(a² − c²) + c·asin(c/|a|)) with a = (g − 1)A.
  const double fs = 1000, A = 1.0, g = 0.8, c = 0.1, d = 0.05;
  const auto ref = sine(fs, 10.05, A, 2.0, 0.0);
  const auto model = sine(fs, 10.05, A, 2.0, d, g, c);
  const auto r = compare_signals({ref, fs, 0}, {model, fs, 0}, {true, 1.0, weighting::wk});
  EXPECT_DOUBLE_EQ(r.offset_s, d);
  EXPECT_EQ(r.samples, 10001u);  // 10 s of overlap
  const double a = std::abs((g - 1) * A);
  // The overlap holds one sample beyond the 20 periods (both ends): O(1/N) from the closed form.
  EXPECT_NEAR(r.errors.mse, a * a / 2 + c * c, 5e-6);
  EXPECT_NEAR(r.errors.rmse, std::sqrt(a * a / 2 + c * c), 2e-5);
  EXPECT_NEAR(r.errors.mae,
              2 / std::numbers::pi * (std::sqrt(a * a - c * c) + c * std::asin(c / a)), 1e-4);
  EXPECT_NEAR(r.errors.correlation, 1.0, 1e-9);  // a gain and an offset keep r = 1
  EXPECT_NEAR(r.r2, 1.0 - (a * a / 2 + c * c) / (A * A / 2), 1e-4);
  EXPECT_NEAR(r.model_a_w / r.reference_a_w, g, 1e-3);  // a_w scales with the gain
  // Without alignment the delay is an error of its own.
  const auto unaligned = compare_signals({ref, fs, 0}, {model, fs, 0}, {});
  EXPECT_EQ(unaligned.offset_s, 0.0);
  EXPECT_GT(unaligned.errors.rmse, r.errors.rmse);
  EXPECT_LT(unaligned.errors.correlation, 0.99);
}

TEST(Comparison, RecordsAtDifferentRatesMeetOnTheLowerOne) {
  const auto fast = sine(1000, 4, 0.5, 3.0, 0.0);
  const auto slow = sine(500, 4, 0.5, 3.0, 0.0);
  const auto r = compare_signals({fast, 1000, 0}, {slow, 500, 0}, {});
  EXPECT_EQ(r.rate_hz, 500.0);
  EXPECT_EQ(r.samples, 2001u);
  EXPECT_NEAR(r.errors.rmse, 0.0, 1e-12);
  // Records that do not overlap are refused.
  EXPECT_THROW(compare_signals({fast, 1000, 0}, {slow, 500, 10.0}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace busride::evaluator
