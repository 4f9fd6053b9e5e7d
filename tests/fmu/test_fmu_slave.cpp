// The model behind an exported FMU (fmu::slave), on model data made here: a 1-DOF occupant
// (m, c, k on the seat, relative coordinates) against its analytic step response, steps of any
// length on a ramp, and its state saved and restored. Links no orchestration, so it also runs
// sanitized (scripts/sanitize.sh).
#include <gtest/gtest.h>

#include <cmath>

#include "busride/fmu/slave.hpp"

namespace {
using busride::fmu::model_data;
using busride::fmu::slave;

constexpr double m = 70.0, c = 1200.0, k = 60000.0;

model_data one_dof() {
  model_data d;
  d.strings["kind"] = {"occupant"};
  d.strings["method"] = {"exact"};
  d.strings["points"] = {"head"};
  d.numbers["step_ns"] = 1e6;
  d.numbers["occupant.mass_kg"] = m;
  d.matrices["occupant.M"] = Eigen::MatrixXd::Constant(1, 1, m);
  d.matrices["occupant.C"] = Eigen::MatrixXd::Constant(1, 1, c);
  d.matrices["occupant.K"] = Eigen::MatrixXd::Constant(1, 1, k);
  d.matrices["occupant.G"] = Eigen::MatrixXd::Constant(1, 1, -m);  // −m·a_floor
  // Absolute acceleration q̈_r + a = −(k q + c q̇)/m; the seat's force on the floor k q + c q̇.
  Eigen::MatrixXd out_c(2, 2);
  out_c << -k / m, -c / m, k, c;
  d.matrices["occupant.out.C"] = out_c;
  d.matrices["occupant.out.D"] = Eigen::MatrixXd::Zero(2, 1);
  return d;
}

std::size_t vr(const slave& s, const std::string& name) {
  for (std::size_t i = 0; i < s.variables().size(); ++i)
    if (s.variables()[i].name == name) return i;
  throw std::runtime_error("no " + name);
}

TEST(fmu_slave, one_dof_occupant_follows_its_analytic_step_response) {
  slave s(one_dof());
  const double a0 = 2.0;
  s.set(vr(s, "floor.acc_z"), a0);
  s.initialize(0);
  const double wn = std::sqrt(k / m), zeta = c / (2 * std::sqrt(k * m));
  const double wd = wn * std::sqrt(1 - zeta * zeta);
  for (int step = 1; step <= 400; ++step) {
    s.do_step((step - 1) * 1'000'000LL, 1'000'000);
    const double t = step * 1e-3;
    // q(t) = −(a0/ωn²)(1 − e^(−ζωn t)(cos ωd t + ζ/√(1−ζ²) sin ωd t)), from rest.
    const double e = std::exp(-zeta * wn * t);
    const double s_ = zeta / std::sqrt(1 - zeta * zeta);
    const double q = -a0 / (wn * wn) * (1 - e * (std::cos(wd * t) + s_ * std::sin(wd * t)));
    const double qd = -a0 / (wn * wn) * e * (wn * wn / wd) * std::sin(wd * t);
    const double force = k * q + c * qd;
    EXPECT_NEAR(s.get(vr(s, "seat.force_z")), force, 1e-9 * m * a0) << t;
    EXPECT_NEAR(s.get(vr(s, "head.acc_z")), -force / m, 1e-9 * a0) << t;
  }
}

TEST(fmu_slave, a_ramp_is_exact_at_any_step_and_a_state_reruns_bit_for_bit) {
  auto ramp = [](slave& s, int steps, long long h) {
    for (int i = 0; i < steps; ++i) {
      s.set(vr(s, "floor.acc_z"), 30.0 * static_cast<double>(i * h) / 1e9);
      s.set_derivative(vr(s, "floor.acc_z"), 30.0);
      s.do_step(i * h, h);
    }
    return s.get(vr(s, "seat.force_z"));
  };
  slave fine(one_dof()), coarse(one_dof());
  fine.initialize(0);
  coarse.initialize(0);
  const double f_fine = ramp(fine, 300, 1'000'000), f_coarse = ramp(coarse, 120, 2'500'000);
  EXPECT_NEAR(f_coarse, f_fine, 1e-9 * std::abs(f_fine));
  EXPECT_GT(std::abs(f_fine), 1.0);

  const auto saved = fine.save();
  fine.do_step(fine.time(), 7'000'000);
  const double after = fine.get(vr(fine, "head.acc_z"));
  fine.restore(saved);
  EXPECT_EQ(fine.time(), 300'000'000);
  fine.do_step(fine.time(), 7'000'000);
  EXPECT_EQ(fine.get(vr(fine, "head.acc_z")), after);
  // Bytes of another model, or damaged, are refused and change nothing.
  model_data other = one_dof();
  other.matrices["occupant.K"](0, 0) = 2 * k;
  const auto foreign = slave(other).save();
  const auto before = fine.save();
  EXPECT_THROW(fine.restore(foreign), std::invalid_argument);
  EXPECT_THROW(fine.restore(before.substr(0, before.size() / 2)), std::invalid_argument);
  EXPECT_EQ(fine.save(), before);
}

TEST(fmu_slave, bad_values_and_references_are_named) {
  slave s(one_dof());
  EXPECT_THROW(s.set(vr(s, "head.acc_z"), 1.0), std::invalid_argument);
  EXPECT_THROW(s.set(vr(s, "floor.acc_z"), std::nan("")), std::invalid_argument);
  EXPECT_THROW(s.set(99, 1.0), std::invalid_argument);
  EXPECT_EQ(s.get(vr(s, "total_mass_kg")), m);
  s.initialize(0);
  try {
    s.do_step(5, 1'000'000);
    FAIL() << "a step not at the FMU's time was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("the FMU is at t = 0"), std::string::npos) << e.what();
  }
}

}  // namespace
