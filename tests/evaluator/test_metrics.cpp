// ISO 2631-1 metrics against closed forms and against the ISO 8041-1 time-domain test signals.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "busride/evaluator/metrics.hpp"

namespace ev = busride::evaluator;

namespace {

// ISO 8041-1:2017 Table 6, whole-body: saw-tooth bursts of 100 rad/s, amplitude 1 m/s^2, the
// first at 1 s, repeated every 10 s, in a 60 s record (n_cycles = 0: continuous saw-tooth).
// Each burst starts and ends at zero and ramps up through +1 -> jump to -1 -> ramp back to 0.
std::vector<double> sawtooth_bursts(double fs, int n_cycles) {
  const double period = 2 * M_PI / 100.0;
  const std::size_t n = static_cast<std::size_t>(60.0 * fs);
  std::vector<double> x(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / fs;
    double local;
    if (n_cycles == 0) {
      local = t;
    } else {
      if (t < 1.0) continue;
      local = std::fmod(t - 1.0, 10.0);
      if (local >= n_cycles * period) continue;
    }
    const double phase = local / period - std::floor(local / period);  // 0..1 within a cycle
    x[i] = phase < 0.5 ? 2 * phase : 2 * phase - 2;
  }
  return x;
}

struct table8_row {
  ev::weighting w;
  int cycles;
  double rms, vdv, mtvv_lin, mtvv_exp;
};

}  // namespace

// Expected values: ISO 8041-1:2017 Table 8 (tolerances 10 % on r.m.s. and both MTVV, 12 % on
// VDV), as transcribed in github.com/jmrplens/phonometry tests/reference_data/vibration.py; the
// standard itself was not available to us. Signal per Table 6 (see sawtooth_bursts).
TEST(Metrics, Iso8041SawtoothBurstsTable8) {
  const table8_row rows[] = {
      {ev::weighting::band_limiting, 1, 0.0433, 0.498, 0.137, 0.135},
      {ev::weighting::band_limiting, 4, 0.0865, 0.705, 0.274, 0.258},
      {ev::weighting::band_limiting, 16, 0.173, 0.996, 0.547, 0.437},
      {ev::weighting::band_limiting, 0, 0.546, 1.77, 0.547, 0.549},
      {ev::weighting::wk, 1, 0.0299, 0.323, 0.0944, 0.0922},
      {ev::weighting::wk, 2, 0.0411, 0.38, 0.13, 0.125},
      {ev::weighting::wk, 8, 0.0814, 0.543, 0.257, 0.228},
      {ev::weighting::wk, 0, 0.362, 1.15, 0.364, 0.363},
      {ev::weighting::wd, 1, 0.00669, 0.0779, 0.0212, 0.0197},
      {ev::weighting::wd, 16, 0.0197, 0.115, 0.0611, 0.0481},
  };
  for (double fs : {2000.0, 10000.0})
    for (const auto& r : rows) {
      const auto x = sawtooth_bursts(fs, r.cycles);
      const auto m = ev::evaluate_channel(x, fs, r.w);
      const std::string what = std::string(ev::to_string(r.w)) + " cycles " +
                               std::to_string(r.cycles) + " fs " + std::to_string(int(fs));
      EXPECT_NEAR(m.a_w, r.rms, 0.10 * r.rms) << what;
      EXPECT_NEAR(m.vdv, r.vdv, 0.12 * r.vdv) << what;
      EXPECT_NEAR(m.mtvv, r.mtvv_lin, 0.10 * r.mtvv_lin) << what;
      EXPECT_NEAR(m.mtvv_exponential, r.mtvv_exp, 0.10 * r.mtvv_exp) << what;
    }
}

TEST(Metrics, UnweightedSawtoothBurstsMatchClosedForm) {
  // Derived by hand: a saw-tooth of amplitude 1 has mean square 1/3 and mean fourth power 1/5,
  // so one cycle (T = 2π/100 s) in a 1 s window gives MTVV sqrt(T/3), and six one-cycle bursts
  // in 60 s give r.m.s. sqrt(6T/3/60) and VDV (6T/5)^(1/4).
  const double fs = 10000, T = 2 * M_PI / 100;
  const auto m = ev::evaluate_channel(sawtooth_bursts(fs, 1), fs, ev::weighting::none);
  EXPECT_NEAR(m.a_w, std::sqrt(6 * T / 3 / 60), 2e-3 * m.a_w);
  EXPECT_NEAR(m.vdv, std::pow(6 * T / 5, 0.25), 2e-3 * m.vdv);
  EXPECT_NEAR(m.mtvv, std::sqrt(T / 3), 2e-3 * m.mtvv);
}

