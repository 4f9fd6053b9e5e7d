// Vehicle process: integrates [t_k, t_k+1] once it holds the wheel inputs of k and k+1 and, in
// two-way coupling, the seat force of t_k of every seat; publishes the floor motion of k+1 of
// every seat it serves in one sample.
#include "busride/vehicle/vehicle_component.hpp"

#include "busride/common/error.hpp"
#include "busride/component/component_host.hpp"
#include "busride/component/seat_samples.hpp"
#include "busride/vehicle/vehicle_stage.hpp"

namespace busride::vehicle {
namespace {

Eigen::VectorXd wheel_vector(const dds::wheel_input& w, std::size_t contacts) {
  if (w.elevation_m.size() != contacts || w.elevation_rate_mps.size() != contacts)
    throw common::input_error("WheelInput step " + std::to_string(w.k),
                              "has " + std::to_string(w.elevation_m.size()) +
                                  " contacts, the vehicle has " + std::to_string(contacts));
  Eigen::VectorXd u(static_cast<Eigen::Index>(2 * contacts));
  for (std::size_t i = 0; i < contacts; ++i) {
    u(static_cast<Eigen::Index>(i)) = w.elevation_m[i];
    u(static_cast<Eigen::Index>(contacts + i)) = w.elevation_rate_mps[i];
  }
  return u;
}

}  // namespace

void run_vehicle_component(dds::participant& p, runtime::component_runtime& rt,
                           const common::distributed_setup& d) {
  const auto model = vehicle_model::load(d.s.vehicle);
  // Two-way, the occupant model coupled at each seat carries its own mass (with_seat_forces):
  // the orchestrator ships it (0 when the vehicle keeps the mass), so no FMU is opened here.
  vehicle_stage stage(d.s, model, scenario_mounts(d.s, model), d.coupled_mass_kg);
  const auto steps = d.s.steps();
  const bool two_way = d.s.coupling_mode == common::coupling::two_way;
  const auto contacts = model.contacts().size();
  const auto& seats = d.s.seats;
  const int n_seats = static_cast<int>(seats.size());
  // The seats whose floor it publishes (a floor sensor stands in for the others), by index.
  std::vector<int> served;
  std::vector<std::string> served_seats;
  for (int i = 0; i < n_seats; ++i)
    if (!common::floor_from_sensor(d, seats[i])) {
      served.push_back(i);
      served_seats.push_back(seats[i]);
    }

  runtime::subscription<dds::wheel_input> wheels(p, dds::topic::wheel_input, rt.run(),
                                                 component::wheel_steps_filer(d.s.step_ns));
  std::optional<runtime::subscription<dds::seat_force, double>> forces;
  if (two_way)
    forces.emplace(p, dds::topic::seat_force, rt.run(),
                   [](dds::seat_force& f, auto& in) { component::file_seats(f, in); });
  auto out = p.create_writer<dds::floor_motion>(dds::topic::floor_motion, dds::qos_kind::data);
  rt.add_drain([&] {
    wheels.drain();
    if (forces) forces->drain();
  });
  auto sample = component::floor_sample(rt.run(), "vehicle", served_seats, true);
  auto forces_at = [&](common::step_index k) {
    for (const auto& seat : seats)
      if (!forces->inbox().has(seat, k)) return false;
    return true;
  };
  rt.start(
      [&] {
        return out.matched() >= common::expected_floor_readers(d) && wheels.matched() >= 1 &&
               (!forces || forces->matched() >= 1);
      },
      [&] {
        return wheels.inbox().has("", runtime::probe_step) &&
               (!forces || forces_at(runtime::probe_step));
      },
      [&, probe =
              [&] {  // one step, made once: `sample` is a batch being filled by then
                auto one = sample;
                one.k = runtime::probe_step;
                return one;
              }()] { out.write(probe); },
      runtime::grant_policy(d.grant_window, steps));
  // Steps computed from inputs already in go out together (up to a batch); what it holds is
  // written before it waits, so the occupant never waits for a step that is computed.
  const auto batch = component::steps_per_sample(d);
  component::clear_steps(sample);
  auto publish = [&](common::step_index k, const Eigen::VectorXd& y) {
    const auto at = component::add_step(sample, k, d.s.step_ns) * served.size();
    for (std::size_t slot = 0; slot < served.size(); ++slot) {
      const auto f = floor_of(y, served[slot]);
      sample.z_m[at + slot] = f.z_m;
      sample.z_dot_mps[at + slot] = f.z_dot_mps;
      sample.z_ddot_mps2[at + slot] = f.z_ddot_mps2;
      sample.x_ddot_mps2[at + slot] = f.x_ddot_mps2;
      sample.y_ddot_mps2[at + slot] = f.y_ddot_mps2;
    }
    if (sample.steps >= batch) component::write_steps(out, sample);
    rt.completed(k);
  };
  Eigen::VectorXd u_k;
  Eigen::VectorXd f_k = Eigen::VectorXd::Zero(n_seats);
  rt.run_steps(
      0, steps,
      [&](common::step_index k) {  // k's wheel input and, two-way, the seat forces of k − 1
        return rt.granted() >= k && wheels.inbox().has("", k) &&
               (k == 0 || !two_way || forces_at(k - 1));
      },
      [&](common::step_index k) {
        if (k == 0) {
          u_k = wheel_vector(wheels.inbox().at("", 0), contacts);
          publish(0, stage.initial(u_k));
          return;
        }
        const Eigen::VectorXd u_k1 = wheel_vector(wheels.inbox().at("", k), contacts);
        if (two_way)  // the topic's force pushes the floor down; the stage takes it positive up
          for (int i = 0; i < n_seats; ++i) f_k(i) = -forces->inbox().at(seats[i], k - 1);
        publish(k, stage.advance(u_k, u_k1, f_k));
        u_k = u_k1;
        wheels.inbox().release_before(k);
        if (forces) forces->inbox().release_before(k);
      },
      [&] { component::write_steps(out, sample); },
      [&](common::step_index k) {
        return two_way && k > 0 ? "wheel input " + std::to_string(k) + " and seat forces " +
                                      std::to_string(k - 1)
                                : "wheel input " + std::to_string(k);
      });
  component::write_steps(out, sample);
  rt.finish();
}

}  // namespace busride::vehicle
