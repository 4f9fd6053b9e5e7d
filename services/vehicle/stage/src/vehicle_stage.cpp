#include "busride/vehicle/vehicle_stage.hpp"

#include <algorithm>

#include "busride/common/error.hpp"

namespace busride::vehicle {

std::vector<seat_mount> scenario_mounts(const common::scenario& s, const vehicle_model& vehicle) {
  common::validate(s);
  const auto layout = load_seat_layout(s.seat_layout, vehicle);
  std::vector<seat_mount> mounts;
  for (const auto& id : s.seats) {
    const auto it = std::find_if(layout.begin(), layout.end(),
                                 [&](const seat_mount& mount) { return mount.id == id; });
    if (it == layout.end()) {
      std::string known;
      for (const auto& mount : layout) known += (known.empty() ? "" : ", ") + mount.id;
      throw common::input_error(
          "scenario '" + s.id + "' field seats",
          "unknown seat '" + id + "' in layout '" + s.seat_layout + "' (known: " + known + ")");
    }
    mounts.push_back(*it);
  }
  return mounts;
}

vehicle_stage::vehicle_stage(const common::scenario& s, const vehicle_model& vehicle,
                             const std::vector<seat_mount>& mounts, double coupled_mass_kg)
    : simulator_(vehicle, mounts, s.method, s.step_ns, s.coupling_mode == common::coupling::two_way,
                 std::vector<double>(mounts.size(), coupled_mass_kg)),
      mounts_(mounts.size()),
      two_way_(s.coupling_mode == common::coupling::two_way) {
  namespace st = ::busride::stage;
  std::vector<std::string> contacts, seats, dofs;
  for (const auto& c : vehicle.contacts()) contacts.push_back(c.name);
  for (const auto& m : mounts) seats.push_back(m.id);
  for (const auto& d : vehicle.system().dof_names) dofs.push_back(d);
  for (const auto& d : vehicle.system().dof_names) dofs.push_back(d + ".rate");
  inputs_.push_back({std::string(st::topic::wheel_input),
                     false,
                     {},
                     st::wheel_input_signals(contacts),
                     st::hold::first_order});
  if (two_way_)
    inputs_.push_back(
        {std::string(st::topic::seat_force), true, seats, {"force_z"}, st::hold::zero_order});
  outputs_.push_back(
      {std::string(st::topic::floor_motion), true, seats, st::floor_motion_signals()});
  outputs_.push_back({std::string(st::topic::vehicle_state), false, {}, dofs});
  floor_.assign(mounts_ * st::floor_motion_signals().size(), 0.0);
  f_k_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(mounts_));
}

namespace {

void assign(Eigen::VectorXd& into, std::span<const double> values) {
  into = Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

}  // namespace

void vehicle_stage::publish(const Eigen::VectorXd& y) {
  for (std::size_t i = 0; i < mounts_; ++i) {
    const auto f = floor_of(y, static_cast<int>(i));
    double* at = floor_.data() + 5 * i;
    at[0] = f.z_m;
    at[1] = f.z_dot_mps;
    at[2] = f.z_ddot_mps2;
    at[3] = f.x_ddot_mps2;
    at[4] = f.y_ddot_mps2;
  }
}

void vehicle_stage::initialize(common::time_ns,
                               std::span<const ::busride::stage::input_values> in) {
  assign(u_k_, in[0].begin);
  publish(initial(u_k_));
}

void vehicle_stage::do_step(common::time_ns, common::time_ns,
                            std::span<const ::busride::stage::input_values> in) {
  assign(u_k_, in[0].begin);
  assign(u_k1_, in[0].end);
  if (two_way_) assign(f_k_, in[1].begin);
  // advance() without a vector made per step (issue 25): the same values, into reused ones.
  input(u_k_, f_k_, in_k_);
  input(u_k1_, f_k_, in_k1_);
  simulator_.advance(in_k_, in_k1_, y_);
  publish(y_);
}

std::span<const double> vehicle_stage::output(std::size_t port) const {
  if (port == 0) return floor_;
  const auto& x = simulator_.state();
  return {x.data(), static_cast<std::size_t>(x.size())};
}

Eigen::VectorXd vehicle_stage::input(const Eigen::VectorXd& wheel_input,
                                     const Eigen::VectorXd& forces) const {
  Eigen::VectorXd u;
  input(wheel_input, forces, u);
  return u;
}

void vehicle_stage::input(const Eigen::VectorXd& wheel_input, const Eigen::VectorXd& forces,
                          Eigen::VectorXd& u) const {
  if (!two_way_) {
    u = wheel_input;
    return;
  }
  u.resize(wheel_input.size() + forces.size());
  u << wheel_input, forces;
}

Eigen::VectorXd vehicle_stage::initial(const Eigen::VectorXd& wheel_input_0) {
  simulator_.reset();
  return simulator_.initial_outputs(
      input(wheel_input_0, Eigen::VectorXd::Zero(static_cast<Eigen::Index>(mounts_))));
}

Eigen::VectorXd vehicle_stage::advance(const Eigen::VectorXd& wheel_input_k,
                                       const Eigen::VectorXd& wheel_input_k1,
                                       const Eigen::VectorXd& seat_forces_k) {
  // Explicit coupling: the seat force of t_k is held over [t_k, t_k+1] (docs/time-and-lockstep.md).
  return simulator_.advance(input(wheel_input_k, seat_forces_k),
                            input(wheel_input_k1, seat_forces_k));
}

bool removes_coupled_mass(const common::scenario& s, const vehicle_model& vehicle) {
  return s.coupling_mode == common::coupling::two_way && vehicle.included_occupant_mass_kg() > 0.0;
}

mount_motion floor_of(const Eigen::VectorXd& vehicle_outputs, int seat) {
  const auto i = static_cast<Eigen::Index>(3 * seat);
  const auto h = 3 * (vehicle_outputs.size() / 5) + 2 * static_cast<Eigen::Index>(seat);
  return {vehicle_outputs(i), vehicle_outputs(i + 1), vehicle_outputs(i + 2), vehicle_outputs(h),
          vehicle_outputs(h + 1)};
}

}  // namespace busride::vehicle
