// Evaluator process: collects every seat's body response of every step, then rates each body
// point per ISO 2631-1 (the evaluator stage) and publishes the metrics.
#include "busride/evaluator/evaluator_component.hpp"

#include "busride/component/body_points.hpp"
#include "busride/evaluator/evaluator_stage.hpp"
#include "busride/occupant/occupant_model.hpp"

namespace busride::evaluator {

void run_evaluator_component(dds::participant& p, runtime::component_runtime& rt,
                             const common::distributed_setup& d) {
  // The point names of the model, in model order (as the occupant process names them).
  const auto points = occupant::load_occupant_model(d.s.occupant)->point_names();
  component::check_body_points(points, "occupant model '" + d.s.occupant + "'");
  const auto steps = d.s.steps();
  const auto& seats = d.s.seats;

  runtime::subscription<dds::body_response> bodies(
      p, dds::topic::body_response, rt.run(), [](const dds::body_response& b) { return b.seat; });
  auto out = p.create_writer<dds::metric>(dds::topic::metric, dds::qos_kind::control);
  rt.add_drain([&] { bodies.drain(); });
  rt.start([&] { return out.matched() >= 1 && bodies.matched() >= common::expected_body_writers(d); },
           [&] {
             for (const auto& seat : seats)
               if (!bodies.inbox().has(seat, runtime::probe_step)) return false;
             return true;
           },
           [&] {
             dds::metric probe;
             probe.run = rt.run();
             probe.name = probe_metric_name;
             out.write(probe);
           },
           runtime::grant_policy(d.grant_window, steps));

  evaluator_stage stage(seats, points, 1e9 / static_cast<double>(d.s.step_ns));
  for (common::step_index k = 0; k <= steps; ++k) {
    rt.wait(
        [&] {
          for (const auto& seat : seats)
            if (!bodies.inbox().has(seat, k)) return false;
          return true;
        },
        "body responses " + std::to_string(k) + " of every seat");
    for (std::size_t i = 0; i < seats.size(); ++i) {
      const auto& b = bodies.inbox().at(seats[i], k);
      for (std::size_t j = 0; j < points.size(); ++j)
        stage.record(i, j, component::body_point(b, points[j]));
    }
    bodies.inbox().release_before(k + 1);
    rt.completed(k);
  }

  std::vector<metric_row> rated;
  try {
    rated = stage.rate();
  } catch (const std::runtime_error& e) {
    throw runtime::run_failure(std::string("evaluator: ") + e.what());
  }
  dds::metric m;
  m.run = rt.run();
  m.scenario = d.s.id;
  for (const auto& r : rated) {
    m.seat = r.seat;
    m.point = r.point;
    m.name = r.metric;
    m.unit = r.unit;
    m.value = r.value;
    out.write(m);
  }
  out.wait_for_acks(std::chrono::seconds(5));
  rt.finish(std::to_string(rated.size()));
}

}  // namespace busride::evaluator
