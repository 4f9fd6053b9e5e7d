// ISO 8608 classes: Gd(n0) table, the synthesis amplitudes √(2·Gd(n_i)·Δn), the variance of a
// long sampled profile against σ² = Gd(n0)·n0²·(1/n1 − 1/n2), and a Welch PSD against the
// class line decade by decade.
#include <gtest/gtest.h>

#include <unsupported/Eigen/FFT>

#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "busride/road/road.hpp"
#include "road.pb.h"

namespace busride::road {
namespace {

constexpr double pi = std::numbers::pi;

TEST(Iso8608, ClassTable) {
  // ISO 8608 Table: geometric means of the classes, 1e-6 m³ at n0 = 0.1 cycle/m.
  const double expected[] = {16, 64, 256, 1024, 4096, 16384, 65536, 262144};
  for (int i = 0; i < 8; ++i)
    EXPECT_DOUBLE_EQ(iso8608_gd0(static_cast<char>('A' + i)), expected[i] * 1e-6);
  EXPECT_THROW(iso8608_gd0('I'), std::invalid_argument);
  EXPECT_THROW(iso8608_gd0('a' - 1), std::invalid_argument);
  // n^-2 law: one decade up is 100 times less.
  EXPECT_DOUBLE_EQ(iso8608_psd('C', 1.0), 256e-6 / 100);
  EXPECT_DOUBLE_EQ(iso8608_psd('C', 0.01), 256e-6 * 100);
  // Class C, 0.01–10 cycle/m: σ² = 256e-6 · 0.01 · (100 − 0.1) m².
  EXPECT_DOUBLE_EQ(iso8608_variance('C', 0.01, 10.0), 256e-6 * 0.01 * 99.9);
}

TEST(Iso8608, AmplitudesAreSquareRootOfTwoGdDn) {
  const int terms = 1000;
  const auto t = iso8608_terms('D', 0.01, 10.0, terms, 42);
  ASSERT_EQ(t.size(), static_cast<std::size_t>(terms));
  const double dn = (10.0 - 0.01) / terms;
  double sum_half_a2 = 0;
  for (int i = 0; i < terms; ++i) {
    const double lo = 0.01 + i * dn, hi = lo + dn;
    const double n = std::sqrt(lo * hi);
    EXPECT_NEAR(t[i].frequency_cpm, n, 1e-12);
    const double gd = 1024e-6 * std::pow(n / 0.1, -2.0);
    EXPECT_NEAR(t[i].amplitude_m, std::sqrt(2 * gd * dn), 1e-12 * t[i].amplitude_m + 1e-18);
    sum_half_a2 += 0.5 * t[i].amplitude_m * t[i].amplitude_m;
  }
  // Σ a²/2 is the variance; with the square root omitted (the source's eq. 3.5) it would not be.
  EXPECT_NEAR(sum_half_a2, 1024e-6 * 0.01 * (1 / 0.01 - 1 / 10.0), 1e-9 * sum_half_a2);
}

config::Road iso_road(const std::string& cls, std::uint64_t seed) {
  config::Road c;
  c.mutable_iso8608()->set_road_class(cls);
  c.set_seed(seed);
  return c;
}

// Sample variance of z over [0, length) of one track, sampled every `dx`.
double sample_variance(const road_model& road, int track, double length, double dx,
                       std::vector<double>* out = nullptr) {
  const auto n = static_cast<std::size_t>(length / dx);
  double sum = 0, sum2 = 0;
  if (out) out->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double z = road.elevation(track, static_cast<double>(i) * dx);
    if (out) (*out)[i] = z;
    sum += z;
    sum2 += z * z;
  }
  const double mean = sum / static_cast<double>(n);
  return sum2 / static_cast<double>(n) - mean * mean;
}

TEST(Iso8608, LongProfileVarianceWithinThreePercentForClassesAToE) {
  // 2 km: with lines Δn ≈ 0.01 cycle/m apart the cross terms average out (∝ 1/(2πΔn·L),
  // below 1 % here). Both tracks of class C, the left track of the others.
  for (char k = 'A'; k <= 'E'; ++k) {
    const auto road = road_model::from_config(iso_road(std::string(1, k), 100 + k), "test");
    const double sigma2 = 16e-6 * std::pow(4.0, k - 'A') * 0.1 * 0.1 * (1 / 0.01 - 1 / 10.0);
    for (int track : {left_track, right_track}) {
      if (track == right_track && k != 'C') continue;
      const double v = sample_variance(road, track, 2000.0, 0.0501);
      EXPECT_NEAR(v / sigma2, 1.0, 0.03) << "class " << k << " track " << track;
    }
  }
}

// One-sided Welch PSD (Hann window, 50 % overlap) of samples spaced dx; returns PSD per bin
// (m²/(cycle/m)) with bin spacing 1/(nseg·dx).
std::vector<double> welch_psd(const std::vector<double>& x, double dx, std::size_t nseg) {
  std::vector<double> w(nseg);
  double w2 = 0;
  for (std::size_t i = 0; i < nseg; ++i) {
    w[i] = 0.5 - 0.5 * std::cos(2 * pi * static_cast<double>(i) / static_cast<double>(nseg));
    w2 += w[i] * w[i];
  }
  Eigen::FFT<double> fft;
  std::vector<double> psd(nseg / 2 + 1, 0.0);
  std::vector<double> seg(nseg);
  std::vector<std::complex<double>> spec;
  int segments = 0;
  for (std::size_t start = 0; start + nseg <= x.size(); start += nseg / 2) {
    double mean = 0;
    for (std::size_t i = 0; i < nseg; ++i) mean += x[start + i];
    mean /= static_cast<double>(nseg);
    for (std::size_t i = 0; i < nseg; ++i) seg[i] = (x[start + i] - mean) * w[i];
    fft.fwd(spec, seg);
    for (std::size_t k = 0; k < psd.size(); ++k) psd[k] += std::norm(spec[k]);
    ++segments;
  }
  const double fs = 1.0 / dx;
  for (std::size_t k = 0; k < psd.size(); ++k) {
    const double one_sided = (k == 0 || k == nseg / 2) ? 1.0 : 2.0;
    psd[k] *= one_sided / (fs * w2 * segments);
  }
  return psd;
}

TEST(Iso8608, WelchPsdFollowsTheClassLineInEachDecade) {
  const auto road = road_model::from_config(iso_road("C", 5), "test");
  const double dx = 0.025;           // Nyquist 20 cycle/m, above the 10 cycle/m band edge
  const std::size_t nseg = 1 << 14;  // 409.6 m segments: 0.0024 cycle/m resolution
  std::vector<double> z;
  sample_variance(road, left_track, 2000.0, dx, &z);
  const auto psd = welch_psd(z, dx, nseg);
  const double df = 1.0 / (static_cast<double>(nseg) * dx);
  for (double lo : {0.01, 0.1, 1.0}) {
    const double hi = 10 * lo;
    double measured = 0, line = 0;
    int bins = 0;
    for (std::size_t k = 1; k < psd.size(); ++k) {
      const double n = static_cast<double>(k) * df;
      if (n < lo || n >= hi) continue;
      measured += psd[k];
      line += 256e-6 * std::pow(n / 0.1, -2.0);
      ++bins;
    }
    ASSERT_GT(bins, 10);
    const double db = 10 * std::log10(measured / line);
    EXPECT_LT(std::abs(db), 1.5) << "decade " << lo << "–" << hi << ": " << db << " dB";
  }
}

TEST(Iso8608, SeedsAreReproducibleAndDistinct) {
  const auto a = road_model::from_config(iso_road("C", 11), "test");
  const auto b = road_model::from_config(iso_road("C", 11), "test");
  const auto c = road_model::from_config(iso_road("C", 12), "test");
  double max_diff_same = 0, max_diff_other = 0;
  for (double s = 0; s < 200; s += 1.37) {
    max_diff_same = std::max(max_diff_same, std::abs(a.elevation(0, s) - b.elevation(0, s)));
    max_diff_other = std::max(max_diff_other, std::abs(a.elevation(0, s) - c.elevation(0, s)));
  }
  EXPECT_EQ(max_diff_same, 0.0);
  EXPECT_GT(max_diff_other, 1e-3);  // σ ≈ 16 mm for class C
}

}  // namespace
}  // namespace busride::road
