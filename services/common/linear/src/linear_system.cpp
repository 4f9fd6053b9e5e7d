#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "busride/linear/linear_system.hpp"

#include "busride/common/error.hpp"

namespace busride::linear {
namespace {

void check_dimensions(const second_order_system& sys) {
  const auto n = sys.mass.rows();
  if (n == 0) throw std::invalid_argument("second_order_system: no degrees of freedom");
  if (sys.mass.cols() != n || sys.damping.rows() != n || sys.damping.cols() != n ||
      sys.stiffness.rows() != n || sys.stiffness.cols() != n || sys.input.rows() != n)
    throw std::invalid_argument(
        "second_order_system: M, C, K must be n×n and G n×m (n = " + std::to_string(n) + ")");
  if (!sys.mass.allFinite() || !sys.damping.allFinite() || !sys.stiffness.allFinite() ||
      !sys.input.allFinite())
    throw std::invalid_argument("second_order_system: non-finite entry in M, C, K or G");
}

// M⁻¹ X via Cholesky; M must be symmetric positive definite (a physical mass matrix).
Eigen::MatrixXd solve_mass(const Eigen::MatrixXd& mass, const Eigen::MatrixXd& rhs) {
  Eigen::LLT<Eigen::MatrixXd> llt(mass);
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("second_order_system: mass matrix is not positive definite");
  return llt.solve(rhs);
}

}  // namespace

state_space to_state_space(const second_order_system& sys) {
  check_dimensions(sys);
  const auto n = sys.dofs();
  const auto m = sys.inputs();
  state_space ss;
  ss.a = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  ss.b = Eigen::MatrixXd::Zero(2 * n, m);
  ss.a.topRightCorner(n, n).setIdentity();
  ss.a.bottomLeftCorner(n, n) = -solve_mass(sys.mass, sys.stiffness);
  ss.a.bottomRightCorner(n, n) = -solve_mass(sys.mass, sys.damping);
  ss.b.bottomRows(n) = solve_mass(sys.mass, sys.input);
  return ss;
}

output_map acceleration_outputs(const second_order_system& sys) {
  check_dimensions(sys);
  const auto n = sys.dofs();
  output_map out;
  out.c.resize(n, 2 * n);
  out.c.leftCols(n) = -solve_mass(sys.mass, sys.stiffness);
  out.c.rightCols(n) = -solve_mass(sys.mass, sys.damping);
  out.d = solve_mass(sys.mass, sys.input);
  out.names = sys.dof_names;
  return out;
}

Eigen::MatrixXcd frequency_response(const second_order_system& sys, double omega_rad_s) {
  check_dimensions(sys);
  if (!std::isfinite(omega_rad_s))
    throw std::invalid_argument("frequency_response: non-finite frequency");
  using cd = std::complex<double>;
  const Eigen::MatrixXcd dynamic = sys.stiffness.cast<cd>() -
                                   omega_rad_s * omega_rad_s * sys.mass.cast<cd>() +
                                   cd(0.0, omega_rad_s) * sys.damping.cast<cd>();
  Eigen::FullPivLU<Eigen::MatrixXcd> lu(dynamic);
  if (!lu.isInvertible())
    throw std::invalid_argument("frequency_response: K − ω²M + jωC is singular at ω = " +
                                std::to_string(omega_rad_s) + " rad/s");
  return lu.solve(sys.input.cast<cd>());
}

std::vector<mode> modal_analysis(const second_order_system& sys) {
  const state_space ss = to_state_space(sys);
  const auto n = sys.dofs();
  Eigen::EigenSolver<Eigen::MatrixXd> solver(ss.a, true);
  if (solver.info() != Eigen::Success)
    throw std::runtime_error("modal_analysis: eigenvalue computation did not converge");
  const Eigen::VectorXcd lambda = solver.eigenvalues();
  const Eigen::MatrixXcd vectors = solver.eigenvectors();

  auto normalised_shape = [&](Eigen::Index column) {
    Eigen::VectorXcd shape = vectors.col(column).head(n);
    Eigen::Index largest = 0;
    shape.cwiseAbs().maxCoeff(&largest);
    if (std::abs(shape(largest)) > 0.0) shape /= shape(largest);
    return shape;
  };

  // Oscillatory modes come as conjugate pairs: keep the member with Im λ > 0. Real eigenvalues
  // (overdamped motion) are paired by magnitude; each pair acts like s² + 2ζωn s + ωn².
  const double scale = std::max(1.0, lambda.cwiseAbs().maxCoeff());
  const double imag_tol = 1e-9 * scale;
  std::vector<mode> modes;
  std::vector<Eigen::Index> real_indices;
  for (Eigen::Index i = 0; i < lambda.size(); ++i) {
    const double im = lambda(i).imag();
    if (std::abs(im) <= imag_tol) {
      real_indices.push_back(i);
    } else if (im > 0.0) {
      const double magnitude = std::abs(lambda(i));
      modes.push_back({im / (2.0 * std::numbers::pi), magnitude / (2.0 * std::numbers::pi),
                       -lambda(i).real() / magnitude, normalised_shape(i)});
    }
  }
  std::sort(real_indices.begin(), real_indices.end(), [&](Eigen::Index a, Eigen::Index b) {
    return std::abs(lambda(a).real()) < std::abs(lambda(b).real());
  });
  for (std::size_t p = 0; p + 1 < real_indices.size(); p += 2) {
    const double l1 = lambda(real_indices[p]).real();
    const double l2 = lambda(real_indices[p + 1]).real();
    const double omega_n = std::sqrt(std::abs(l1 * l2));
    // A rigid-body pair (λ = 0) has ωn = 0: ζ = c/(2√(km)) is infinite, reported as such.
    const double zeta =
        omega_n > 0.0 ? -(l1 + l2) / (2.0 * omega_n) : std::numeric_limits<double>::infinity();
    modes.push_back(
        {0.0, omega_n / (2.0 * std::numbers::pi), zeta, normalised_shape(real_indices[p])});
  }
  std::sort(modes.begin(), modes.end(), [](const mode& a, const mode& b) {
    return a.undamped_frequency_hz < b.undamped_frequency_hz;
  });
  return modes;
}

integrator parse_integrator(const std::string& name) {
  if (name == "cvode") return integrator::cvode;
  if (name == "exact") return integrator::exact;
  throw common::input_error("integrator",
                            "unknown integrator '" + name + "' (expected cvode or exact)");
}

std::string to_string(integrator method) {
  switch (method) {
    case integrator::cvode:
      return "cvode";
    case integrator::exact:
      return "exact";
  }
  return "unknown";
}

std::unique_ptr<stepper> make_stepper(integrator method, const state_space& ss,
                                      common::time_ns step) {
  switch (method) {
    case integrator::cvode:
      return make_cvode_stepper(ss, step);
    case integrator::exact:
      return make_exact_stepper(ss, step);
  }
  throw std::invalid_argument("make_stepper: unknown integrator");
}

std::unique_ptr<stepper> make_end_stop_exact_stepper(const state_space& ss, common::time_ns step,
                                                     const end_stop& stop);
std::unique_ptr<stepper> make_end_stop_cvode_stepper(const state_space& ss, common::time_ns step,
                                                     const end_stop& stop);

std::unique_ptr<stepper> make_stepper(integrator method, const state_space& ss,
                                      common::time_ns step, const end_stop& stop) {
  const auto n = ss.a.rows(), m = ss.b.cols();
  if (stop.c.size() != n || stop.d.size() != m || stop.b.size() != n)
    throw std::invalid_argument("end stop: c, d and b must have the state's and inputs' sizes");
  if (!(stop.limit > 0) || !std::isfinite(stop.limit))
    throw std::invalid_argument("end stop: the limit must be positive");
  if (!(stop.stiffness >= 0) || !std::isfinite(stop.stiffness))
    throw std::invalid_argument("end stop: the stiffness must be zero or positive");
  switch (method) {
    case integrator::cvode:
      return make_end_stop_cvode_stepper(ss, step, stop);
    case integrator::exact:
      return make_end_stop_exact_stepper(ss, step, stop);
  }
  throw std::invalid_argument("make_stepper: unknown integrator");
}

}  // namespace busride::linear
