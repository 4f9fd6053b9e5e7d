// Occupant process (all seats of the run): integrates seat i over [t_k, t_k+1] once it holds the
// floor motion of k and k+1 of that seat; publishes body responses (and seat forces, two-way).
#include "busride/occupant/occupant_component.hpp"

#include "busride/common/error.hpp"
#include "busride/component/body_points.hpp"
#include "busride/occupant/occupant_stage.hpp"

namespace busride::occupant {
using component::body_point;
namespace {

floor_motion floor_value(const dds::floor_motion& f) {
  return {f.z_m, f.z_dot_mps, f.z_ddot_mps2};
}

}  // namespace

void run_occupant_component(dds::participant& p, runtime::component_runtime& rt,
                            const common::distributed_setup& d) {
  occupant_stage stage(d.s, *load_occupant_model(d.s.occupant));
  const auto& points = stage.point_names();
  component::check_body_points(points, "occupant model '" + d.s.occupant + "'");
  const auto steps = d.s.steps();
  const bool two_way = d.s.coupling_mode == common::coupling::two_way;
  const auto& seats = d.s.seats;
  // Seat indices the model integrates: a body sensor stands in for the others.
  std::vector<int> modelled;
  for (int i = 0; i < static_cast<int>(seats.size()); ++i)
    if (!common::body_from_sensor(d, seats[i])) modelled.push_back(i);

  runtime::subscription<dds::floor_motion> floors(
      p, dds::topic::floor_motion, rt.run(), [](const dds::floor_motion& f) { return f.seat; });
  auto bodies = p.create_writer<dds::body_response>(dds::topic::body_response, dds::qos_kind::data);
  std::optional<dds::writer<dds::seat_force>> forces;
  if (two_way)
    forces.emplace(p.create_writer<dds::seat_force>(dds::topic::seat_force, dds::qos_kind::data));
  rt.add_drain([&] { floors.drain(); });
  rt.start(
      [&] {
        return bodies.matched() >= common::expected_body_readers(d) &&
               floors.matched() >= common::expected_floor_writers(d) &&
               (!forces || forces->matched() >= 1);
      },
      [&] {
        for (int i : modelled)
          if (!floors.inbox().has(seats[i], runtime::probe_step)) return false;
        return true;
      },
      [&] {
        for (int i : modelled) {
          const auto& seat = seats[i];
          dds::body_response b;
          b.seat = seat;
          b.run = rt.run();
          b.k = runtime::probe_step;
          bodies.write(b);
          if (forces) {
            dds::seat_force f;
            f.seat = seat;
            f.run = rt.run();
            f.k = runtime::probe_step;
            forces->write(f);
          }
        }
      },
      runtime::grant_policy(d.grant_window, steps));

  dds::body_response body;
  body.run = rt.run();
  dds::seat_force force;
  force.run = rt.run();
  auto publish = [&](common::step_index k, int i, const body_response& r) {
    body.seat = seats[i];
    body.k = k;
    body.time_ns = common::step_time(k, d.s.step_ns);
    for (std::size_t j = 0; j < points.size(); ++j) body_point(body, points[j]) = r.acc_mps2[j];
    body.seat_force_n = r.seat_force_n;
    bodies.write(body);
    if (forces) {
      force.seat = seats[i];
      force.k = k;
      force.time_ns = body.time_ns;
      force.force_n = -r.seat_force_n;  // topic convention: positive pushes the floor down
      forces->write(force);
    }
  };
  auto floors_at = [&](common::step_index k) {
    for (int i : modelled)
      if (!floors.inbox().has(seats[i], k)) return false;
    return true;
  };

  rt.wait([&] { return rt.granted() >= 0 && floors_at(0); }, "floor motion 0 of every seat");
  for (int i : modelled)
    publish(0, i, stage.initial(i, floor_value(floors.inbox().at(seats[i], 0))));
  rt.completed(0);
  for (common::step_index k = 0; k < steps; ++k) {
    rt.wait([&] { return rt.granted() >= k + 1 && floors_at(k + 1); },
            "floor motion " + std::to_string(k + 1) + " of every seat");
    for (int i : modelled)
      publish(k + 1, i,
              stage.advance(i, floor_value(floors.inbox().at(seats[i], k)),
                            floor_value(floors.inbox().at(seats[i], k + 1))));
    rt.completed(k + 1);
    floors.inbox().release_before(k + 1);
  }
  rt.finish();
}

}  // namespace busride::occupant
