// The exact stepper with a bump stop (linear_system.hpp, end_stop). In regime s ∈ {−1, 0, +1}
// (r below −limit, between, above +limit) the end-stop force is −k (r − s·limit), so
//   ẋ = (A − k b c) x + (B − k b d) u + s k limit b      (s ≠ 0),   ẋ = A x + B u   (s = 0):
// linear with the constant as one more input. With the first-order hold the augmented state
// z = [x; u(τ); u̇] (u̇ = (u1 − u0)/h, the constant's rate 0) obeys ż = F_s z exactly, so
// z(τ) = exp(F_s τ) z(0) for any τ. A step that ends in another regime is cut where r crosses
// the limit and continued from there in the next regime.
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <stdexcept>

#include "busride/linear/linear_system.hpp"
#include "stepper_checks.hpp"

namespace busride::linear {
namespace {

class end_stop_exact_stepper final : public stepper {
 public:
  end_stop_exact_stepper(const state_space& ss, common::time_ns step, const end_stop& stop)
      : stop_(stop), step_(step), h_(common::to_seconds(step)), n_(ss.a.rows()), m_(ss.b.cols()) {
    detail::check_state_space(ss, step, "exact stepper with an end stop");
    const auto me = m_ + 1;  // the inputs and the constant 1
    for (int s = -1; s <= 1; ++s) {
      Eigen::MatrixXd a = ss.a;
      Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n_, me);
      b.leftCols(m_) = ss.b;
      if (s != 0) {
        a -= stop.stiffness * stop.b * stop.c;
        b.leftCols(m_) -= stop.stiffness * stop.b * stop.d;
        b.col(m_) = s * stop.stiffness * stop.limit * stop.b;
      }
      Eigen::MatrixXd f = Eigen::MatrixXd::Zero(n_ + 2 * me, n_ + 2 * me);
      f.topLeftCorner(n_, n_) = a;
      f.block(0, n_, n_, me) = b;
      f.block(n_, n_ + me, me, me) = Eigen::MatrixXd::Identity(me, me);
      f_[s + 1] = f;
      full_[s + 1] = (f * h_).exp();
      if (!full_[s + 1].allFinite())
        throw std::invalid_argument(
            "exact stepper with an end stop: matrix exponential is not finite (A·h too large)");
    }
    x_ = Eigen::VectorXd::Zero(n_);
  }

  void reset(const Eigen::VectorXd& x0) override {
    detail::check_vector(x0, n_, "exact stepper with an end stop", "initial state");
    x_ = x0;
  }

  void advance(const Eigen::VectorXd& u_begin, const Eigen::VectorXd& u_end) override {
    detail::check_vector(u_begin, m_, "exact stepper with an end stop", "input u_begin");
    detail::check_vector(u_end, m_, "exact stepper with an end stop", "input u_end");
    const auto me = m_ + 1;
    Eigen::VectorXd z(n_ + 2 * me);
    z << x_, u_begin, 1.0, (u_end - u_begin) / h_, 0.0;
    int s = regime(read(z));
    double t = 0;  // time into the step
    // Each pass ends the step or crosses into the next regime; a stop cannot be crossed more
    // often in one step than this without a contact far shorter than the step.
    for (int pass = 0; pass < 16; ++pass) {
      const double rest = h_ - t;
      Eigen::VectorXd end = t == 0 ? Eigen::VectorXd(full_[s + 1] * z) : propagate(s, z, rest);
      const int s_end = regime(read(end));
      if (s_end == s) {
        z = end;
        t = h_;
        break;
      }
      // The boundary r first meets leaving regime s towards s_end.
      const double boundary = s == 0 ? (s_end > 0 ? stop_.limit : -stop_.limit) : s * stop_.limit;
      const double tau = crossing(s, z, rest, boundary, read(end) - boundary);
      z = propagate(s, z, tau);
      t += tau;
      s = s == 0 ? (s_end > 0 ? 1 : -1) : 0;
      if (t >= h_) break;
    }
    if (t < h_) z = propagate(s, z, h_ - t);
    x_ = z.head(n_);
  }

  const Eigen::VectorXd& state() const override { return x_; }
  common::time_ns step() const override { return step_; }

 private:
  double read(const Eigen::VectorXd& z) const {
    return stop_.c.dot(z.head(n_)) + stop_.d.dot(z.segment(n_, m_));
  }
  int regime(double r) const { return r > stop_.limit ? 1 : (r < -stop_.limit ? -1 : 0); }
  Eigen::VectorXd propagate(int s, const Eigen::VectorXd& z, double tau) const {
    return (f_[s + 1] * tau).exp() * z;
  }
  // The τ in (0, rest] where r(τ) − boundary changes sign, by the Illinois variant of regula
  // falsi on the exact solution of regime s (g_rest: its value at τ = rest).
  double crossing(int s, const Eigen::VectorXd& z, double rest, double boundary,
                  double g_rest) const {
    double lo = 0, g_lo = read(z) - boundary, hi = rest, g_hi = g_rest;
    int side = 0;
    for (int i = 0; i < 100 && hi - lo > 1e-13 * h_; ++i) {
      const double mid = g_lo == g_hi ? 0.5 * (lo + hi) : lo + (hi - lo) * g_lo / (g_lo - g_hi);
      const double g = read(propagate(s, z, mid)) - boundary;
      if ((g > 0) == (g_lo > 0)) {
        lo = mid, g_lo = g;
        if (side == -1) g_hi *= 0.5;
        side = -1;
      } else {
        hi = mid, g_hi = g;
        if (side == 1) g_lo *= 0.5;
        side = 1;
      }
      if (g == 0) return mid;
    }
    return hi;  // the regime has just changed there
  }

  end_stop stop_;
  common::time_ns step_;
  double h_;
  Eigen::Index n_, m_;
  Eigen::MatrixXd f_[3], full_[3];
  Eigen::VectorXd x_;
};

}  // namespace

double end_stop::force(double r) const {
  if (r > limit) return -stiffness * (r - limit);
  if (r < -limit) return -stiffness * (r + limit);
  return 0.0;
}

std::unique_ptr<stepper> make_end_stop_exact_stepper(const state_space& ss, common::time_ns step,
                                                     const end_stop& stop) {
  return std::make_unique<end_stop_exact_stepper>(ss, step, stop);
}

}  // namespace busride::linear
