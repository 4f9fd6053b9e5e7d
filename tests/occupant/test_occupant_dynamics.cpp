// Time-domain runs of the occupant simulator against the analytic frequency response of the
// model's M, C, K; agreement of the two input modes; no drift; modes against free decay.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <iostream>
#include <numbers>

#include "busride/common/error.hpp"
#include "busride/occupant/occupant_model.hpp"
#include "busride/occupant/occupant_simulator.hpp"

namespace busride::occupant {
namespace {

constexpr double two_pi = 2.0 * std::numbers::pi;
constexpr common::time_ns step_1ms = 1'000'000;

const occupant_model& source_model() {
  static const auto model = load_occupant_model("source-4dof");
  return *model;
}

// Slowest decay rate min |Re λ| of the model: how long transients take to die out.
double slowest_decay_rate(const occupant_model& model) {
  const auto ss = linear::to_state_space(model.absolute_system());
  Eigen::EigenSolver<Eigen::MatrixXd> solver(ss.a, false);
  return solver.eigenvalues().real().cwiseAbs().minCoeff();
}

// Floor moving as a sine of acceleration amplitude `amp`: a = amp·sin ωt.
floor_motion sine_floor(double amp, double omega, common::step_index k, common::time_ns h) {
  const double t = common::to_seconds(common::step_time(k, h));
  return {-amp / (omega * omega) * std::sin(omega * t), -amp / omega * std::cos(omega * t),
          amp * std::sin(omega * t)};
}

struct sine_case {
  input_mode mode;
  linear::integrator method;
};

class SineResponse : public ::testing::TestWithParam<sine_case> {};

TEST_P(SineResponse, SteadyStateMatchesAnalyticTransmissibility) {
  const auto& model = source_model();
  const auto& sys = model.absolute_system();
  const int points = static_cast<int>(model.point_names().size());
  const double settle_s = 12.0 / slowest_decay_rate(model);  // transients below e^-12
  const double amp = 1.0;
  double worst_amplitude_error = 0.0;
  for (double f : {0.5, 1.0, 2.0, 4.0, 5.0, 8.0, 10.0, 20.0}) {  // whole samples per period
    const double w = two_pi * f;
    // Analytic: X = H(jω)·[1; jω]·Z per unit floor displacement; acceleration ratio is the same.
    const Eigen::VectorXcd t_abs =
        linear::frequency_response(sys, w) * Eigen::Vector2cd(1.0, std::complex<double>(0, w));
    const std::complex<double> z_per_a = -1.0 / (w * w);  // Z for unit floor acceleration
    const std::complex<double> force_per_a =
        (sys.input(0, 0) + std::complex<double>(0, w) * sys.input(0, 1)) * (t_abs(0) - 1.0) *
        z_per_a;

    occupant_simulator sim(model, GetParam().method, step_1ms, GetParam().mode);
    sim.initial(sine_floor(amp, w, 0, step_1ms));
    const auto per_period = static_cast<common::step_index>(std::llround(1000.0 / f));
    const auto settle_steps =
        (static_cast<common::step_index>(settle_s * 1000.0) / per_period + 1) * per_period;
    const common::step_index periods = f < 2.0 ? 1 : 4;
    std::vector<std::complex<double>> measured(points + 1, 0.0);
    const common::step_index total = settle_steps + periods * per_period;
    for (common::step_index k = 0; k < total; ++k) {
      const auto r =
          sim.advance(sine_floor(amp, w, k, step_1ms), sine_floor(amp, w, k + 1, step_1ms));
      if (k + 1 <= settle_steps) continue;
      // y = Re(Y)·sin ωt + Im(Y)·cos ωt, i.e. y = Im(Y e^{jωt}) like the input.
      const double t = common::to_seconds(common::step_time(k + 1, step_1ms));
      const std::complex<double> basis(std::sin(w * t), std::cos(w * t));
      for (int p = 0; p < points; ++p) measured[p] += r.acc_mps2[p] * basis;
      measured[points] += r.seat_force_n * basis;
    }
    const double samples = static_cast<double>(periods * per_period);
    for (auto& m : measured) m *= 2.0 / samples / amp;
    for (int p = 0; p < points; ++p) {
      const std::complex<double> expected = t_abs(p);
      worst_amplitude_error = std::max(worst_amplitude_error,
                                       std::abs(std::abs(measured[p]) / std::abs(expected) - 1.0));
      EXPECT_NEAR(std::abs(measured[p]) / std::abs(expected), 1.0, 0.005)
          << model.point_names()[p] << " at " << f << " Hz";
      EXPECT_NEAR(std::abs(measured[p] - expected), 0.0, 0.01 * std::abs(expected))
          << model.point_names()[p] << " phase at " << f << " Hz";
    }
    EXPECT_NEAR(std::abs(measured[points]) / std::abs(force_per_a), 1.0, 0.005)
        << "seat force at " << f << " Hz";
  }
  std::cout << "worst point amplitude error vs analytic FRF (0.5-20 Hz, h = 1 ms): "
            << worst_amplitude_error << "\n";
}

INSTANTIATE_TEST_SUITE_P(
    ModesAndIntegrators, SineResponse,
    ::testing::Values(sine_case{input_mode::floor_acceleration, linear::integrator::exact},
                      sine_case{input_mode::floor_displacement, linear::integrator::exact},
                      sine_case{input_mode::floor_acceleration, linear::integrator::cvode},
                      sine_case{input_mode::floor_displacement, linear::integrator::cvode}),
    [](const auto& info) {
      return to_string(info.param.mode) + "_" + linear::to_string(info.param.method);
    });

// A smooth floor bump of height H over T with z, ż, z̈ in closed form and z̈ continuous
// (zero at both ends): z = (H/4)(1 − cos ωt)², ω = 2π/T, for t < T; z = 0 after.
floor_motion bump_floor(double height, double duration_s, common::step_index k, common::time_ns h) {
  const double t = common::to_seconds(common::step_time(k, h));
  if (t >= duration_s) return {};
  const double w = two_pi / duration_s;
  const double c = std::cos(w * t), s = std::sin(w * t);
  return {height / 4.0 * (1.0 - c) * (1.0 - c), height / 2.0 * (1.0 - c) * w * s,
          height / 2.0 * w * w * (s * s + c - c * c)};
}

struct mode_difference {
  double acceleration, force, state;  // max |difference| / peak, each
};

// Runs the bump through both input modes at step h and returns their largest differences.
mode_difference compare_input_modes(common::time_ns h) {
  const auto& model = source_model();
  occupant_simulator by_acc(model, linear::integrator::exact, h, input_mode::floor_acceleration);
  occupant_simulator by_z(model, linear::integrator::exact, h, input_mode::floor_displacement);
  by_acc.initial(bump_floor(0.06, 0.2, 0, h));
  by_z.initial(bump_floor(0.06, 0.2, 0, h));
  double peak = 0.0, worst = 0.0, peak_force = 0.0, worst_force = 0.0;
  double peak_state = 0.0, worst_state = 0.0;
  const common::step_index steps = common::steps_in(2 * common::ns_per_second, h);
  for (common::step_index k = 0; k < steps; ++k) {
    const auto b = bump_floor(0.06, 0.2, k, h), e = bump_floor(0.06, 0.2, k + 1, h);
    const auto ra = by_acc.advance(b, e);
    const auto rz = by_z.advance(b, e);
    for (std::size_t p = 0; p < ra.acc_mps2.size(); ++p) {
      peak = std::max(peak, std::abs(rz.acc_mps2[p]));
      worst = std::max(worst, std::abs(ra.acc_mps2[p] - rz.acc_mps2[p]));
    }
    peak_force = std::max(peak_force, std::abs(rz.seat_force_n));
    worst_force = std::max(worst_force, std::abs(ra.seat_force_n - rz.seat_force_n));
    // Both states describe the same motion relative to the floor.
    peak_state = std::max(peak_state, by_z.relative_state().cwiseAbs().maxCoeff());
    worst_state = std::max(worst_state,
                           (by_acc.relative_state() - by_z.relative_state()).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(peak, 1.0);
  return {worst / peak, worst_force / peak_force, worst_state / peak_state};
}

TEST(InputModes, AccelerationOnlyAgreesWithDisplacementDriven) {
  // The two modes hold different signals first-order (z̈ vs z, ż), so they differ by O(h²):
  // small at 1 ms, and 16 times smaller at a quarter of the step.
  const auto coarse = compare_input_modes(1'000'000);
  const auto fine = compare_input_modes(250'000);
  std::cout << "acceleration vs displacement mode: max |Δa|/peak = " << coarse.acceleration
            << " (1 ms), " << fine.acceleration
            << " (0.25 ms); max |Δx_rel|/peak = " << coarse.state << " (1 ms), " << fine.state
            << " (0.25 ms)\n";
  EXPECT_LT(coarse.acceleration, 2e-3);
  EXPECT_LT(coarse.force, 2e-3);
  EXPECT_LT(coarse.state, 2e-3);
  EXPECT_LT(fine.acceleration, coarse.acceleration / 10.0);
  EXPECT_LT(fine.state, coarse.state / 10.0);
}

TEST(SeatForce, EqualsMinusTotalMomentumRate) {
  // Newton: the floor links carry the whole occupant, so F_on_floor = −Σ m_i a_i.
  const auto& model = source_model();
  const Eigen::VectorXd masses = model.absolute_system().mass.diagonal();
  for (auto mode : {input_mode::floor_acceleration, input_mode::floor_displacement}) {
    occupant_simulator sim(model, linear::integrator::exact, step_1ms, mode);
    sim.initial({});
    for (common::step_index k = 0; k < 400; ++k) {
      const auto r =
          sim.advance(bump_floor(0.06, 0.2, k, step_1ms), bump_floor(0.06, 0.2, k + 1, step_1ms));
      double momentum_rate = 0.0;
      for (int i = 0; i < 4; ++i) momentum_rate += masses(i) * r.acc_mps2[i];
      ASSERT_NEAR(r.seat_force_n, -momentum_rate, 1e-9 * (1.0 + std::abs(momentum_rate)));
    }
  }
}

TEST(NoDrift, AccelerationBurstReturnsRelativeStateToRest) {
  const auto& model = source_model();
  // bias 0: one full cycle of a 5 Hz sine (zero mean; the floor ends displaced). bias 0.5: a
  // sensor offset that double integration would turn into a ramp; the floor ends with a
  // residual velocity, yet the relative state must still come to rest.
  for (double bias : {0.0, 0.5}) {
    for (auto method : {linear::integrator::exact, linear::integrator::cvode}) {
      occupant_simulator sim(model, method, step_1ms, input_mode::floor_acceleration);
      auto floor_at = [bias](common::step_index k) {
        const double t = common::to_seconds(common::step_time(k, step_1ms));
        floor_motion f;
        if (t < 0.2) f.z_ddot_mps2 = 3.0 * std::sin(two_pi * 5.0 * t) + bias;
        return f;
      };
      sim.initial(floor_at(0));
      double peak = 0.0;
      body_response r;
      for (common::step_index k = 0; k < 6000; ++k) {
        r = sim.advance(floor_at(k), floor_at(k + 1));
        peak = std::max(peak, sim.relative_state().cwiseAbs().maxCoeff());
      }
      ASSERT_GT(peak, 1e-3);
      EXPECT_LT(sim.relative_state().cwiseAbs().maxCoeff(), 1e-9 * peak)
          << linear::to_string(method) << " bias " << bias;
      for (double a : r.acc_mps2) EXPECT_NEAR(a, 0.0, 1e-9);
      EXPECT_NEAR(r.seat_force_n, 0.0, 1e-7);
    }
  }
}

TEST(Modes, EigenfrequenciesAgreeWithFreeDecay) {
  const auto& model = source_model();
  const auto& sys = model.relative_system();
  const auto modes = linear::modal_analysis(sys);
  ASSERT_EQ(modes.size(), 4u);
  const auto ss = linear::to_state_space(sys);
  const int n = sys.dofs();
  int checked = 0;
  for (const auto& mode : modes) {
    if (mode.frequency_hz <= 0.0) continue;  // overdamped: no oscillation to time
    // x(t) = Re([φ; λφ] e^{λt}) is an exact free motion; start there and time its zero
    // crossings (half periods π/ωd) and the decay of |q̇| at crossings (e^{σ π/ωd} each).
    const double wd = two_pi * mode.frequency_hz;
    const double wn = two_pi * mode.undamped_frequency_hz;
    const std::complex<double> lambda(-mode.damping_ratio * wn, wd);
    Eigen::VectorXd x0(2 * n);
    x0.head(n) = mode.shape.real();
    x0.tail(n) = (lambda * mode.shape).real();
    Eigen::Index dof = 0;
    mode.shape.cwiseAbs().maxCoeff(&dof);
    // Step small against the period so the crossings interpolate well.
    const common::time_ns h = 100'000;  // 0.1 ms
    auto stepper = linear::make_exact_stepper(ss, h);
    stepper->reset(x0);
    std::vector<double> crossing_t, crossing_v;
    Eigen::VectorXd previous = x0;
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(1);
    for (common::step_index k = 1; crossing_t.size() < 7 && k < 200000; ++k) {
      stepper->advance(zero, zero);
      const Eigen::VectorXd& x = stepper->state();
      if ((previous(dof) < 0.0) != (x(dof) < 0.0)) {
        const double s = previous(dof) / (previous(dof) - x(dof));
        crossing_t.push_back(common::to_seconds(common::step_time(k - 1, h)) +
                             s * common::to_seconds(h));
        crossing_v.push_back(std::abs(previous(n + dof) + s * (x(n + dof) - previous(n + dof))));
      }
      previous = x;
    }
    ASSERT_GE(crossing_t.size(), 5u) << mode.frequency_hz << " Hz";
    const std::size_t last = crossing_t.size() - 1;
    const double half_period = (crossing_t[last] - crossing_t[0]) / static_cast<double>(last);
    EXPECT_NEAR(1.0 / (2.0 * half_period), mode.frequency_hz, 1e-3 * mode.frequency_hz);
    const double sigma =
        std::log(crossing_v[last] / crossing_v[0]) / (crossing_t[last] - crossing_t[0]);
    EXPECT_NEAR(-sigma / wn, mode.damping_ratio, 0.01 * mode.damping_ratio)
        << mode.frequency_hz << " Hz";
    ++checked;
  }
  EXPECT_GE(checked, 2);
}

TEST(Simulator, RejectsNonFiniteFloorInput) {
  occupant_simulator sim(source_model(), linear::integrator::exact, step_1ms,
                         input_mode::floor_acceleration);
  sim.initial({});
  floor_motion bad;
  bad.z_ddot_mps2 = std::nan("");
  EXPECT_THROW(sim.advance({}, bad), common::input_error);
  EXPECT_EQ(parse_input_mode("acceleration"), input_mode::floor_acceleration);
  EXPECT_EQ(parse_input_mode("displacement"), input_mode::floor_displacement);
  EXPECT_THROW(parse_input_mode("jerk"), common::input_error);
}

}  // namespace
}  // namespace busride::occupant
