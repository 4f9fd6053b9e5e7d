// Wheel inputs: rear contacts see the front profile delayed by wheelbase/speed, elevation rate
// is slope·speed, bumps placed by lead-in are met after the lead-in, tracks by the sign of y.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "busride/common/error.hpp"
#include "busride/road/road.hpp"
#include "road.pb.h"

namespace busride::road {
namespace {

constexpr double pi = std::numbers::pi;
using common::time_ns;

// Front axle 2.0 m ahead of the CG, rear 2.0 m behind: wheelbase 4.0 m. Track 1.7 m.
std::vector<contact> four_wheels() {
  return {{"front_left", 2.0, 0.85},
          {"front_right", 2.0, -0.85},
          {"rear_left", -2.0, 0.85},
          {"rear_right", -2.0, -0.85}};
}

config::Road iso_c(config::TrackMode tracks) {
  config::Road c;
  c.mutable_iso8608()->set_road_class("C");
  c.set_seed(99);
  c.set_tracks(tracks);
  return c;
}

TEST(WheelInputSampler, RearSeesFrontDelayedByWheelbaseOverSpeed) {
  const auto road = road_model::from_config(iso_c(config::INDEPENDENT), "test");
  const double v = 10.0;              // m/s
  const time_ns delay = 400'000'000;  // 4.0 m / 10 m/s, exact in ns
  const wheel_input_sampler sampler(road, four_wheels(), v, 50.0);
  Eigen::VectorXd z_now(4), r_now(4), z_then(4), r_then(4);
  for (time_ns t = delay; t < delay + 2'000'000'000; t += 37'000'000) {
    sampler.sample(t, z_now, r_now);
    sampler.sample(t - delay, z_then, r_then);
    EXPECT_NEAR(z_now(2), z_then(0), 1e-12) << t;  // rear-left now = front-left then
    EXPECT_NEAR(z_now(3), z_then(1), 1e-12) << t;
    EXPECT_NEAR(r_now(2), r_then(0), 1e-10) << t;
    EXPECT_NEAR(r_now(3), r_then(1), 1e-10) << t;
  }
}

TEST(WheelInputSampler, ElevationRateIsSlopeTimesSpeedAndContactsUseTheirTrack) {
  config::Road c;
  c.mutable_sine()->set_amplitude_m(0.02);
  c.mutable_sine()->set_wavelength_m(5.0);
  c.set_tracks(config::LEFT_ONLY);
  const auto road = road_model::from_config(c, "test");
  const double v = 40.0 / 3.6, start = 3.0;
  const wheel_input_sampler sampler(road, four_wheels(), v, start);
  Eigen::VectorXd z(4), rate(4);
  for (time_ns t = 0; t < 1'000'000'000; t += 50'000'000) {
    sampler.sample(t, z, rate);
    const double s_front = start + v * common::to_seconds(t) + 2.0;
    // z(t) = A·sin(2π(s0 + v t)/λ) → ż = A·(2π v/λ)·cos(...): excitation frequency v/λ.
    EXPECT_NEAR(z(0), 0.02 * std::sin(2 * pi * s_front / 5.0), 1e-14);
    EXPECT_NEAR(rate(0), 0.02 * 2 * pi * v / 5.0 * std::cos(2 * pi * s_front / 5.0), 1e-12);
    EXPECT_EQ(z(1), 0.0);  // right track flat
    EXPECT_EQ(rate(1), 0.0);
    EXPECT_EQ(z(3), 0.0);
    EXPECT_DOUBLE_EQ(sampler.contact_s(0, t), s_front);
  }
}

TEST(WheelInputSampler, LeadInBumpIsMetByTheFrontWheelAfterTheLeadIn) {
  config::Road c;
  c.mutable_pulse_bump()->set_height_m(0.06);
  c.mutable_pulse_bump()->set_length_m(0.2);
  c.mutable_pulse_bump()->set_lead_in_m(5.0);
  const auto road = road_model::from_config(c, "test");
  ASSERT_TRUE(road.has_lead_in());
  const double v = 10.0;
  const wheel_input_sampler sampler(road, four_wheels(), v, 100.0);
  Eigen::VectorXd z(4), rate(4);
  // Front wheels reach the bump's start after 5 m (0.5 s) and its crest 0.1 m later.
  sampler.sample(490'000'000, z, rate);
  EXPECT_EQ(z(0), 0.0);
  sampler.sample(510'000'000, z, rate);  // 0.1 m into the bump: z = H·sin(π/2)
  EXPECT_NEAR(z(0), 0.06, 1e-12);
  EXPECT_NEAR(z(1), 0.06, 1e-12);  // coherent: both front wheels
  EXPECT_EQ(z(2), 0.0);            // rear axle still 4 m short
  sampler.sample(910'000'000, z, rate);
  EXPECT_NEAR(z(2), 0.06, 1e-12);
  EXPECT_NEAR(z(0), 0.0, 0.0);
  // Rate at the leading edge: πH/L·v.
  sampler.sample(500'000'000, z, rate);
  EXPECT_NEAR(rate(0), pi * 0.06 / 0.2 * v, 1e-9);
}

TEST(WheelInputSampler, TracksIndependentCoherentAndCorrelated) {
  // Seeded random set with many equal terms, so the left/right correlation coefficient of one
  // realisation is close to its expectation (≈ ±0.02 spread).
  const auto make = [](config::TrackMode mode, double rho) {
    config::Road c;
    auto* r = c.mutable_random();
    r->set_count(2000);
    r->set_min_wavelength_m(1.0);
    r->set_max_wavelength_m(20.0);
    r->set_rms_m(0.01);
    c.set_seed(5);
    c.set_tracks(mode);
    if (mode == config::CORRELATED) c.set_correlation(rho);
    c.set_table_step_m(0.1);
    return road_model::from_config(c, "test");
  };
  const auto correlation = [](const road_model& road) {
    double sl = 0, sr = 0, sll = 0, srr = 0, slr = 0;
    int n = 0;
    for (double s = 0; s < 4000; s += 0.173) {
      const double l = road.elevation(left_track, s), r = road.elevation(right_track, s);
      sl += l, sr += r, sll += l * l, srr += r * r, slr += l * r, ++n;
    }
    const double ml = sl / n, mr = sr / n;
    return (slr / n - ml * mr) / std::sqrt((sll / n - ml * ml) * (srr / n - mr * mr));
  };
  const auto coherent = make(config::COHERENT, 0);
  for (double s : {0.0, 3.3, 77.7}) EXPECT_EQ(coherent.elevation(0, s), coherent.elevation(1, s));
  EXPECT_NEAR(correlation(make(config::INDEPENDENT, 0)), 0.0, 0.1);
  EXPECT_NEAR(correlation(make(config::CORRELATED, 0.6)), 0.6, 0.1);
  EXPECT_NEAR(correlation(make(config::CORRELATED, 1.0)), 1.0, 1e-9);
}

TEST(WheelInputSampler, RejectsBadContactsAndSpeed) {
  config::Road c;
  c.mutable_sine()->set_amplitude_m(0.01);
  c.mutable_sine()->set_wavelength_m(1.0);
  const auto road = road_model::from_config(c, "test");
  EXPECT_THROW(wheel_input_sampler(road, {{"centre", 1.0, 0.0}}, 10.0), common::input_error);
  EXPECT_THROW(wheel_input_sampler(road, four_wheels(), std::nan("")), common::input_error);
  EXPECT_THROW(wheel_input_sampler(road, four_wheels(), -1.0), common::input_error);
  EXPECT_THROW(wheel_input_sampler(road, {}, 10.0), common::input_error);
  const wheel_input_sampler ok(road, four_wheels(), 10.0);
  Eigen::VectorXd z(3), r(4);
  EXPECT_THROW(ok.sample(0, z, r), std::invalid_argument);
}

}  // namespace
}  // namespace busride::road