TEST(Metrics, SineClosedForms) {
  // 5 Hz sine, amplitude 2, 10 s at 1 kHz: whole periods, so the sampled sums are exact:
  // r.m.s. A/√2, VDV A (3T/8)^(1/4), crest √2, MTVV = r.m.s. (steady).
  const double fs = 1000, A = 2, f = 5;
  std::vector<double> x(10000);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = A * std::sin(2 * M_PI * f * i / fs);
  const auto m = ev::evaluate_channel(x, fs, ev::weighting::none);
  EXPECT_NEAR(m.a_w, A / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(m.vdv, A * std::pow(3.0 * 10 / 8, 0.25), 1e-12);
  EXPECT_NEAR(m.crest_factor, std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(m.mtvv, A / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(m.duration_s, 10.0, 1e-12);
  EXPECT_NEAR(m.vdv_ratio, std::pow(3.0 / 8, 0.25) * std::sqrt(2.0), 1e-9);
}

TEST(Metrics, WeightedSineGetsTableGain) {
  // 6.3 Hz sine through Wk: a_w = |Wk(6.3)|/√2 (transient of the 0.4 Hz high-pass included; it
  // costs < 0.3 % over 60 s).
  const double fs = 1000, f = 6.30957;
  std::vector<double> x(60000);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::sin(2 * M_PI * f * i / fs);
  const auto m = ev::evaluate_channel(x, fs, ev::weighting::wk);
  EXPECT_NEAR(m.a_w, 1.054 / std::sqrt(2.0), 0.003 * m.a_w);
}

TEST(Metrics, OffsetLikeGravityDoesNotRingTheHighPass) {
  // A z accelerometer that includes gravity: 9.81 + sine. Wk removes DC, and with the filter
  // settled on the first sample the result equals the sine alone (same closed form as above);
  // starting at rest instead, the 9.81 step rings the 0.4 Hz high-pass and inflates a_w.
  const double fs = 1000, f = 6.30957;
  std::vector<double> x(60000);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = 9.81 + std::sin(2 * M_PI * f * i / fs);
  const auto settled = ev::evaluate_channel(x, fs, ev::weighting::wk);
  EXPECT_NEAR(settled.a_w, 1.054 / std::sqrt(2.0), 0.003 * settled.a_w);
  ev::evaluation_options at_rest;
  at_rest.settle_on_first_sample = false;
  const auto raw = ev::evaluate_channel(x, fs, ev::weighting::wk, at_rest);
  EXPECT_GT(raw.mtvv, 2 * settled.mtvv);
}

TEST(Metrics, RunningRmsOfRectangularBurst) {
  // Level A for d = 0.4 s: linear MTVV = A sqrt(d/τ); exponential = A sqrt(1 - e^{-d/τ}).
  const double fs = 1000, A = 3, d = 0.4;
  std::vector<double> x(5000, 0.0);
  for (int i = 1000; i < 1400; ++i) x[i] = A;
  const auto m = ev::evaluate_channel(x, fs, ev::weighting::none);
  EXPECT_NEAR(m.mtvv, A * std::sqrt(d), 1e-12);
  EXPECT_NEAR(m.mtvv_exponential, A * std::sqrt(1 - std::exp(-d)), 1e-12);
  EXPECT_NEAR(m.peak, A, 0);
}

TEST(Metrics, ExponentialDecayTimeIso8041Table11) {
  // After a steady signal stops, the exponential running r.m.s. falls to 10 % in 2τ ln 10 =
  // 4.61 s for τ = 1 s (ISO 8041-1 Table 11: 4.61 s ± 0.25 s, as transcribed, see above).
  const double fs = 1000;
  std::vector<double> x(40000, 0.0);
  for (int i = 0; i < 20000; ++i) x[i] = std::sin(2 * M_PI * 15.915 * i / fs);
  const auto r = ev::running_rms_exponential(x, fs, 1.0);
  const double start = r[19999];
  int k = 20000;
  while (k < 40000 && r[k] > 0.1 * start) ++k;
  EXPECT_NEAR((k - 20000) / fs, 4.61, 0.25);
  EXPECT_NEAR((k - 20000) / fs, 2 * std::log(10.0), 0.01);
}

TEST(Metrics, ComfortBandsOverlap) {
  using v = std::vector<std::string>;
  EXPECT_EQ(ev::comfort_bands(0.2), v{"not uncomfortable"});
  EXPECT_EQ(ev::comfort_bands(0.315), v{"a little uncomfortable"});
  EXPECT_EQ(ev::comfort_bands(0.55), (v{"a little uncomfortable", "fairly uncomfortable"}));
  EXPECT_EQ(ev::comfort_bands(0.9), (v{"fairly uncomfortable", "uncomfortable"}));
  EXPECT_EQ(ev::comfort_bands(1.3), (v{"uncomfortable", "very uncomfortable"}));
  EXPECT_EQ(ev::comfort_bands(2.2), (v{"very uncomfortable", "extremely uncomfortable"}));
  EXPECT_EQ(ev::comfort_bands(3.0), v{"extremely uncomfortable"});
}

TEST(Metrics, VectorSumWithAxisFactors) {
  EXPECT_NEAR(ev::vector_sum(0.3, 0.4, 1.2, ev::comfort_seat_factors), 1.3, 1e-12);
  EXPECT_NEAR(ev::vector_sum(0.3, 0.4, 1.2, ev::health_seat_factors),
              std::sqrt(0.42 * 0.42 + 0.56 * 0.56 + 1.44), 1e-12);
}

TEST(Metrics, DailyExposureAndEuValues) {
  // k·a_w = 1.0 m/s^2 for 2 h: A(8) = 1.0·sqrt(2/8) = 0.5 -> at the action value (within);
  // VDV 10 measured over 1 h scaled to 2 h: 10·2^(1/4) = 11.89 -> above 9.1, below 21.
  const auto e = ev::assess_exposure(1.0, 10.0, 3600.0, 2.0);
  EXPECT_NEAR(e.a8, 0.5, 1e-12);
  EXPECT_EQ(e.eu_a8, ev::zone::within);
  EXPECT_NEAR(e.vdv_exposure, 10 * std::pow(2.0, 0.25), 1e-12);
  EXPECT_EQ(e.eu_vdv, ev::zone::within);
  // Caution zone (Formula B.1) at 2 h: 0.45·2 .. 0.9·2 = 0.9 .. 1.8 -> 1.0 is within.
  EXPECT_NEAR(e.caution_lower, 0.9, 1e-12);
  EXPECT_NEAR(e.caution_upper, 1.8, 1e-12);
  EXPECT_EQ(e.health_caution, ev::zone::within);
  EXPECT_EQ(ev::assess_exposure(2.0, 30.0, 28800.0, 8.0).eu_a8, ev::zone::above);
  EXPECT_EQ(ev::assess_exposure(0.2, 1.0, 28800.0, 8.0).health_caution, ev::zone::below);
  EXPECT_THROW(ev::health_caution_zone(0.0), std::invalid_argument);
}

TEST(Metrics, ExposureInChannelMetricsUsesAxisFactor) {
  const double fs = 1000;
  std::vector<double> x(8000);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::sin(2 * M_PI * 5 * i / fs);
  ev::evaluation_options o;
  o.exposure_h = 8.0;
  o.health_k = 1.4;
  const auto m = ev::evaluate_channel(x, fs, ev::weighting::none, o);
  ASSERT_TRUE(m.exposure.has_value());
  EXPECT_NEAR(m.exposure->a8, 1.4 / std::sqrt(2.0), 1e-9);
}

TEST(Metrics, BadSignalsAreRejected) {
  std::vector<double> empty;
  EXPECT_THROW(ev::evaluate_channel(empty, 1000, ev::weighting::wk), std::invalid_argument);
  std::vector<double> with_nan{0.0, 1.0, std::nan(""), 0.0};
  EXPECT_THROW(ev::evaluate_channel(with_nan, 1000, ev::weighting::wk), std::invalid_argument);
  std::vector<double> ok(100, 1.0);
  EXPECT_THROW(ev::evaluate_channel(ok, 100, ev::weighting::wk), std::invalid_argument);
  // A zero signal has no crest factor: reported as 0, not NaN.
  std::vector<double> zero(1000, 0.0);
  const auto m = ev::evaluate_channel(zero, 1000, ev::weighting::wk);
  EXPECT_EQ(m.crest_factor, 0.0);
  EXPECT_EQ(m.a_w, 0.0);
}

// save() / restore() mid-signal: an accumulator restored into a fresh one continues as the
// original does (every figure equal), and a state of another length is refused.
TEST(Metrics, AccumulatorSavedAndRestoredContinuesAsTheOriginal) {
  const double fs = 1000.0;
  ev::channel_accumulator original(fs, ev::weighting::wk);
  for (int i = 0; i < 1500; ++i) original.add(std::sin(0.031 * i) + 0.2 * std::cos(0.7 * i));
  ev::channel_accumulator copy(fs, ev::weighting::wk);
  copy.restore(original.save());
  for (int i = 1500; i < 2500; ++i) {
    const double a = std::sin(0.031 * i) + 0.2 * std::cos(0.7 * i);
    original.add(a);
    copy.add(a);
  }
  const auto x = original.result(), y = copy.result();
  EXPECT_EQ(x.a_w, y.a_w);
  EXPECT_EQ(x.vdv, y.vdv);
  EXPECT_EQ(x.mtvv, y.mtvv);
  EXPECT_EQ(x.peak, y.peak);
  EXPECT_EQ(original.samples(), copy.samples());
  EXPECT_GT(x.mtvv, 0.0);
  ev::channel_accumulator other_rate(500.0, ev::weighting::wk);
  EXPECT_THROW(other_rate.restore(original.save()), std::invalid_argument);
}
