#pragma once
// Time-domain vehicle between communication points: road inputs in, floor motion at the seat
// mounts out. In two-way mode the seat forces are extra inputs, held at their value at t_k
// over the interval [t_k, t_k + h] (explicit coupling, docs/time-and-lockstep.md).
#include <Eigen/Dense>

#include <memory>
#include <string>
#include <vector>

#include "busride/common/time.hpp"
#include "busride/linear/linear_system.hpp"
#include "busride/vehicle/vehicle_model.hpp"

namespace busride::vehicle {

class vehicle_simulator {
 public:
  // Two-way: `coupled_mass_kg` (one per mount, or empty) as in with_seat_forces.
  vehicle_simulator(const vehicle_model& model, std::vector<seat_mount> mounts,
                    linear::integrator method, common::time_ns step, bool two_way,
                    const std::vector<double>& coupled_mass_kg = {});

  // Back to static equilibrium (all deviations zero).
  void reset();

  // Inputs: [z_road per contact..., ż_road per contact..., (two-way) seat force per mount...].
  int input_size() const { return system_.inputs(); }
  // Outputs: [z, ż, z̈] per mount, mounts in the given order.
  int output_size() const { return static_cast<int>(outputs_.c.rows()); }
  const std::vector<std::string>& output_names() const { return outputs_.names; }
  const std::vector<seat_mount>& mounts() const { return mounts_; }
  const linear::second_order_system& system() const { return system_; }
  common::time_ns step() const { return step_; }
  common::step_index steps_taken() const { return steps_; }
  bool two_way() const { return two_way_; }
  const Eigen::VectorXd& state() const;

  // Floor motion at t = 0 of the current state with inputs u0.
  Eigen::VectorXd initial_outputs(const Eigen::VectorXd& u0) const;
  // Advances one step (road inputs as a first-order hold, seat forces held at u_begin) and
  // returns the floor motion at the end of the interval.
  Eigen::VectorXd advance(const Eigen::VectorXd& u_begin, const Eigen::VectorXd& u_end);
  // The same into `y` (reused step after step: no allocation once it has its size).
  void advance(const Eigen::VectorXd& u_begin, const Eigen::VectorXd& u_end, Eigen::VectorXd& y);

 private:
  void check_input(const Eigen::VectorXd& u, const char* what) const;

  std::vector<seat_mount> mounts_;
  bool two_way_;
  common::time_ns step_;
  common::step_index steps_ = 0;
  int road_inputs_ = 0;
  linear::second_order_system system_;
  linear::output_map outputs_;
  std::unique_ptr<linear::stepper> stepper_;
  Eigen::VectorXd end_;  // the input held at the step's end, reused step after step
};

}  // namespace busride::vehicle
