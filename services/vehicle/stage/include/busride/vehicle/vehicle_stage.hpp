#pragma once
// The vehicle's step function: advances over [t_k, t_k+1] with the road input as a first-order
// hold and (two-way) the seat forces of t_k held over the interval; outputs z, ż, z̈ of the floor
// at every mount. The same object runs inside `busride simulate` (orchestrator/chain) and the
// vehicle process (vehicle/component). No DDS.
#include <Eigen/Dense>

#include <string_view>
#include <vector>

#include "busride/scenario/scenario.hpp"
#include "busride/stage/stage.hpp"
#include "busride/vehicle/vehicle_model.hpp"
#include "busride/vehicle/vehicle_simulator.hpp"

namespace busride::vehicle {

// The mounts of the scenario's seats in the scenario's seat layout, in scenario order. Throws
// common::input_error naming the scenario, the seat and the known seats for an unknown seat.
std::vector<seat_mount> scenario_mounts(const common::scenario& s, const vehicle_model& vehicle);

// Whether the stage of `s` removes the coupled occupants' mass from the body (a two-way run on a
// body that includes its occupants): only then does the caller need the occupant model's mass.
bool removes_coupled_mass(const common::scenario& s, const vehicle_model& vehicle);

// As a stage: inputs wheel_input (first-order hold; signals as the road names them) and, two-way,
// seat_force per seat ("force_z", the seat's force on the floor, positive up; zero-order hold: the
// explicit coupling); outputs floor_motion per seat (stage::floor_motion_signals) and vehicle_state
// (one item: every DOF, then every DOF's ".rate").
class vehicle_stage final : public ::busride::stage::stage {
 public:
  // Two-way: `coupled_mass_kg` is the mass of the occupant model coupled at each mount (see
  // vehicle_model::with_seat_forces); the same for every seat of a scenario.
  vehicle_stage(const common::scenario& s, const vehicle_model& vehicle,
                const std::vector<seat_mount>& mounts, double coupled_mass_kg = 0.0);
  Eigen::VectorXd initial(const Eigen::VectorXd& wheel_input_0);
  Eigen::VectorXd advance(const Eigen::VectorXd& wheel_input_k,
                          const Eigen::VectorXd& wheel_input_k1,
                          const Eigen::VectorXd& seat_forces_k);
  int seats() const { return static_cast<int>(mounts_); }
  // The vehicle's state x = [q; q̇] after the last step (system().dof_names order).
  const Eigen::VectorXd& state() const { return simulator_.state(); }

  std::string_view kind() const override { return "vehicle"; }
  void initialize(common::time_ns t0, std::span<const ::busride::stage::input_values> in) override;
  void do_step(common::time_ns t, common::time_ns h,
               std::span<const ::busride::stage::input_values> in) override;
  std::span<const double> output(std::size_t port) const override;

 private:
  Eigen::VectorXd input(const Eigen::VectorXd& wheel_input, const Eigen::VectorXd& forces) const;
  // input() into `u`, reused step after step.
  void input(const Eigen::VectorXd& wheel_input, const Eigen::VectorXd& forces,
             Eigen::VectorXd& u) const;
  void publish(const Eigen::VectorXd& outputs);
  vehicle_simulator simulator_;
  std::size_t mounts_;
  bool two_way_;
  Eigen::VectorXd u_k_, u_k1_, f_k_;  // the stage interface's inputs, reused step after step
  Eigen::VectorXd in_k_, in_k1_, y_;  // the simulator's inputs and outputs, likewise
  std::vector<double> floor_;         // floor_motion output, seat-major
};

// Vertical motion of the floor at one seat mount.
struct mount_motion {
  double z_m = 0.0;
  double z_dot_mps = 0.0;
  double z_ddot_mps2 = 0.0;
  double x_ddot_mps2 = 0.0;  // fore-aft and lateral, as a floor-fixed accelerometer reads them
  double y_ddot_mps2 = 0.0;
};
// Floor motion of seat i from the vehicle stage's output vector (z, ż, z̈ per mount, then ẍ, ÿ
// per mount: vehicle_model::floor_motion_outputs).
mount_motion floor_of(const Eigen::VectorXd& vehicle_outputs, int seat);

}  // namespace busride::vehicle
