// CVODE (BDF, dense direct linear solver, analytic Jacobian A) on ẋ = A x + B u(t), u(t) the
// first-order hold over the interval. The integrator is re-initialised at every communication
// point, so it solves exactly the same problem per interval as the exact stepper.
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "busride/linear/linear_system.hpp"
#include "stepper_checks.hpp"

namespace busride::linear {
namespace {

struct context_deleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct vector_deleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct matrix_deleter {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct solver_deleter {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
struct cvode_deleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};

std::string flag_name(int flag) {
  char* raw = CVodeGetReturnFlagName(flag);  // malloc'd by SUNDIALS
  std::string name = raw ? raw : std::to_string(flag);
  std::free(raw);
  return name;
}

class cvode_stepper final : public stepper {
 public:
  cvode_stepper(const state_space& ss, common::time_ns step, const cvode_options& options,
                std::optional<end_stop> stop = std::nullopt)
      : a_(ss.a), b_(ss.b), stop_(std::move(stop)), step_(step), h_(common::to_seconds(step)) {
    detail::check_state_space(ss, step, "cvode stepper");
    if (!(options.relative_tolerance > 0.0) || !(options.absolute_tolerance > 0.0) ||
        options.max_steps <= 0)
      throw std::invalid_argument("cvode stepper: tolerances and max_steps must be positive");
    const auto n = static_cast<sunindextype>(a_.rows());
    u_begin_ = Eigen::VectorXd::Zero(b_.cols());
    u_slope_ = Eigen::VectorXd::Zero(b_.cols());
    x_ = Eigen::VectorXd::Zero(a_.rows());

    SUNContext ctx = nullptr;
    if (SUNContext_Create(nullptr, &ctx) != 0 || !ctx)
      throw std::runtime_error("cvode stepper: SUNContext_Create failed");
    context_.reset(ctx);
    y_.reset(N_VNew_Serial(n, context_.get()));
    jacobian_.reset(SUNDenseMatrix(n, n, context_.get()));
    if (!y_ || !jacobian_) throw std::runtime_error("cvode stepper: out of memory");
    solver_.reset(SUNLinSol_Dense(y_.get(), jacobian_.get(), context_.get()));
    mem_.reset(CVodeCreate(CV_BDF, context_.get()));
    if (!solver_ || !mem_) throw std::runtime_error("cvode stepper: out of memory");
    load_state();
    check(CVodeSetErrHandlerFn(mem_.get(), &cvode_stepper::on_error, this), "CVodeSetErrHandlerFn");
    check(CVodeInit(mem_.get(), &cvode_stepper::rhs, 0.0, y_.get()), "CVodeInit");
    check(CVodeSetUserData(mem_.get(), this), "CVodeSetUserData");
    check(CVodeSStolerances(mem_.get(), options.relative_tolerance, options.absolute_tolerance),
          "CVodeSStolerances");
    check(CVodeSetLinearSolver(mem_.get(), solver_.get(), jacobian_.get()), "CVodeSetLinearSolver");
    check(CVodeSetJacFn(mem_.get(), &cvode_stepper::jacobian), "CVodeSetJacFn");
    check(CVodeSetMaxNumSteps(mem_.get(), options.max_steps), "CVodeSetMaxNumSteps");
    // The end stop's kinks r = ±limit are roots: the integration stops there and restarts.
    if (stop_) check(CVodeRootInit(mem_.get(), 2, &cvode_stepper::kinks), "CVodeRootInit");
  }

  void reset(const Eigen::VectorXd& x0) override {
    detail::check_vector(x0, a_.rows(), "cvode stepper", "initial state");
    x_ = x0;
  }

  void advance(const Eigen::VectorXd& u_begin, const Eigen::VectorXd& u_end) override {
    detail::check_vector(u_begin, b_.cols(), "cvode stepper", "input u_begin");
    detail::check_vector(u_end, b_.cols(), "cvode stepper", "input u_end");
    u_begin_ = u_begin;
    u_slope_ = (u_end - u_begin) / h_;
    // Local time τ ∈ [0, h] per interval: no floating-point time is accumulated.
    load_state();
    check(CVodeReInit(mem_.get(), 0.0, y_.get()), "CVodeReInit");
    check(CVodeSetStopTime(mem_.get(), h_), "CVodeSetStopTime");
    sunrealtype reached = 0.0;
    for (int restarts = 0;; ++restarts) {
      const int flag = CVode(mem_.get(), h_, y_.get(), &reached, CV_NORMAL);
      check(flag, "CVode");
      if (flag != CV_ROOT_RETURN || reached >= h_) break;
      if (restarts > 1000) throw std::runtime_error("cvode stepper: the end stop chatters");
      // A fresh start on the kink: BDF's history from the other side would straddle it.
      check(CVodeReInit(mem_.get(), reached, y_.get()), "CVodeReInit");
    }
    x_ = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(y_.get()), a_.rows());
  }

