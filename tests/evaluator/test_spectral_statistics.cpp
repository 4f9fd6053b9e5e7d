// Welch PSD, spectral peaks, correlation and error measures against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "busride/evaluator/spectral.hpp"
#include "busride/evaluator/statistics.hpp"

namespace ev = busride::evaluator;

namespace {
// Deterministic uniform noise in [-1, 1) (variance 1/3): a 64-bit LCG, no library dependence.
std::vector<double> uniform_noise(std::size_t n, std::uint64_t seed) {
  std::vector<double> x(n);
  for (auto& v : x) {
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    v = static_cast<double>(seed >> 11) / 9007199254740992.0 * 2.0 - 1.0;
  }
  return x;
}
}  // namespace

TEST(Spectral, FftOfImpulseAndCosine) {
  std::vector<std::complex<double>> a(16, 0.0);
  a[0] = 1.0;
  ev::fft(a);
  for (const auto& v : a) EXPECT_NEAR(std::abs(v - 1.0), 0.0, 1e-15);
  std::vector<std::complex<double>> c(64);
  for (int i = 0; i < 64; ++i) c[i] = std::cos(2 * M_PI * 5 * i / 64.0);
  ev::fft(c);
  for (int k = 0; k < 64; ++k)
    EXPECT_NEAR(std::abs(c[k]), (k == 5 || k == 59) ? 32.0 : 0.0, 1e-12) << k;
  std::vector<std::complex<double>> bad(12);
  EXPECT_THROW(ev::fft(bad), std::invalid_argument);
}

TEST(Spectral, WelchWhiteNoiseIntegratesToVariance) {
  const double fs = 1000;
  const auto x = uniform_noise(200000, 42);
  const auto p = ev::welch_psd(x, fs);
  double integral = 0;
  for (double v : p.psd) integral += v * p.resolution_hz;
  EXPECT_NEAR(integral, 1.0 / 3.0, 0.01);
  // Flat one-sided level 2σ²/fs in the middle of the band.
  double mid = 0;
  int count = 0;
  for (std::size_t k = 0; k < p.f_hz.size(); ++k)
    if (p.f_hz[k] > 100 && p.f_hz[k] < 400) {
      mid += p.psd[k];
      ++count;
    }
  EXPECT_NEAR(mid / count, 2.0 / 3.0 / fs, 0.03 * 2.0 / 3.0 / fs);
}

TEST(Spectral, WelchSineHasPowerAndPeakAtItsFrequency) {
  // A sin(2π f t) has power A²/2, all of it within a few bins of f.
  const double fs = 500, A = 1.5;
  std::vector<double> x(50000);
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = A * std::sin(2 * M_PI * 12.0 * i / fs) + 0.3 * std::sin(2 * M_PI * 3.0 * i / fs);
  const auto p = ev::welch_psd(x, fs, {.segment = 1024, .overlap = 0.5});
  double power = 0;
  for (std::size_t k = 0; k < p.f_hz.size(); ++k)
    if (std::abs(p.f_hz[k] - 12.0) < 4 * p.resolution_hz) power += p.psd[k] * p.resolution_hz;
  EXPECT_NEAR(power, A * A / 2, 0.01 * A * A / 2);
  const auto peaks = ev::spectral_peaks(p, 2);
  ASSERT_EQ(peaks.size(), 2u);
  EXPECT_NEAR(peaks[0].f_hz, 12.0, 0.1 * p.resolution_hz + 0.05);
  EXPECT_NEAR(peaks[1].f_hz, 3.0, 0.1 * p.resolution_hz + 0.05);
}

TEST(Spectral, WelchRejectsBadInput) {
  std::vector<double> shortx(4, 0.0);
  EXPECT_THROW(ev::welch_psd(shortx, 100), std::invalid_argument);
  std::vector<double> x(64, 0.0);
  x[3] = std::nan("");
  EXPECT_THROW(ev::welch_psd(x, 100), std::invalid_argument);
  std::vector<double> y(64, 0.0);
  EXPECT_THROW(ev::welch_psd(y, 100, {.segment = 48}), std::invalid_argument);
}

TEST(Statistics, CorrelationClosedForms) {
  std::vector<double> x(100), y(100), z(100), s(1000), c(1000);
  for (int i = 0; i < 100; ++i) {
    x[i] = std::sin(0.3 * i) + 0.01 * i;
    y[i] = 2 * x[i] + 3;
    z[i] = -x[i];
  }
  for (int i = 0; i < 1000; ++i) {  // sin and cos over whole periods are uncorrelated
    s[i] = std::sin(2 * M_PI * i / 100.0);
    c[i] = std::cos(2 * M_PI * i / 100.0);
  }
  EXPECT_NEAR(ev::correlation(x, y), 1.0, 1e-12);
  EXPECT_NEAR(ev::correlation(x, z), -1.0, 1e-12);
  EXPECT_NEAR(ev::correlation(s, c), 0.0, 1e-12);
  const auto m = ev::correlation_matrix({x, y, z});
  ASSERT_EQ(m.size(), 9u);
  EXPECT_EQ(m[0], 1.0);
  EXPECT_NEAR(m[1], 1.0, 1e-12);
  EXPECT_NEAR(m[2 * 3 + 0], -1.0, 1e-12);
  EXPECT_EQ(m[1], m[3]);
  std::vector<double> flat(100, 2.0);
  EXPECT_TRUE(std::isnan(ev::correlation(x, flat)));
}

TEST(Statistics, ErrorMeasuresAndGuardedMape) {
  // Reference 0, 1, 2, ..., 9 and model = reference + 0.5: MAE 0.5, MSE 0.25, RMSE 0.5. MAPE with
  // the 5 % floor (0.45) skips the zero sample: mean of 0.5/k for k = 1..9.
  std::vector<double> ref(10), model(10);
  for (int i = 0; i < 10; ++i) {
    ref[i] = i;
    model[i] = i + 0.5;
  }
  const auto e = ev::compare_series(model, ref);
  EXPECT_NEAR(e.mae, 0.5, 1e-12);
  EXPECT_NEAR(e.mse, 0.25, 1e-12);
  EXPECT_NEAR(e.rmse, 0.5, 1e-12);
  double expected = 0;
  for (int k = 1; k <= 9; ++k) expected += 0.5 / k;
  EXPECT_EQ(e.mape_samples, 9u);
  EXPECT_NEAR(e.mape_percent, 100 * expected / 9, 1e-9);
  EXPECT_NEAR(e.correlation, 1.0, 1e-12);
  // All-zero reference: MAPE undefined, reported as NaN with 0 samples (never infinite).
  std::vector<double> zeros(10, 0.0);
  const auto z = ev::compare_series(model, zeros);
  EXPECT_EQ(z.mape_samples, 0u);
  EXPECT_TRUE(std::isnan(z.mape_percent));
  std::vector<double> shorter(5, 0.0);
  EXPECT_THROW(ev::compare_series(model, shorter), std::invalid_argument);
}
