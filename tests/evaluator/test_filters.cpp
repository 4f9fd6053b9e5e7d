// The study's measurement filters against their closed forms: a 4th-order Butterworth has
// |H| = 1/√(1 + (f/fc)^8) (bilinear: with f pre-warped), −3 dB at the cutoff; run forward and
// backward it has |H|² and no phase lag. A centred moving average of a sine whose period is the
// window is zero.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "busride/evaluator/filters.hpp"
#include "busride/evaluator/statistics.hpp"

namespace busride::evaluator {
namespace {

std::vector<double> sine(double fs, double f, double seconds) {
  std::vector<double> x(static_cast<std::size_t>(fs * seconds));
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = std::sin(2 * std::numbers::pi * f * static_cast<double>(i) / fs);
  return x;
}

// Steady-state amplitude over the last second.
double amplitude(const std::vector<double>& y, double fs) {
  double peak = 0;
  for (std::size_t i = y.size() - static_cast<std::size_t>(fs); i < y.size(); ++i)
    peak = std::max(peak, std::abs(y[i]));
  return peak;
}

TEST(Filters, ButterworthMagnitudeFollowsTheClosedForm) {
  const double fs = 1000, fc = 20;
  // Pre-warped analog frequency of the digital f: tan(π f / fs) / tan(π fc / fs).
  auto expected = [&](double f) {
    const double r = std::tan(std::numbers::pi * f / fs) / std::tan(std::numbers::pi * fc / fs);
    return 1 / std::sqrt(1 + std::pow(r, 8));
  };
  for (double f : {2.0, 10.0, 20.0, 40.0, 80.0}) {
    const auto y = butterworth_lowpass(sine(fs, f, 12), fs, fc);
    EXPECT_NEAR(amplitude(y, fs), expected(f), 2e-3) << f << " Hz";
  }
  EXPECT_NEAR(expected(fc), 1 / std::sqrt(2.0), 1e-12);  // −3 dB at the cutoff
  EXPECT_THROW(butterworth_lowpass(sine(fs, 1, 1), fs, 600), std::invalid_argument);
}

TEST(Filters, ZeroPhaseSquaresTheMagnitudeAndKeepsThePhase) {
  const double fs = 1000, fc = 20;
  const auto x = sine(fs, fc, 12);
  const auto y = butterworth_lowpass(x, fs, fc, true);
  // |H|² = 1/2 at the cutoff; the output is in phase with the input (r = 1 in the middle).
  std::vector<double> xm(x.begin() + 2000, x.end() - 2000), ym(y.begin() + 2000, y.end() - 2000);
  EXPECT_NEAR(amplitude(ym, fs), 0.5, 2e-3);
  EXPECT_NEAR(correlation(xm, ym), 1.0, 1e-6);
  // The one-pass filter lags: its output is not in phase.
  const auto z = butterworth_lowpass(x, fs, fc);
  std::vector<double> zm(z.begin() + 2000, z.end() - 2000);
  EXPECT_LT(correlation(xm, zm), 0.5);
}

TEST(Filters, MovingAverageRemovesASineOfItsWindowsPeriodAndKeepsAConstant) {
  const auto x = sine(1000, 10, 2);  // period 100 samples; the window 101 sees one period + 1
  const auto y = moving_average(x, 101);
  for (std::size_t i = 100; i < y.size() - 100; ++i) ASSERT_NEAR(y[i], 0.0, 0.011) << i;
  const std::vector<double> flat(50, 3.25);
  for (double v : moving_average(flat, 7)) EXPECT_DOUBLE_EQ(v, 3.25);
  EXPECT_THROW(moving_average(flat, 4), std::invalid_argument);
}

}  // namespace
}  // namespace busride::evaluator
