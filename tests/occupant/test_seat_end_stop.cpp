// The seat's travel limit and bump stop (occupant_link.travel_limit_m,
// end_stop_stiffness_n_per_m) through the occupant simulator, in both steppers.
#include <gtest/gtest.h>

#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "busride/common/error.hpp"
#include "busride/occupant/lumped_model.hpp"
#include "busride/occupant/occupant_simulator.hpp"
#include "occupant.pb.h"

namespace busride::occupant {
namespace {

constexpr double limit = 0.02, k_stop = 3e5;

lumped_model model_of(const std::string& text) {
  config::lumped_occupant_model spec;
  if (!google::protobuf::TextFormat::ParseFromString(text, &spec)) ADD_FAILURE() << text;
  return lumped_model(spec, "test", text);
}

// Seat 15 kg on the mount, 60 kg passenger on the cushion, no damping anywhere.
const std::string undamped =
    "masses { name: \"seat\" mass_kg: 15 }\n"
    "masses { name: \"pelvis\" mass_kg: 60 }\n"
    "links { mass: \"seat\" parent: \"floor\" stiffness_n_per_m: 7000 travel_limit_m: 0.02 "
    "end_stop_stiffness_n_per_m: 3e5 }\n"
    "links { mass: \"pelvis\" parent: \"seat\" stiffness_n_per_m: 40000 }\n";

// A drop: the floor, moving down, stops within 50 ms (a half-sine of 30 m/s², 0.95 m/s), and the
// seat and passenger go on into the stop. After the pulse no work is done on them: their energy
// relative to the floor, ½ṙᵀMṙ + ½rᵀKr + the stop's ½k(|r_seat| − limit)², stays.
TEST(SeatEndStop, ADropConservesEnergyWithZeroDampingInBothSteppers) {
  const auto model = model_of(undamped);
  ASSERT_TRUE(model.seat_travel());
  const auto& sys = model.relative_system();
  for (const auto method : {linear::integrator::exact, linear::integrator::cvode}) {
    occupant_simulator seat(model, method, 1'000'000, input_mode::floor_acceleration);
    auto floor_at = [](int k) {
      const double t = k * 1e-3;
      return floor_motion{0, 0, t < 0.05 ? 30.0 * std::sin(std::numbers::pi * t / 0.05) : 0.0};
    };
    seat.initial(floor_at(0));
    auto energy = [&](const Eigen::VectorXd& x) {
      const Eigen::VectorXd q = x.head(2), v = x.tail(2);
      const double over = std::max(0.0, std::abs(q(0)) - limit);
      return 0.5 * v.dot(sys.mass * v) + 0.5 * q.dot(sys.stiffness * q) +
             0.5 * k_stop * over * over;
    };
    double e_after = 0, worst = 0, deepest = 0, peak_force = 0;
    for (int k = 1; k <= 2000; ++k) {
      const auto r = seat.advance(floor_at(k - 1), floor_at(k));
      const auto x = seat.relative_state();
      deepest = std::max(deepest, std::abs(x(0)));
      peak_force = std::max(peak_force, std::abs(r.seat_force_n));
      if (k == 50) e_after = energy(x);
      if (k > 50) worst = std::max(worst, std::abs(energy(x) - e_after) / e_after);
    }
    const auto name = linear::to_string(method);
    EXPECT_GT(deepest, limit) << name << ": the stop was never reached";
    EXPECT_LT(worst, method == linear::integrator::exact ? 1e-9 : 1e-5) << name;
    // Beyond the limit by no more than the stop's static deflection under the peak force.
    EXPECT_LE(deepest - limit, peak_force / k_stop) << name;
  }
}

// The same drop in both input modes and both steppers: one seat travel, whatever the coordinates.
// The steppers of one mode agree to CVODE's tolerance; the modes differ by their input's hold
// (a first-order hold of z and ż is not one of z̈), 4 µm at most here.
TEST(SeatEndStop, BothInputModesAndSteppersAgree) {
  lumped_model model = model_of(undamped);
  std::vector<double> travel[4];
  int i = 0;
  for (const auto mode : {input_mode::floor_acceleration, input_mode::floor_displacement})
    for (const auto method : {linear::integrator::exact, linear::integrator::cvode}) {
      occupant_simulator seat(model, method, 1'000'000, mode);
      // The floor moving down at 1 m/s stops with constant deceleration over 40 ms.
      auto floor_at = [](int k) {
        const double t = k * 1e-3, tc = 0.04;
        if (t < tc) return floor_motion{-t + 0.5 * t * t / tc, -1.0 + t / tc, 1.0 / tc};
        return floor_motion{-0.5 * tc, 0.0, 0.0};
      };
      // Start at rest relative to a floor already moving: the floor's state at k = 0.
      seat.initial(floor_at(0));
      for (int k = 1; k <= 500; ++k) {
        seat.advance(floor_at(k - 1), floor_at(k));
        travel[i].push_back(seat.relative_state()(0));
      }
      ++i;
    }
  const double peak = *std::max_element(travel[0].begin(), travel[0].end(), [](double a, double b) {
    return std::abs(a) < std::abs(b);
  });
  ASSERT_GT(std::abs(peak), limit);
  for (int j = 1; j < 4; ++j)
    for (std::size_t k = 0; k < travel[0].size(); ++k)
      ASSERT_NEAR(travel[j][k], travel[j == 1 ? 0 : 2][k], j == 2 ? 1e-5 : 1e-7)
          << j << " at step " << k;
}

TEST(SeatEndStop, ALimitBelongsToTheSeatsFloorLink) {
  EXPECT_THROW(model_of("masses { name: \"seat\" mass_kg: 15 }\n"
                        "masses { name: \"pelvis\" mass_kg: 60 }\n"
                        "links { mass: \"seat\" parent: \"floor\" stiffness_n_per_m: 7000 }\n"
                        "links { mass: \"pelvis\" parent: \"seat\" stiffness_n_per_m: 40000 "
                        "travel_limit_m: 0.05 }\n"),
               common::input_error);
  EXPECT_THROW(model_of("masses { name: \"seat\" mass_kg: 15 }\n"
                        "links { mass: \"seat\" parent: \"floor\" stiffness_n_per_m: 7000 "
                        "end_stop_stiffness_n_per_m: 1e5 }\n"),
               common::input_error);
  EXPECT_THROW(model_of("masses { name: \"seat\" mass_kg: 15 }\n"
                        "links { mass: \"seat\" parent: \"floor\" stiffness_n_per_m: 7000 "
                        "travel_limit_m: -1 }\n"),
               common::input_error);
}

}  // namespace
}  // namespace busride::occupant
