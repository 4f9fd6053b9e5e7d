// Exact discretisation with a first-order hold. Over one interval u(τ) = u0 + (τ/h)(u1 − u0);
// the augmented state [x; u(τ); u1 − u0] obeys a linear ODE with the constant matrix
//   F = [[A, B, 0], [0, 0, I/h], [0, 0, 0]],
// so exp(F h) = [[Φ, Γ0, Γ1], [0, I, I], [0, 0, I]] gives x1 = Φ x0 + Γ0 u0 + Γ1 (u1 − u0)
// without approximation.
#include <unsupported/Eigen/MatrixFunctions>

#include "busride/linear/linear_system.hpp"
#include "stepper_checks.hpp"

namespace busride::linear {
namespace {

class exact_stepper final : public stepper {
 public:
  exact_stepper(const state_space& ss, common::time_ns step) : step_(step) {
    detail::check_state_space(ss, step, "exact stepper");
    const auto n = ss.a.rows();
    const auto m = ss.b.cols();
    const double h = common::to_seconds(step);
    Eigen::MatrixXd f = Eigen::MatrixXd::Zero(n + 2 * m, n + 2 * m);
    f.topLeftCorner(n, n) = ss.a;
    f.block(0, n, n, m) = ss.b;
    f.block(n, n + m, m, m) = Eigen::MatrixXd::Identity(m, m) / h;
    const Eigen::MatrixXd e = (f * h).exp();
    if (!e.allFinite())
      throw std::invalid_argument(
          "exact stepper: matrix exponential is not finite (A·h too large)");
    phi_ = e.topLeftCorner(n, n);
    gamma0_ = e.block(0, n, n, m);
    gamma1_ = e.block(0, n + m, n, m);
    x_ = Eigen::VectorXd::Zero(n);
    next_ = x_;
  }

  void reset(const Eigen::VectorXd& x0) override {
    detail::check_vector(x0, phi_.rows(), "exact stepper", "initial state");
    x_ = x0;
  }

  void advance(const Eigen::VectorXd& u_begin, const Eigen::VectorXd& u_end) override {
    detail::check_vector(u_begin, gamma0_.cols(), "exact stepper", "input u_begin");
    detail::check_vector(u_end, gamma0_.cols(), "exact stepper", "input u_end");
    next_.noalias() = phi_ * x_;
    next_.noalias() += gamma0_ * u_begin;
    du_ = u_end - u_begin;  // what Eigen would evaluate into a temporary for the product
    next_.noalias() += gamma1_ * du_;
    x_.swap(next_);
  }

  const Eigen::VectorXd& state() const override { return x_; }
  common::time_ns step() const override { return step_; }

 private:
  common::time_ns step_;
  Eigen::MatrixXd phi_, gamma0_, gamma1_;
  Eigen::VectorXd x_, next_;
  Eigen::VectorXd du_;  // u_end − u_begin, reused step after step (no allocation on a step)
};

}  // namespace

std::unique_ptr<stepper> make_exact_stepper(const state_space& ss, common::time_ns step) {
  return std::make_unique<exact_stepper>(ss, step);
}

}  // namespace busride::linear
