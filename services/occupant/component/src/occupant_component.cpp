// Occupant process (all seats of the run): integrates seat i over [t_k, t_k+1] once it holds the
// floor motion of k and k+1 of that seat; publishes the body responses of every modelled seat in
// one sample per step (and their seat forces, two-way).
#include "busride/occupant/occupant_component.hpp"

#include "busride/common/error.hpp"
#include "busride/component/component_host.hpp"
#include "busride/component/seat_samples.hpp"
#include "busride/occupant/occupant_stage.hpp"

namespace busride::occupant {
namespace {

// A probe of a writer's sample (docs/time-and-lockstep.md#path-sync), made once.
template <class T>
T probe_of(T sample) {
  sample.k = runtime::probe_step;
  return sample;
}

floor_motion floor_value(const component::seat_floor& f) {
  return {f.z_m, f.z_dot_mps, f.z_ddot_mps2};
}

}  // namespace

void run_occupant_component(dds::participant& p, runtime::component_runtime& rt,
                            const common::distributed_setup& d) {
  occupant_stage stage(d.s, *load_occupant_model(d.s.occupant));
  const auto& points = stage.point_names();
  const auto steps = d.s.steps();
  const bool two_way = d.s.coupling_mode == common::coupling::two_way;
  const auto& seats = d.s.seats;
  // Seat indices the model integrates: a body sensor stands in for the others.
  std::vector<int> modelled;
  std::vector<std::string> modelled_seats;
  for (int i = 0; i < static_cast<int>(seats.size()); ++i)
    if (!common::body_from_sensor(d, seats[i])) {
      modelled.push_back(i);
      modelled_seats.push_back(seats[i]);
    }

  runtime::subscription<dds::floor_motion, component::seat_floor> floors(
      p, dds::topic::floor_motion, rt.run(),
      [](dds::floor_motion& f, auto& in) { component::file_seats(f, in); });
  auto bodies = p.create_writer<dds::body_response>(dds::topic::body_response, dds::qos_kind::data);
  std::optional<dds::writer<dds::seat_force>> forces;
  if (two_way)
    forces.emplace(p.create_writer<dds::seat_force>(dds::topic::seat_force, dds::qos_kind::data));
  rt.add_drain([&] { floors.drain(); });

  // The floor each response was computed from travels with it, for the evaluator's floor rating.
  auto body =
      component::body_sample(rt.run(), "occupant:" + d.s.occupant, points, modelled_seats, true);
  auto force = component::force_sample(rt.run(), modelled_seats);
  auto floors_at = [&](common::step_index k) {
    for (int i : modelled)
      if (!floors.inbox().has(seats[i], k)) return false;
    return true;
  };
  rt.start(
      [&] {
        return bodies.matched() >= common::expected_body_readers(d) &&
               floors.matched() >= common::expected_floor_writers(d) &&
               (!forces || forces->matched() >= 1);
      },
      [&] { return floors_at(runtime::probe_step); },
      [&, body_probe = probe_of(body), force_probe = probe_of(force)] {
        // Made once: probing may go on after step 0 filled `body`, and a reader takes every
        // probe of a step as the same sample.
        bodies.write(body_probe);
        if (forces) forces->write(force_probe);
      },
      runtime::grant_policy(d.grant_window, steps));

  // Body responses go to sinks only (the evaluator, output devices), which may lag the grant:
  // they travel a batch of steps per sample, and a step is reported done before its batch is
  // written (a batch written before the report made every 16th strict step 100 µs slower). The seat
  // forces of two-way coupling feed the vehicle's next step: one per step.
  const auto batch = component::steps_per_sample(d);
  component::clear_steps(body);
  const auto n_points = points.size();
  const auto n_modelled = modelled.size();
  // Into the last step added to `body`.
  auto record = [&](std::size_t slot, const body_response& r, const component::seat_floor& f) {
    const auto v = static_cast<std::size_t>(body.steps - 1) * n_modelled + slot;
    for (std::size_t j = 0; j < n_points; ++j) body.acc_mps2[v * n_points + j] = r.acc_mps2[j];
    body.floor_acc_mps2[3 * v] = f.x_ddot_mps2;
    body.floor_acc_mps2[3 * v + 1] = f.y_ddot_mps2;
    body.floor_acc_mps2[3 * v + 2] = f.z_ddot_mps2;
    body.seat_force_n[v] = r.seat_force_n;
    force.force_n[slot] = -r.seat_force_n;  // topic convention: positive pushes the floor down
  };
  auto publish = [&](common::step_index k) {
    force.k = k;
    force.time_ns = common::step_time(k, d.s.step_ns);
    // The report first: it is the longer way to the vehicle's next step (occupant → orchestrator
    // → grant → vehicle) than the seat force (occupant → vehicle), and the body batch is on
    // neither.
    rt.completed(k);
    if (forces) forces->write(force);
    if (body.steps >= batch) component::write_steps(bodies, body);
  };

  rt.run_steps(
      0, steps, [&](common::step_index k) { return rt.granted() >= k && floors_at(k); },
      [&](common::step_index k) {
        component::add_step(body, k, d.s.step_ns, true);
        for (std::size_t slot = 0; slot < modelled.size(); ++slot) {
          const int i = modelled[slot];
          const auto& f = floors.inbox().at(seats[i], k);
          record(slot,
                 k == 0 ? stage.initial(i, floor_value(f))
                        : stage.advance(i, floor_value(floors.inbox().at(seats[i], k - 1)),
                                        floor_value(f)),
                 f);
        }
        publish(k);
        if (k > 0) floors.inbox().release_before(k);
      },
      [] {},  // the body batch goes to sinks only: nothing on the way of a step waits for it
      [](common::step_index k) { return "floor motion " + std::to_string(k) + " of every seat"; });
  component::write_steps(bodies, body);
  rt.finish();
}

}  // namespace busride::occupant
