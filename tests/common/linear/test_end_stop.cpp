// The bump stop (end_stop) in both steppers: a drop onto an undamped seat conserves energy, and
// the deepest travel is where the drop's kinetic energy has gone into the spring and the stop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "busride/linear/linear_system.hpp"

namespace busride::linear {
namespace {

constexpr double m = 75, k = 7000, k_stop = 2e5, limit = 0.02, v0 = -1.5;

struct drop {
  double energy_error = 0;  // max |E(t) − E(0)| / E(0)
  double deepest = 0;       // min r
  double peak_force = 0;    // max |spring + stop force|
};

// A mass on an undamped spring and the stop, released at r = 0 with velocity v0 (a passenger
// landing on the seat), the floor still: 2 s at 1 kHz.
drop run(integrator method) {
  second_order_system sys;
  sys.mass = Eigen::MatrixXd::Constant(1, 1, m);
  sys.damping = Eigen::MatrixXd::Zero(1, 1);
  sys.stiffness = Eigen::MatrixXd::Constant(1, 1, k);
  sys.input = Eigen::MatrixXd::Constant(1, 1, -m);  // −M·1·a_floor (relative coordinate)
  sys.dof_names = {"seat"};
  sys.input_names = {"a_floor"};
  end_stop stop;
  stop.c = Eigen::RowVector2d(1, 0);
  stop.d = Eigen::RowVectorXd::Zero(1);
  stop.b = Eigen::Vector2d(0, 1 / m);
  stop.limit = limit;
  stop.stiffness = k_stop;
  auto s = make_stepper(method, to_state_space(sys), 1'000'000, stop);
  s->reset(Eigen::Vector2d(0, v0));
  const Eigen::VectorXd u = Eigen::VectorXd::Zero(1);
  auto energy = [&](const Eigen::VectorXd& x) {
    const double f = stop.force(x(0));
    return 0.5 * m * x(1) * x(1) + 0.5 * k * x(0) * x(0) + 0.5 * f * f / k_stop;
  };
  const double e0 = energy(s->state());
  drop d;
  for (int i = 0; i < 2000; ++i) {
    s->advance(u, u);
    const auto& x = s->state();
    d.energy_error = std::max(d.energy_error, std::abs(energy(x) - e0) / e0);
    d.deepest = std::min(d.deepest, x(0));
    d.peak_force = std::max(d.peak_force, std::abs(k * x(0) - stop.force(x(0))));
  }
  return d;
}

TEST(EndStop, ADropOntoAnUndampedSeatConservesEnergyInBothSteppers) {
  // Deepest travel r_p: ½ m v0² = ½ k r_p² + ½ k_stop (r_p − limit)².
  const double a = k + k_stop, b = -2 * k_stop * limit, c = k_stop * limit * limit - m * v0 * v0;
  const double r_p = (-b + std::sqrt(b * b - 4 * a * c)) / (2 * a);
  ASSERT_GT(r_p, 2 * limit);  // the stop takes most of the drop
  for (const auto method : {integrator::exact, integrator::cvode}) {
    const auto d = run(method);
    EXPECT_LT(d.energy_error, method == integrator::exact ? 1e-9 : 1e-6) << to_string(method);
    // Sampled at 1 kHz, the deepest sample misses the turning point by at most ½·r̈·(h/2)².
    EXPECT_NEAR(-d.deepest, r_p, 2e-5) << to_string(method);
    // Beyond the limit by no more than the stop's static deflection under the peak force.
    EXPECT_LE(-d.deepest - limit, d.peak_force / k_stop) << to_string(method);
  }
}

TEST(EndStop, BadStopsAreRefused) {
  state_space ss{Eigen::Matrix2d{{0, 1}, {-1, 0}}, Eigen::Vector2d(0, 1)};
  end_stop stop{Eigen::RowVector2d(1, 0), Eigen::RowVectorXd::Zero(1), Eigen::Vector2d(0, 1), 0.0,
                1.0};
  EXPECT_THROW(make_stepper(integrator::exact, ss, 1'000'000, stop), std::invalid_argument);
  stop.limit = 0.1;
  stop.c = Eigen::RowVector3d(1, 0, 0);
  EXPECT_THROW(make_stepper(integrator::cvode, ss, 1'000'000, stop), std::invalid_argument);
}

}  // namespace
}  // namespace busride::linear
