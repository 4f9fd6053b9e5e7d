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

std::vector<road::contact> road_contacts(const vehicle::vehicle_model& vehicle) {
  std::vector<road::contact> contacts;
  for (const auto& c : vehicle.contacts()) contacts.push_back({c.name, c.x_m, c.y_m});
  return contacts;
}

std::vector<std::string> signal_names(const scenario& s, const std::vector<std::string>& points) {
  std::vector<std::string> names;
  for (const auto& seat : s.seats) {
    names.push_back(seat + ".floor.z");
    names.push_back(seat + ".floor.vel_z");
    names.push_back(seat + ".floor.acc_z");
    for (const auto& p : points) names.push_back(seat + "." + p + ".acc_z");
    names.push_back(seat + ".seat.force_z");
  }
  return names;
}

void append_row(timeseries& out, common::time_ns t,
                const std::vector<occupant::floor_motion>& floors,
                const std::vector<occupant::body_response>& bodies) {
  out.time.push_back(t);
  for (std::size_t i = 0; i < floors.size(); ++i) {
    out.values.push_back(floors[i].z_m);
    out.values.push_back(floors[i].z_dot_mps);
    out.values.push_back(floors[i].z_ddot_mps2);
    for (double a : bodies[i].acc_mps2) out.values.push_back(a);
    out.values.push_back(bodies[i].seat_force_n);
  }
}

namespace {

occupant::floor_motion floor_at(const Eigen::VectorXd& vehicle_outputs, int seat) {
  const auto f = vehicle::floor_of(vehicle_outputs, seat);
  return {f.z_m, f.z_dot_mps, f.z_ddot_mps2};
}

}  // namespace

timeseries run_in_process(const scenario& s) {
  const auto models = load_chain_models(s);
  road::road_stage road(s, road_contacts(models.vehicle));
  vehicle::vehicle_stage vehicle(s, models.vehicle, models.mounts);
  occupant::occupant_stage occupants(s, *models.occupant);
  const int seats = static_cast<int>(models.mounts.size());
  const auto steps = s.steps();

  timeseries out;
  out.names = signal_names(s, occupants.point_names());
  out.time.reserve(static_cast<std::size_t>(steps + 1));
  out.values.reserve(static_cast<std::size_t>(steps + 1) * out.names.size());

  Eigen::VectorXd u_k, u_k1;
  road.sample(0, u_k);
  Eigen::VectorXd y = vehicle.initial(u_k);
  std::vector<occupant::floor_motion> floors(seats), next_floors(seats);
  std::vector<occupant::body_response> bodies(seats);
  Eigen::VectorXd forces = Eigen::VectorXd::Zero(seats);
  for (int i = 0; i < seats; ++i) {
    floors[i] = floor_at(y, i);
    bodies[i] = occupants.initial(i, floors[i]);
    forces(i) = bodies[i].seat_force_n;
  }
  append_row(out, 0, floors, bodies);
  for (common::step_index k = 0; k < steps; ++k) {
    road.sample(k + 1, u_k1);
    y = vehicle.advance(u_k, u_k1, forces);
    for (int i = 0; i < seats; ++i) {
      next_floors[i] = floor_at(y, i);
      bodies[i] = occupants.advance(i, floors[i], next_floors[i]);
      forces(i) = bodies[i].seat_force_n;
    }
    std::swap(floors, next_floors);
    std::swap(u_k, u_k1);
    append_row(out, common::step_time(k + 1, s.step_ns), floors, bodies);
  }
  return out;
}

}  // namespace busride::orchestration
