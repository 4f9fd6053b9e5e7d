// ISO 2631-5:2004 Annex A (shock.hpp) from first principles: the x/y spine model against its
// transfer function, the dose of equal isolated peaks, the daily dose's and R's formulas.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "busride/evaluator/shock.hpp"

namespace busride::evaluator {
namespace {

constexpr double pi = std::numbers::pi;

// Steady-state gain and phase of the 160 Hz x/y model for a sine, against the analog
// H(s) = (2ζω s + ω²)/(s² + 2ζω s + ω²). The exact ramp-invariant discretisation sees the
// sampled sine as the line through its samples, whose fundamental is sinc²(fT) of the sine's:
// (πfT)²/3 = 0.32 % at 5 Hz, hence the 0.5 % bound.
TEST(Shock, SpineModelOfXAndYFollowsItsTransferFunction) {
  for (const double f : {0.5, 1.0, 2.125, 3.0, 5.0}) {
    spine_sdof model;
    const double fs = shock_rate_hz;
    const int settle = static_cast<int>(30 * fs);  // 30 s: e^{−ζω·30} is 1e-38
    const int periods = 10, n = static_cast<int>(std::lround(periods * fs / f));
    std::complex<double> acc(0.0, 0.0);
    for (int k = 0; k < settle + n; ++k) {
      const double y = model.process(std::sin(2 * pi * f * k / fs));
      if (k >= settle) acc += y * std::exp(std::complex<double>(0, -2 * pi * f * k / fs));
    }
    // The projection of y onto e^{jωt} over whole periods: (gain/2)·e^{j(phase − π/2)}.
    const std::complex<double> measured =
        acc * 2.0 / static_cast<double>(n) * std::complex<double>(0, 1);
    const auto expected = spine_sdof::analog_response(f);
    EXPECT_NEAR(std::abs(measured), std::abs(expected), 5e-3 * std::abs(expected)) << f << " Hz";
    EXPECT_NEAR(std::arg(measured), std::arg(expected), 0.5 * pi / 180) << f << " Hz";
  }
  // The model's own figures: unit gain at 0 Hz, resonance near f_n with ζ = 0.22.
  EXPECT_NEAR(std::abs(spine_sdof::analog_response(1e-6)), 1.0, 1e-9);
  const double zeta = spine_xy_damping;
  EXPECT_NEAR(std::abs(spine_sdof::analog_response(spine_xy_natural_hz)),
              std::sqrt(1 + 4 * zeta * zeta) / (2 * zeta), 1e-9);
}

// N equal, isolated peaks of amplitude A: D = (N·A⁶)^(1/6) = A·N^(1/6).
TEST(Shock, DoseOfNEqualIsolatedPeaksIsAN16) {
  const double a = 3.5;
  for (const int n : {1, 2, 7, 64}) {
    std::vector<double> both, positive;
    for (int i = 0; i < n; ++i) {
      for (int k = 1; k < 20; ++k) {
        both.push_back((i % 2 ? -a : a) * std::sin(pi * k / 20));
        positive.push_back(a * std::sin(pi * k / 20));
      }
      for (int k = 0; k < 30; ++k) both.push_back(0.0), positive.push_back(0.0);
    }
    const double expected = a * std::pow(n, 1.0 / 6.0);
    EXPECT_NEAR(dose_of(both, false), expected, 1e-12 * expected) << n;
    EXPECT_NEAR(dose_of(positive, true), expected, 1e-12 * expected) << n;
    // z counts compression only: the negative half of the alternating record is left out.
    EXPECT_NEAR(dose_of(both, true), a * std::pow((n + 1) / 2, 1.0 / 6.0), 1e-12 * a) << n;
  }
}

// The same through the whole method: N identical shocks, each after the models came back to rest,
// give N^(1/6) times the dose of one, on every axis (the z network is nonlinear, yet each shock
// meets it in the same state).
TEST(Shock, IsolatedShocksThroughTheModelsAddAsN16) {
  const double fs = 1000.0;
  auto run = [&](int shocks) {
    shock_accumulator acc(fs);
    const int gap = 10000;  // 10 s (1600 steps of 160 Hz): the x/y ringing is down by e^{-29}
    for (int i = 0; i < shocks; ++i)
      for (int k = 0; k < gap; ++k) {
        const double p = k < 50 ? std::sin(pi * k / 50) : 0.0;  // 50 ms half-sine
        acc.add(4.0 * p, -2.0 * p, 12.0 * p);
      }
    return acc.result();
  };
  const auto one = run(1), five = run(5);
  EXPECT_GT(one.d_x, 1.0);
  EXPECT_GT(one.d_z, 1.0);
  const double g = std::pow(5.0, 1.0 / 6.0);
  EXPECT_NEAR(five.d_x, g * one.d_x, 1e-6 * one.d_x);
  EXPECT_NEAR(five.d_y, g * one.d_y, 1e-6 * one.d_y);
  EXPECT_NEAR(five.d_z, g * one.d_z, 1e-6 * one.d_z);
  // x and y share the model: the y input is −½ the x input, so is every peak.
  EXPECT_NEAR(one.d_y, 0.5 * one.d_x, 1e-9 * one.d_x);
}

// D_kd = D_k (t_d / t_m)^(1/6), S_ed = (Σ (m_k D_kd)⁶)^(1/6), and R of Annex A with the
// ultimate strength S_ui = 6.75 − 0.066 (b + i) MPa and the static stress c = 0.25 MPa.
TEST(Shock, DailyDoseScalesWithExposureTimeAsTheFormulaSays) {
  const double fs = 1000.0;
  auto run = [&](double hours) {
    shock_options o;
    o.daily_exposure_h = hours;
    shock_accumulator acc(fs, o);
    for (int k = 0; k < 5000; ++k) {
      const double t = k / fs;
      const double p = std::fmod(t, 1.0) < 0.05 ? std::sin(pi * std::fmod(t, 1.0) / 0.05) : 0.0;
      acc.add(3.0 * p, 1.0 * p, 15.0 * p);
    }
    return acc.result();
  };
  const auto r1 = run(1.0), r8 = run(8.0);
  EXPECT_DOUBLE_EQ(r1.measured_s, 5.0);
  EXPECT_NEAR(r1.d_zd, r1.d_z * std::pow(3600.0 / 5.0, 1.0 / 6.0), 1e-12 * r1.d_zd);
  EXPECT_NEAR(r8.d_xd / r1.d_xd, std::pow(8.0, 1.0 / 6.0), 1e-12);
  EXPECT_NEAR(r8.d_zd / r1.d_zd, std::pow(8.0, 1.0 / 6.0), 1e-12);
  EXPECT_NEAR(r8.s_ed,
              std::pow(std::pow(0.015 * r8.d_xd, 6) + std::pow(0.035 * r8.d_yd, 6) +
                           std::pow(0.032 * r8.d_zd, 6),
                       1.0 / 6.0),
              1e-12 * r8.s_ed);
  // R is proportional to S_ed; one year at age b + 1 in closed form.
  EXPECT_NEAR(r8.r / r1.r, r8.s_ed / r1.s_ed, 1e-12);
  shock_options one_year;
  one_year.start_age_years = 30;
  one_year.exposure_years = 1;
  one_year.days_per_year = 200;
  EXPECT_NEAR(risk_factor(0.5, one_year),
              0.5 * std::pow(200.0, 1.0 / 6.0) / (6.75 - 0.066 * 31 - 0.25), 1e-12);
  EXPECT_THROW(risk_factor(0.5, shock_options{8.0, 95.0, 10, 240.0}), std::invalid_argument);
  EXPECT_THROW(shock_accumulator(100.0), std::invalid_argument);
}

}  // namespace
}  // namespace busride::evaluator
