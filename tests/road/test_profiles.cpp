// Exact shapes of every profile kind against their closed forms, and slopes against both the
// analytic derivative and a central finite difference.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "busride/road/road.hpp"
#include "road.pb.h"

namespace busride::road {
namespace {

constexpr double pi = std::numbers::pi;

// Central difference; h small against every wavelength used here.
double finite_difference(const profile& p, double s, double h = 1e-6) {
  return (p.elevation(s + h) - p.elevation(s - h)) / (2 * h);
}

TEST(SineWaviness, MatchesClosedFormAndSlope) {
  config::Road c;
  c.mutable_sine()->set_amplitude_m(0.02);
  c.mutable_sine()->set_wavelength_m(5.0);
  const auto road = road_model::from_config(c, "test");
  // Quarter wavelength: crest; half: zero crossing falling; 3/4: trough.
  EXPECT_NEAR(road.elevation(left_track, 1.25), 0.02, 1e-15);
  EXPECT_NEAR(road.elevation(left_track, 2.5), 0.0, 1e-15);
  EXPECT_NEAR(road.elevation(left_track, 3.75), -0.02, 1e-15);
  EXPECT_NEAR(road.slope(left_track, 0.0), 0.02 * 2 * pi / 5.0, 1e-15);
  EXPECT_NEAR(road.slope(left_track, 2.5), -0.02 * 2 * pi / 5.0, 1e-15);
  for (double s : {-3.1, 0.37, 1.0, 7.9, 123.4}) {
    EXPECT_NEAR(road.elevation(left_track, s), 0.02 * std::sin(2 * pi * s / 5.0), 1e-14) << s;
    EXPECT_NEAR(road.slope(left_track, s), 0.02 * 2 * pi / 5.0 * std::cos(2 * pi * s / 5.0), 1e-13);
    EXPECT_NEAR(road.slope(left_track, s), finite_difference(road.track(left_track), s), 1e-8);
    // Coherent by default: both tracks identical.
    EXPECT_EQ(road.elevation(left_track, s), road.elevation(right_track, s));
  }
}

TEST(SineWaviness, PhaseShiftsTheWave) {
  config::Road c;
  c.mutable_sine()->set_amplitude_m(0.01);
  c.mutable_sine()->set_wavelength_m(2.0);
  c.mutable_sine()->set_phase_rad(pi / 2);  // sin(x + π/2) = cos(x)
  const auto road = road_model::from_config(c, "test");
  EXPECT_NEAR(road.elevation(left_track, 0.0), 0.01, 1e-15);
  EXPECT_NEAR(road.elevation(left_track, 0.5), 0.0, 1e-15);
}

TEST(SineBump, FullCosineHumpShape) {
  const cosine_bump_profile bump(0.075, 3.7, 10.0);
  EXPECT_EQ(bump.elevation(9.999), 0.0);
  EXPECT_EQ(bump.elevation(13.701), 0.0);
  EXPECT_NEAR(bump.elevation(10.0), 0.0, 1e-18);
  EXPECT_NEAR(bump.elevation(10.0 + 3.7 / 2), 0.075, 1e-15);      // peak H at the middle
  EXPECT_NEAR(bump.elevation(10.0 + 3.7 / 4), 0.075 / 2, 1e-15);  // half height at L/4
  EXPECT_NEAR(bump.elevation(10.0 + 3.7), 0.0, 1e-16);
  // Steepest at L/4 with slope πH/L; zero slope at both ends and at the crest.
  EXPECT_NEAR(bump.slope(10.0 + 3.7 / 4), pi * 0.075 / 3.7, 1e-15);
  EXPECT_NEAR(bump.slope(10.0 + 3 * 3.7 / 4), -pi * 0.075 / 3.7, 1e-15);
  EXPECT_NEAR(bump.slope(10.0), 0.0, 1e-18);
  EXPECT_NEAR(bump.slope(10.0 + 3.7 / 2), 0.0, 1e-16);
  EXPECT_EQ(bump.slope(5.0), 0.0);
  for (double s : {10.1, 11.0, 12.3, 13.6})
    EXPECT_NEAR(bump.slope(s), finite_difference(bump, s), 1e-8);
}

TEST(PulseBump, HalfSineOfTheSourceTestTrack) {
  // 200 mm long, 60 mm high (source Fig. 4.3), starting at 5 m.
  const half_sine_bump_profile bump(0.06, 0.2, 5.0);
  EXPECT_EQ(bump.elevation(4.99), 0.0);
  EXPECT_EQ(bump.elevation(5.21), 0.0);
  EXPECT_NEAR(bump.elevation(5.1), 0.06, 1e-15);
  EXPECT_NEAR(bump.elevation(5.0 + 0.2 / 6), 0.03, 1e-15);  // sin(π/6) = 1/2
  // Slope πH/L at the leading edge, half of it at L/3, −πH/L at the trailing edge (checked on a
  // bump at 0 so that s − x0 = L exactly), a jump back to 0 outside.
  EXPECT_NEAR(bump.slope(5.0), pi * 0.06 / 0.2, 1e-14);
  EXPECT_NEAR(bump.slope(5.0 + 0.2 / 3), pi * 0.06 / 0.2 / 2, 1e-14);
  const half_sine_bump_profile at_zero(0.06, 0.2, 0.0);
  EXPECT_NEAR(at_zero.slope(0.2), -pi * 0.06 / 0.2, 1e-14);
  EXPECT_EQ(at_zero.slope(0.2000001), 0.0);
  EXPECT_EQ(bump.slope(4.0), 0.0);
  for (double s : {5.01, 5.07, 5.13, 5.19})
    EXPECT_NEAR(bump.slope(s), finite_difference(bump, s), 1e-7);
}

TEST(RandomSines, GivenComponentsSumExactly) {
  config::Road c;
  auto* r = c.mutable_random();
  const double a[] = {0.01, 0.004, 0.002}, l[] = {10.0, 2.5, 0.8}, ph[] = {0.0, 1.0, -2.0};
  for (int i = 0; i < 3; ++i) {
    auto* k = r->add_components();
    k->set_amplitude_m(a[i]);
    k->set_wavelength_m(l[i]);
    k->set_phase_rad(ph[i]);
  }
  const auto road = road_model::from_config(c, "test");
  for (double s : {0.0, 0.3, 4.4, 17.0, -8.2}) {
    double z = 0, dz = 0;
    for (int i = 0; i < 3; ++i) {
      z += a[i] * std::sin(2 * pi * s / l[i] + ph[i]);
      dz += a[i] * 2 * pi / l[i] * std::cos(2 * pi * s / l[i] + ph[i]);
    }
    EXPECT_NEAR(road.elevation(left_track, s), z, 1e-15) << s;
    EXPECT_NEAR(road.slope(left_track, s), dz, 1e-14) << s;
    EXPECT_NEAR(road.slope(left_track, s), finite_difference(road.track(left_track), s), 1e-8);
  }
}

TEST(RandomSines, SeededSetHasTheRequestedVarianceAndBand) {
  config::Road c;
  auto* r = c.mutable_random();
  r->set_count(300);
  r->set_min_wavelength_m(0.5);
  r->set_max_wavelength_m(50.0);
  r->set_rms_m(0.005);
  c.set_seed(7);
  c.set_table_step_m(0.0);  // exact path: terms are visible
  const auto road = road_model::from_config(c, "test");
  const auto& sum = dynamic_cast<const cosine_sum_profile&>(road.track(left_track));
  ASSERT_EQ(sum.terms().size(), 300u);
  EXPECT_NEAR(sum.variance(), 0.005 * 0.005, 1e-18);
  for (const auto& t : sum.terms()) {
    EXPECT_GE(t.frequency_cpm, 1.0 / 50.0);
    EXPECT_LE(t.frequency_cpm, 1.0 / 0.5);
    EXPECT_GE(t.phase_rad, 0.0);
    EXPECT_LT(t.phase_rad, 2 * pi);
  }
}

TEST(TabulatedProfile, AgreesWithTheExactSum) {
  // A dense sum up to 10 cycle/m: Hermite error at step 0.01 m is ≈ (2π·10·0.01)^4/384 of the
  // shortest waves' amplitude, far below 1e-4 of the profile's r.m.s.
  const auto terms = iso8608_terms('C', 0.01, 10.0, 1000, 3);
  auto exact = std::make_shared<const cosine_sum_profile>(terms);
  const tabulated_profile table(exact, 0.01);
  const double rms = std::sqrt(exact->variance());
  double slope_rms2 = 0;
  for (const auto& t : terms)
    slope_rms2 += 0.5 * std::pow(t.amplitude_m * 2 * pi * t.frequency_cpm, 2);
  const double slope_rms = std::sqrt(slope_rms2);
  for (double s = -95.3; s < 120.0; s += 3.7171) {
    double z, dz, ze, dze;
    table.evaluate(s, z, dz);
    exact->evaluate(s, ze, dze);
    EXPECT_NEAR(z, ze, 1e-5 * rms) << s;
    EXPECT_NEAR(dz, dze, 2e-3 * slope_rms) << s;
  }
  // Nodes (chunk starts included) are exact up to phasor rounding.
  EXPECT_NEAR(table.elevation(40.96), exact->elevation(40.96), 1e-12);
  EXPECT_NEAR(table.elevation(0.0), exact->elevation(0.0), 1e-13);
}

TEST(RoadModel, RejectsBadTrackIndex) {
  config::Road c;
  c.mutable_sine()->set_amplitude_m(0.01);
  c.mutable_sine()->set_wavelength_m(1.0);
  const auto road = road_model::from_config(c, "test");
  EXPECT_THROW(road.elevation(2, 0.0), std::out_of_range);
  EXPECT_THROW(road.slope(-1, 0.0), std::out_of_range);
}

}  // namespace
}  // namespace busride::road
