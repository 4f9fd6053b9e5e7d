#include "busride/occupant/occupant_simulator.hpp"

#include <cmath>

#include "busride/common/error.hpp"

namespace busride::occupant {

input_mode parse_input_mode(const std::string& name) {
  if (name == "acceleration") return input_mode::floor_acceleration;
  if (name == "displacement") return input_mode::floor_displacement;
  throw common::input_error("input mode", "unknown occupant input mode '" + name +
                                              "' (expected acceleration or displacement)");
}

std::string to_string(input_mode mode) {
  return mode == input_mode::floor_acceleration ? "acceleration" : "displacement";
}

occupant_simulator::occupant_simulator(const occupant_model& model, linear::integrator method,
                                       common::time_ns step, input_mode mode)
    : mode_(mode), point_names_(model.point_names()) {
  const bool relative = mode == input_mode::floor_acceleration;
  const auto& sys = relative ? model.relative_system() : model.absolute_system();
  outputs_ = relative ? model.relative_outputs() : model.absolute_outputs();
  const auto ss = linear::to_state_space(sys);
  const auto travel = model.seat_travel();
  if (travel && travel->stiffness_n_per_m > 0.0) {
    // r = q_seat − z_floor: the seat's relative coordinate, or its absolute one less the input.
    const auto n = sys.dofs();
    linear::end_stop stop;
    stop.c = Eigen::RowVectorXd::Zero(2 * n);
    stop.c(travel->dof) = 1.0;
    stop.d = Eigen::RowVectorXd::Zero(sys.inputs());
    if (!relative) stop.d(0) = -1.0;
    const Eigen::VectorXd e = Eigen::VectorXd::Unit(n, travel->dof);
    stop.b = Eigen::VectorXd::Zero(2 * n);
    stop.b.tail(n) = sys.mass.ldlt().solve(e);
    stop.limit = travel->limit_m;
    stop.stiffness = travel->stiffness_n_per_m;
    stop_ = stop;
    stop_gain_ = travel->output_gain;
    stepper_ = linear::make_stepper(method, ss, step, stop);
  } else {
    stepper_ = linear::make_stepper(method, ss, step);
  }
}

void occupant_simulator::input_of(const floor_motion& floor, Eigen::VectorXd& u) const {
  auto require_finite = [](double v, const char* field) {
    if (!std::isfinite(v))
      throw common::input_error("floor_motion." + std::string(field), "non-finite floor input");
  };
  if (mode_ == input_mode::floor_acceleration) {
    require_finite(floor.z_ddot_mps2, "z_ddot_mps2");
    u.setConstant(1, floor.z_ddot_mps2);
    return;
  }
  require_finite(floor.z_m, "z_m");
  require_finite(floor.z_dot_mps, "z_dot_mps");
  u.resize(2);
  u << floor.z_m, floor.z_dot_mps;
}

void occupant_simulator::respond(const Eigen::VectorXd& u, body_response& r) {
  // The same evaluation as constructing a vector from the expression (y = C·x, then y += D·u).
  auto& y = y_;
  y.noalias() = outputs_.c * stepper_->state() + outputs_.d * u;
  // The bump stop's force is not in the linear read-out: it accelerates the seat and pushes
  // the floor.
  if (stop_) y += stop_gain_ * stop_->force(stop_->c.dot(stepper_->state()) + stop_->d.dot(u));
  r.acc_mps2.assign(y.data(), y.data() + y.size() - 1);
  r.seat_force_n = y(y.size() - 1);
}

body_response occupant_simulator::initial(const floor_motion& floor) {
  Eigen::VectorXd u;
  input_of(floor, u);
  const auto n = stepper_->state().size() / 2;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * n);
  if (mode_ == input_mode::floor_displacement) {
    // At rest relative to the floor: every mass at the floor's position and velocity.
    x.head(n).setConstant(floor.z_m);
    x.tail(n).setConstant(floor.z_dot_mps);
  }
  stepper_->reset(x);
  last_floor_ = floor;
  body_response r;
  respond(u, r);
  return r;
}

body_response occupant_simulator::advance(const floor_motion& begin, const floor_motion& end) {
  body_response r;
  advance_into(begin, end, r);
  return r;
}

void occupant_simulator::advance_into(const floor_motion& begin, const floor_motion& end,
                                      body_response& out) {
  input_of(end, u_end_);
  input_of(begin, u_begin_);
  stepper_->advance(u_begin_, u_end_);
  last_floor_ = end;
  respond(u_end_, out);
}

Eigen::VectorXd occupant_simulator::relative_state() const {
  Eigen::VectorXd x = stepper_->state();
  if (mode_ == input_mode::floor_displacement) {
    const auto n = x.size() / 2;
    x.head(n).array() -= last_floor_.z_m;
    x.tail(n).array() -= last_floor_.z_dot_mps;
  }
  return x;
}

}  // namespace busride::occupant
