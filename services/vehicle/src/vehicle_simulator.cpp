#include "busride/vehicle/vehicle_simulator.hpp"

#include <stdexcept>

namespace busride::vehicle {

vehicle_simulator::vehicle_simulator(const vehicle_model& model, std::vector<seat_mount> mounts,
                                     linear::integrator method, common::time_ns step, bool two_way,
                                     const std::vector<double>& coupled_mass_kg)
    : mounts_(std::move(mounts)), two_way_(two_way), step_(step) {
  if (step <= 0) throw std::invalid_argument("vehicle_simulator: step must be > 0 ns");
  road_inputs_ = model.system().inputs();
  system_ = two_way ? model.with_seat_forces(mounts_, coupled_mass_kg) : model.system();
  outputs_ = model.floor_motion_outputs(mounts_, system_);
  stepper_ = linear::make_stepper(method, linear::to_state_space(system_), step);
  reset();
}

void vehicle_simulator::reset() {
  stepper_->reset(Eigen::VectorXd::Zero(2 * system_.dofs()));
  steps_ = 0;
}

const Eigen::VectorXd& vehicle_simulator::state() const {
  return stepper_->state();
}

void vehicle_simulator::check_input(const Eigen::VectorXd& u, const char* what) const {
  if (u.size() != system_.inputs())
    throw std::invalid_argument(std::string("vehicle_simulator: ") + what + " has " +
                                std::to_string(u.size()) + " entries, expected " +
                                std::to_string(system_.inputs()));
  if (!u.allFinite())
    throw std::invalid_argument(std::string("vehicle_simulator: ") + what +
                                " has a non-finite entry at step " + std::to_string(steps_));
}

Eigen::VectorXd vehicle_simulator::initial_outputs(const Eigen::VectorXd& u0) const {
  check_input(u0, "u0");
  return outputs_.c * stepper_->state() + outputs_.d * u0;
}

Eigen::VectorXd vehicle_simulator::advance(const Eigen::VectorXd& u_begin,
                                           const Eigen::VectorXd& u_end) {
  Eigen::VectorXd y;
  advance(u_begin, u_end, y);
  return y;
}

void vehicle_simulator::advance(const Eigen::VectorXd& u_begin, const Eigen::VectorXd& u_end,
                                Eigen::VectorXd& y) {
  check_input(u_begin, "u_begin");
  check_input(u_end, "u_end");
  end_ = u_end;
  // Explicit coupling: the seat force known at t_k acts over the whole interval.
  if (two_way_) end_.tail(end_.size() - road_inputs_) = u_begin.tail(end_.size() - road_inputs_);
  stepper_->advance(u_begin, end_);
  ++steps_;
  // The same evaluation as constructing y from the expression (Eigen: y = C·x, then y += D·u).
  y.noalias() = outputs_.c * stepper_->state() + outputs_.d * end_;
}

}  // namespace busride::vehicle
