#include "busride/orchestration/chain.hpp"

#include "busride/occupant/occupant_stage.hpp"
#include "busride/road/road_stage.hpp"
#include "busride/vehicle/vehicle_stage.hpp"

namespace busride::orchestration {

chain_models load_chain_models(const scenario& s) {
  chain_models m{vehicle::vehicle_model::load(s.vehicle), {}, nullptr};
  m.mounts = vehicle::scenario_mounts(s, m.vehicle);
  m.occupant = occupant::load_occupant_model(s.occupant);
  return m;
}

double coupled_mass_kg(const scenario& s, const chain_models& m) {
  return vehicle::removes_coupled_mass(s, m.vehicle) ? m.occupant->translational_mass_kg() : 0.0;
}

std::vector<std::string> signal_names(const scenario& s, const std::vector<std::string>& points) {
  std::vector<std::string> names;
  for (const auto& seat : s.seats) {
    names.push_back(seat + ".floor.z");
    names.push_back(seat + ".floor.vel_z");
    names.push_back(seat + ".floor.acc_z");
    names.push_back(seat + ".floor.acc_x");  // fore-aft, as a floor-fixed accelerometer reads it
    names.push_back(seat + ".floor.acc_y");  // lateral
    for (const auto& p : points) names.push_back(seat + "." + p + ".acc_z");
    names.push_back(seat + ".seat.force_z");
  }
  return names;
}

void fill_row(std::vector<double>& row, const std::vector<vehicle::mount_motion>& floors,
              const std::vector<occupant::body_response>& bodies) {
  row.clear();
  for (std::size_t i = 0; i < floors.size(); ++i) {
    row.push_back(floors[i].z_m);
    row.push_back(floors[i].z_dot_mps);
    row.push_back(floors[i].z_ddot_mps2);
    row.push_back(floors[i].x_ddot_mps2);
    row.push_back(floors[i].y_ddot_mps2);
    for (double a : bodies[i].acc_mps2) row.push_back(a);
    row.push_back(bodies[i].seat_force_n);
  }
}

namespace {

occupant::floor_motion floor_at(const Eigen::VectorXd& vehicle_outputs, int seat) {
  const auto f = vehicle::floor_of(vehicle_outputs, seat);
  return {f.z_m, f.z_dot_mps, f.z_ddot_mps2};
}

}  // namespace

void run_in_process(const scenario& s, timeseries_sink& out) {
  run_in_process(s, out, false);
}

void run_in_process(const scenario& s, timeseries_sink& out, bool states) {
  const auto models = load_chain_models(s);
  road::road_stage road(s, road::contacts_of(models.vehicle.contacts()));
  vehicle::vehicle_stage vehicle(s, models.vehicle, models.mounts, coupled_mass_kg(s, models));
  occupant::occupant_stage occupants(s, *models.occupant);
  const int seats = static_cast<int>(models.mounts.size());
  const auto steps = s.steps();

  auto names = signal_names(s, occupants.point_names());
  const auto& dofs = models.vehicle.system().dof_names;
  if (states) {
    for (const auto& d : dofs) names.push_back(d);
    for (const auto& d : dofs) names.push_back(d + ".rate");
  }
  out.begin(names);
  std::vector<double> row;
  // State x = [q; q̇] of the vehicle after the seats' columns.
  auto add_states = [&] {
    if (!states) return;
    const auto& x = vehicle.state();
    row.insert(row.end(), x.data(), x.data() + 2 * dofs.size());
  };

  Eigen::VectorXd u_k, u_k1;
  road.sample(0, u_k);
  Eigen::VectorXd y = vehicle.initial(u_k);
  std::vector<occupant::floor_motion> floors(seats), next_floors(seats);
  std::vector<vehicle::mount_motion> motion(seats);  // all five floor signals, for the series
  std::vector<occupant::body_response> bodies(seats);
  Eigen::VectorXd forces = Eigen::VectorXd::Zero(seats);
  for (int i = 0; i < seats; ++i) {
    floors[i] = floor_at(y, i);
    motion[i] = vehicle::floor_of(y, i);
    bodies[i] = occupants.initial(i, floors[i]);
    forces(i) = bodies[i].seat_force_n;
  }
  fill_row(row, motion, bodies);
  add_states();
  out.row(0, row);
  for (common::step_index k = 0; k < steps; ++k) {
    road.sample(k + 1, u_k1);
    y = vehicle.advance(u_k, u_k1, forces);
    for (int i = 0; i < seats; ++i) {
      next_floors[i] = floor_at(y, i);
      motion[i] = vehicle::floor_of(y, i);
      bodies[i] = occupants.advance(i, floors[i], next_floors[i]);
      forces(i) = bodies[i].seat_force_n;
    }
    std::swap(floors, next_floors);
    std::swap(u_k, u_k1);
    fill_row(row, motion, bodies);
    add_states();
    out.row(common::step_time(k + 1, s.step_ns), row);
  }
  out.end();
}

timeseries run_in_process(const scenario& s) {
  timeseries_collector out;
  run_in_process(s, out);
  return std::move(out.series());
}

}  // namespace busride::orchestration