  const Eigen::VectorXd& state() const override { return x_; }
  common::time_ns step() const override { return step_; }

 private:
  void load_state() { Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(y_.get()), a_.rows()) = x_; }

  void check(int flag, const char* call) {
    if (flag >= 0) return;
    std::string message = "cvode stepper: " + std::string(call) + " failed with " + flag_name(flag);
    if (!last_error_.empty()) message += " (" + last_error_ + ")";
    last_error_.clear();
    throw std::runtime_error(message);
  }

  static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
    auto* self = static_cast<cvode_stepper*>(user_data);
    const auto n = self->a_.rows();
    Eigen::Map<const Eigen::VectorXd> x(N_VGetArrayPointer(y), n);
    Eigen::Map<Eigen::VectorXd> dx(N_VGetArrayPointer(ydot), n);
    dx.noalias() = self->a_ * x;
    const Eigen::VectorXd u = self->u_begin_ + t * self->u_slope_;
    dx.noalias() += self->b_ * u;
    if (self->stop_) dx += self->stop_->b * self->stop_->force(self->read(x, u));
    return 0;
  }

  double read(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::VectorXd& u) const {
    return stop_->c.dot(x) + stop_->d.dot(u);
  }

  static int kinks(sunrealtype t, N_Vector y, sunrealtype* g, void* user_data) {
    auto* self = static_cast<cvode_stepper*>(user_data);
    Eigen::Map<const Eigen::VectorXd> x(N_VGetArrayPointer(y), self->a_.rows());
    const double r = self->read(x, self->u_begin_ + t * self->u_slope_);
    g[0] = r - self->stop_->limit;
    g[1] = r + self->stop_->limit;
    return 0;
  }

  static int jacobian(sunrealtype t, N_Vector y, N_Vector, SUNMatrix jac, void* user_data, N_Vector,
                      N_Vector, N_Vector) {
    auto* self = static_cast<cvode_stepper*>(user_data);
    const auto n = self->a_.rows();
    // SUNDIALS dense matrices are column-major, like Eigen's default.
    Eigen::Map<Eigen::MatrixXd> j(SUNDenseMatrix_Data(jac), n, n);
    j = self->a_;
    if (self->stop_) {
      Eigen::Map<const Eigen::VectorXd> x(N_VGetArrayPointer(y), n);
      const double r = self->read(x, self->u_begin_ + t * self->u_slope_);
      if (std::abs(r) > self->stop_->limit)
        j.noalias() -= self->stop_->stiffness * self->stop_->b * self->stop_->c;
    }
    return 0;
  }

  static void on_error(int, const char* module, const char* function, char* msg, void* data) {
    auto* self = static_cast<cvode_stepper*>(data);
    self->last_error_ = std::string(module ? module : "") + "::" + (function ? function : "") +
                        ": " + (msg ? msg : "");
  }

  Eigen::MatrixXd a_, b_;
  std::optional<end_stop> stop_;
  common::time_ns step_;
  double h_;
  Eigen::VectorXd u_begin_, u_slope_, x_;
  std::string last_error_;
  // Declaration order = reverse destruction order: CVODE memory goes first, the context last.
  std::unique_ptr<std::remove_pointer_t<SUNContext>, context_deleter> context_;
  std::unique_ptr<std::remove_pointer_t<N_Vector>, vector_deleter> y_;
  std::unique_ptr<std::remove_pointer_t<SUNMatrix>, matrix_deleter> jacobian_;
  std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, solver_deleter> solver_;
  std::unique_ptr<void, cvode_deleter> mem_;
};

}  // namespace

std::unique_ptr<stepper> make_cvode_stepper(const state_space& ss, common::time_ns step,
                                            const cvode_options& options) {
  return std::make_unique<cvode_stepper>(ss, step, options);
}

std::unique_ptr<stepper> make_end_stop_cvode_stepper(const state_space& ss, common::time_ns step,
                                                     const end_stop& stop) {
  return std::make_unique<cvode_stepper>(ss, step, cvode_options{}, stop);
}

}  // namespace busride::linear
