#include "busride/orchestration/chain.hpp"

#include <algorithm>

#include "busride/common/error.hpp"

namespace busride::orchestration {

chain_models load_chain_models(const scenario& s) {
  validate(s);
  chain_models m{vehicle::vehicle_model::load(s.vehicle), {}, nullptr};
  const auto layout = vehicle::load_seat_layout(s.seat_layout, m.vehicle);
  for (const auto& id : s.seats) {
    const auto it = std::find_if(layout.begin(), layout.end(),
                                 [&](const vehicle::seat_mount& mount) { return mount.id == id; });
    if (it == layout.end()) {
      std::string known;
      for (const auto& mount : layout) known += (known.empty() ? "" : ", ") + mount.id;
      throw common::input_error(
          "scenario '" + s.id + "' field seats",
          "unknown seat '" + id + "' in layout '" + s.seat_layout + "' (known: " + known + ")");
    }
    m.mounts.push_back(*it);
  }
  m.occupant = occupant::load_occupant_model(s.occupant);
  return m;
}

road_stage::road_stage(const scenario& s, const vehicle::vehicle_model& vehicle)
    : step_ns_(s.step_ns) {
  std::vector<road::contact> contacts;
  double front_x = -1e300;
  for (const auto& c : vehicle.contacts()) {
    contacts.push_back({c.name, c.x_m, c.y_m});
    front_x = std::max(front_x, c.x_m);
  }
  contacts_ = contacts.size();
  auto model = road::road_model::from_config(s.road, "scenario '" + s.id + "' road");
  // A bump given by lead-in is met by the front wheels after that distance (contact at s = x_c).
  if (model.has_lead_in()) model = model.anchored(front_x);
  sampler_ = std::make_unique<road::wheel_input_sampler>(model, std::move(contacts), s.speed_mps());
}

void road_stage::sample(common::step_index k, Eigen::VectorXd& wheel_input) const {
  const auto n = static_cast<Eigen::Index>(contacts_);
  wheel_input.resize(2 * n);
  sampler_->sample(common::step_time(k, step_ns_), wheel_input.head(n), wheel_input.tail(n));
}

vehicle_stage::vehicle_stage(const scenario& s, const chain_models& models)
    : simulator_(models.vehicle, models.mounts, s.method, s.step_ns,
                 s.coupling_mode == coupling::two_way),
      mounts_(models.mounts.size()),
      two_way_(s.coupling_mode == coupling::two_way) {}

Eigen::VectorXd vehicle_stage::input(const Eigen::VectorXd& wheel_input,
                                     const Eigen::VectorXd& forces) const {
  if (!two_way_) return wheel_input;
  Eigen::VectorXd u(wheel_input.size() + forces.size());
  u << wheel_input, forces;
  return u;
}

Eigen::VectorXd vehicle_stage::initial(const Eigen::VectorXd& wheel_input_0) {
  simulator_.reset();
  return simulator_.initial_outputs(
      input(wheel_input_0, Eigen::VectorXd::Zero(static_cast<Eigen::Index>(mounts_))));
}

Eigen::VectorXd vehicle_stage::advance(const Eigen::VectorXd& wheel_input_k,
                                       const Eigen::VectorXd& wheel_input_k1,
                                       const Eigen::VectorXd& seat_forces_k) {
  // Explicit coupling: the seat force of t_k is held over [t_k, t_k+1] (DESIGN §2).
  return simulator_.advance(input(wheel_input_k, seat_forces_k),
                            input(wheel_input_k1, seat_forces_k));
}

occupant_stage::occupant_stage(const scenario& s, const chain_models& models,
                               occupant::input_mode mode) {
  simulators_.reserve(models.mounts.size());
  for (std::size_t i = 0; i < models.mounts.size(); ++i)
    simulators_.emplace_back(*models.occupant, s.method, s.step_ns, mode);
}

occupant::body_response occupant_stage::initial(int seat, const occupant::floor_motion& floor) {
  return simulators_.at(static_cast<std::size_t>(seat)).initial(floor);
}

occupant::body_response occupant_stage::advance(int seat, const occupant::floor_motion& begin,
                                                const occupant::floor_motion& end) {
  return simulators_.at(static_cast<std::size_t>(seat)).advance(begin, end);
}

const std::vector<std::string>& occupant_stage::point_names() const {
  return simulators_.front().point_names();
}

occupant::floor_motion floor_of(const Eigen::VectorXd& vehicle_outputs, int seat) {
  const auto i = static_cast<Eigen::Index>(3 * seat);
  return {vehicle_outputs(i), vehicle_outputs(i + 1), vehicle_outputs(i + 2)};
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

timeseries run_in_process(const scenario& s) {
  const auto models = load_chain_models(s);
  road_stage road(s, models.vehicle);
  vehicle_stage vehicle(s, models);
  occupant_stage occupants(s, models);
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
    floors[i] = floor_of(y, i);
    bodies[i] = occupants.initial(i, floors[i]);
    forces(i) = bodies[i].seat_force_n;
  }
  append_row(out, 0, floors, bodies);
  for (common::step_index k = 0; k < steps; ++k) {
    road.sample(k + 1, u_k1);
    y = vehicle.advance(u_k, u_k1, forces);
    for (int i = 0; i < seats; ++i) {
      next_floors[i] = floor_of(y, i);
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
