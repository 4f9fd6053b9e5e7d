// Checks of the linear-systems library against closed forms of 1-DOF and 2-DOF oscillators.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "busride/common/error.hpp"
#include "busride/linear/linear_system.hpp"

namespace busride::linear {
namespace {

constexpr double two_pi = 2.0 * std::numbers::pi;

second_order_system one_dof(double m, double c, double k) {
  second_order_system sys;
  sys.mass = Eigen::MatrixXd::Constant(1, 1, m);
  sys.damping = Eigen::MatrixXd::Constant(1, 1, c);
  sys.stiffness = Eigen::MatrixXd::Constant(1, 1, k);
  sys.input = Eigen::MatrixXd::Constant(1, 1, 1.0);  // a force
  sys.dof_names = {"x"};
  sys.input_names = {"f"};
  return sys;
}

// Ground – k1 – m1 – k2 – m2 chain, undamped unless c1, c2 given.
second_order_system two_dof(double m1, double m2, double k1, double k2, double c1 = 0.0,
                            double c2 = 0.0) {
  second_order_system sys;
  sys.mass = Eigen::Vector2d(m1, m2).asDiagonal();
  sys.stiffness.resize(2, 2);
  sys.stiffness << k1 + k2, -k2, -k2, k2;
  sys.damping.resize(2, 2);
  sys.damping << c1 + c2, -c2, -c2, c2;
  sys.input = Eigen::MatrixXd::Identity(2, 2);
  sys.dof_names = {"x1", "x2"};
  sys.input_names = {"f1", "f2"};
  return sys;
}

TEST(StateSpace, OneDofMatrices) {
  const auto ss = to_state_space(one_dof(2.0, 3.0, 50.0));
  ASSERT_EQ(ss.a.rows(), 2);
  EXPECT_DOUBLE_EQ(ss.a(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(ss.a(0, 1), 1.0);
  EXPECT_DOUBLE_EQ(ss.a(1, 0), -25.0);
  EXPECT_DOUBLE_EQ(ss.a(1, 1), -1.5);
  EXPECT_DOUBLE_EQ(ss.b(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(ss.b(1, 0), 0.5);
}

TEST(StateSpace, AccelerationOutputsReadNewtonsLaw) {
  const auto sys = two_dof(2.0, 1.0, 100.0, 40.0, 3.0, 1.0);
  const auto out = acceleration_outputs(sys);
  Eigen::VectorXd x(4);
  x << 0.01, -0.02, 0.3, 0.1;
  Eigen::VectorXd u(2);
  u << 5.0, -1.0;
  const Eigen::VectorXd q = x.head(2), v = x.tail(2);
  const Eigen::VectorXd expected =
      sys.mass.inverse() * (sys.input * u - sys.damping * v - sys.stiffness * q);
  const Eigen::VectorXd acc = out.c * x + out.d * u;
  EXPECT_NEAR(acc(0), expected(0), 1e-12);
  EXPECT_NEAR(acc(1), expected(1), 1e-12);
  EXPECT_EQ(out.names, sys.dof_names);
}

TEST(StateSpace, RejectsBadMatrices) {
  auto sys = one_dof(1.0, 0.0, 1.0);
  sys.mass(0, 0) = -1.0;
  EXPECT_THROW(to_state_space(sys), std::invalid_argument);
  sys = one_dof(1.0, 0.0, 1.0);
  sys.stiffness(0, 0) = std::nan("");
  EXPECT_THROW(to_state_space(sys), std::invalid_argument);
  sys = one_dof(1.0, 0.0, 1.0);
  sys.input = Eigen::MatrixXd::Ones(2, 1);
  EXPECT_THROW(to_state_space(sys), std::invalid_argument);
}

TEST(FrequencyResponse, OneDofReceptance) {
  const double m = 3.0, c = 12.0, k = 3000.0;
  const auto sys = one_dof(m, c, k);
  for (double f : {0.0, 0.5, 2.0, 5.03, 10.0, 40.0}) {
    const double w = two_pi * f;
    const std::complex<double> expected = 1.0 / std::complex<double>(k - w * w * m, w * c);
    const auto h = frequency_response(sys, w);
    ASSERT_EQ(h.rows(), 1);
    EXPECT_NEAR(std::abs(h(0, 0) - expected), 0.0, 1e-12 * std::abs(expected)) << f << " Hz";
  }
}

TEST(FrequencyResponse, SingularAtUndampedResonanceThrows) {
  const auto sys = one_dof(1.0, 0.0, 4.0);
  EXPECT_THROW(frequency_response(sys, 2.0), std::invalid_argument);
}

TEST(ModalAnalysis, OneDofUnderdamped) {
  const double m = 15.0, c = 300.0, k = 7000.0;  // ζ ≈ 0.46
  const auto modes = modal_analysis(one_dof(m, c, k));
  ASSERT_EQ(modes.size(), 1u);
  const double wn = std::sqrt(k / m);
  const double zeta = c / (2.0 * std::sqrt(k * m));
  ASSERT_LT(zeta, 1.0);
  EXPECT_NEAR(modes[0].undamped_frequency_hz, wn / two_pi, 1e-10);
  EXPECT_NEAR(modes[0].damping_ratio, zeta, 1e-10);
  EXPECT_NEAR(modes[0].frequency_hz, wn * std::sqrt(1.0 - zeta * zeta) / two_pi, 1e-10);
  EXPECT_NEAR(std::abs(modes[0].shape(0)), 1.0, 1e-12);
}

TEST(ModalAnalysis, OneDofOverdampedReportsZetaAboveOne) {
  const double m = 1.0, c = 10.0, k = 4.0;  // ζ = 2.5
  const auto modes = modal_analysis(one_dof(m, c, k));
  ASSERT_EQ(modes.size(), 1u);
  EXPECT_EQ(modes[0].frequency_hz, 0.0);
  EXPECT_NEAR(modes[0].undamped_frequency_hz, 2.0 / two_pi, 1e-10);
  EXPECT_NEAR(modes[0].damping_ratio, 2.5, 1e-10);
}

TEST(ModalAnalysis, TwoDofAnalyticFrequenciesAndShapes) {
  const double m1 = 40.0, m2 = 10.0, k1 = 40000.0, k2 = 20000.0;
  const auto sys = two_dof(m1, m2, k1, k2);
  // det(K − ω²M) = 0  →  m1 m2 ω⁴ − (m1 k2 + m2 (k1 + k2)) ω² + k1 k2 = 0.
  const double a = m1 * m2, b = -(m1 * k2 + m2 * (k1 + k2)), c = k1 * k2;
  const double disc = std::sqrt(b * b - 4.0 * a * c);
  const double w1 = std::sqrt((-b - disc) / (2.0 * a));
  const double w2 = std::sqrt((-b + disc) / (2.0 * a));
  const auto modes = modal_analysis(sys);
  ASSERT_EQ(modes.size(), 2u);
  const double w[2] = {w1, w2};
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(modes[i].undamped_frequency_hz, w[i] / two_pi, 1e-9 * w[i]);
    EXPECT_NEAR(modes[i].frequency_hz, w[i] / two_pi, 1e-9 * w[i]);
    EXPECT_NEAR(modes[i].damping_ratio, 0.0, 1e-9);
    // Second row of (K − ω²M) φ = 0:  φ2 / φ1 = k2 / (k2 − ω² m2).
    const std::complex<double> ratio = modes[i].shape(1) / modes[i].shape(0);
    EXPECT_NEAR(ratio.real(), k2 / (k2 - w[i] * w[i] * m2), 1e-8);
    EXPECT_NEAR(ratio.imag(), 0.0, 1e-8);
    EXPECT_NEAR(modes[i].shape.cwiseAbs().maxCoeff(), 1.0, 1e-12);
  }
}

TEST(Integrator, ParseAndPrint) {
  EXPECT_EQ(parse_integrator("cvode"), integrator::cvode);
  EXPECT_EQ(parse_integrator("exact"), integrator::exact);
  EXPECT_EQ(to_string(integrator::cvode), "cvode");
  EXPECT_EQ(to_string(integrator::exact), "exact");
  EXPECT_THROW(parse_integrator("euler"), common::input_error);
}

}  // namespace
}  // namespace busride::linear
