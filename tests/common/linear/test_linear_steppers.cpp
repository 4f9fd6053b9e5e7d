// The exact (FOH) stepper against closed-form 1-DOF responses, and CVODE against the exact
// stepper on a forced 2-DOF system.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "busride/linear/linear_system.hpp"

namespace busride::linear {
namespace {

constexpr common::time_ns ms = 1'000'000;

second_order_system one_dof(double m, double c, double k) {
  second_order_system sys;
  sys.mass = Eigen::MatrixXd::Constant(1, 1, m);
  sys.damping = Eigen::MatrixXd::Constant(1, 1, c);
  sys.stiffness = Eigen::MatrixXd::Constant(1, 1, k);
  sys.input = Eigen::MatrixXd::Constant(1, 1, 1.0);
  sys.dof_names = {"x"};
  sys.input_names = {"f"};
  return sys;
}

struct damped_oscillator {
  double m, c, k;
  double wn() const { return std::sqrt(k / m); }
  double zeta() const { return c / (2.0 * std::sqrt(k * m)); }
  double wd() const { return wn() * std::sqrt(1.0 - zeta() * zeta()); }
  // Homogeneous solution with x(0) = x0, ẋ(0) = v0 (underdamped).
  double free(double t, double x0, double v0) const {
    const double s = zeta() * wn();
    return std::exp(-s * t) * (x0 * std::cos(wd() * t) + (v0 + s * x0) / wd() * std::sin(wd() * t));
  }
  double free_velocity(double t, double x0, double v0) const {
    const double s = zeta() * wn();
    const double a = x0, b = (v0 + s * x0) / wd();
    return std::exp(-s * t) *
           ((-s * a + wd() * b) * std::cos(wd() * t) + (-s * b - wd() * a) * std::sin(wd() * t));
  }
};

TEST(ExactStepper, FreeDecayMatchesClosedForm) {
  const damped_oscillator osc{15.0, 90.0, 7000.0};
  const auto ss = to_state_space(one_dof(osc.m, osc.c, osc.k));
  auto stepper = make_exact_stepper(ss, 1 * ms);
  const double x0 = 0.01, v0 = -0.2;
  stepper->reset(Eigen::Vector2d(x0, v0));
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(1);
  for (int k = 1; k <= 3000; ++k) {
    stepper->advance(zero, zero);
    const double t = common::to_seconds(common::step_time(k, 1 * ms));
    ASSERT_NEAR(stepper->state()(0), osc.free(t, x0, v0), 1e-12) << "step " << k;
    ASSERT_NEAR(stepper->state()(1), osc.free_velocity(t, x0, v0), 1e-10) << "step " << k;
  }
}

TEST(ExactStepper, RampForceMatchesClosedForm) {
  // m ẍ + c ẋ + k x = r t from rest: x = (r/k)(t − c/k) + e^{−ζωn t}(A cos ωd t + B sin ωd t),
  // A = r c / k², B = (ζ ωn A − r/k) / ωd. A first-order hold carries a ramp exactly.
  const damped_oscillator osc{2.0, 6.0, 800.0};
  const double r = 50.0;  // N/s
  const auto ss = to_state_space(one_dof(osc.m, osc.c, osc.k));
  const common::time_ns h = 5 * ms;
  auto stepper = make_exact_stepper(ss, h);
  stepper->reset(Eigen::Vector2d::Zero());
  const double s = osc.zeta() * osc.wn();
  const double a = r * osc.c / (osc.k * osc.k);
  const double b = (s * a - r / osc.k) / osc.wd();
  for (int k = 1; k <= 400; ++k) {
    const double t0 = common::to_seconds(common::step_time(k - 1, h));
    const double t1 = common::to_seconds(common::step_time(k, h));
    stepper->advance(Eigen::VectorXd::Constant(1, r * t0), Eigen::VectorXd::Constant(1, r * t1));
    const double expected =
        r / osc.k * (t1 - osc.c / osc.k) +
        std::exp(-s * t1) * (a * std::cos(osc.wd() * t1) + b * std::sin(osc.wd() * t1));
    ASSERT_NEAR(stepper->state()(0), expected, 1e-12 + 1e-10 * std::abs(expected)) << k;
  }
}

TEST(CvodeStepper, FreeDecayMatchesClosedForm) {
  const damped_oscillator osc{15.0, 90.0, 7000.0};
  const auto ss = to_state_space(one_dof(osc.m, osc.c, osc.k));
  auto stepper = make_cvode_stepper(ss, 1 * ms);
  const double x0 = 0.01, v0 = -0.2;
  stepper->reset(Eigen::Vector2d(x0, v0));
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(1);
  for (int k = 1; k <= 1000; ++k) {
    stepper->advance(zero, zero);
    const double t = common::to_seconds(common::step_time(k, 1 * ms));
    ASSERT_NEAR(stepper->state()(0), osc.free(t, x0, v0), 1e-6 * x0) << "step " << k;
  }
}

TEST(Steppers, CvodeAgreesWithExactOnForcedTwoDof) {
  // Floor-excited 2-DOF (quarter-car-like) with viscous damping, forced by a two-tone signal.
  second_order_system sys;
  sys.mass = Eigen::Vector2d(40.0, 10.0).asDiagonal();
  sys.stiffness.resize(2, 2);
  sys.stiffness << 60000.0, -20000.0, -20000.0, 20000.0;
  sys.damping.resize(2, 2);
  sys.damping << 900.0, -300.0, -300.0, 300.0;
  sys.input = Eigen::MatrixXd::Identity(2, 2);
  sys.dof_names = {"x1", "x2"};
  sys.input_names = {"f1", "f2"};
  const auto ss = to_state_space(sys);
  const common::time_ns h = 1 * ms;
  auto exact = make_stepper(integrator::exact, ss, h);
  auto cvode = make_stepper(integrator::cvode, ss, h);
  EXPECT_EQ(exact->step(), h);
  EXPECT_EQ(cvode->step(), h);
  auto force = [](common::step_index k) {
    const double t = common::to_seconds(common::step_time(k, 1 * ms));
    return Eigen::Vector2d(100.0 * std::sin(2.0 * std::numbers::pi * 3.0 * t),
                           30.0 * std::sin(2.0 * std::numbers::pi * 11.0 * t + 0.4));
  };
  double max_state = 0.0, max_diff = 0.0;
  for (common::step_index k = 0; k < 2000; ++k) {
    const Eigen::VectorXd u0 = force(k), u1 = force(k + 1);
    exact->advance(u0, u1);
    cvode->advance(u0, u1);
    for (int i = 0; i < 4; ++i) {
      // Compare displacements and velocities each against their own scale.
      max_state = std::max(max_state, std::abs(exact->state()(i)));
    }
    max_diff = std::max(max_diff, (exact->state() - cvode->state()).cwiseAbs().maxCoeff());
  }
  ASSERT_GT(max_state, 1e-3);
  EXPECT_LT(max_diff, 1e-6 * max_state);
  // Displacements alone, relative to their own amplitude.
  EXPECT_LT((exact->state() - cvode->state()).head(2).norm(),
            1e-6 * exact->state().head(2).norm() + 1e-12);
}

TEST(Steppers, RejectBadArguments) {
  const auto ss = to_state_space(one_dof(1.0, 1.0, 1.0));
  EXPECT_THROW(make_exact_stepper(ss, 0), std::invalid_argument);
  EXPECT_THROW(make_cvode_stepper(ss, -5), std::invalid_argument);
  auto stepper = make_exact_stepper(ss, 1 * ms);
  EXPECT_THROW(stepper->reset(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW(stepper->advance(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, NAN)),
               std::invalid_argument);
  auto cvode = make_cvode_stepper(ss, 1 * ms);
  EXPECT_THROW(cvode->advance(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2)),
               std::invalid_argument);
}

TEST(Steppers, CvodeReportsFlagNameWhenStepBudgetIsExhausted) {
  const auto ss = to_state_space(one_dof(1.0, 1.0, 1.0e6));
  cvode_options options;
  options.max_steps = 1;
  auto stepper = make_cvode_stepper(ss, 100 * ms, options);
  stepper->reset(Eigen::Vector2d(1.0, 0.0));
  try {
    stepper->advance(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1));
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("CV_TOO_MUCH_WORK"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace busride::linear
