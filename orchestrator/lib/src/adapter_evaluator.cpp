// Evaluator process: collects every seat's body response of every step, then rates each body
// point per ISO 2631-1 (busride_evaluator) and publishes the metrics.
#include "busride/orchestration/adapters.hpp"
#include "busride/orchestration/chain.hpp"
#include "busride/orchestration/distributed.hpp"
#include "busride/orchestration/results.hpp"

namespace busride::orchestration::adapter {

void evaluator(dds::participant& p, runtime::component_runtime& rt, const distributed_setup& d) {
  const auto models = load_chain_models(d.s);
  // The point names of the model, in model order (built as the occupant process builds them).
  const auto points = occupant_stage(d.s, models).point_names();
  check_body_points(points, "occupant model '" + d.s.occupant + "'");
  const auto steps = d.s.steps();
  const auto& seats = d.s.seats;

  runtime::subscription<dds::body_response> bodies(
      p, dds::topic::body_response, rt.run(), [](const dds::body_response& b) { return b.seat; });
  auto out = p.create_writer<dds::metric>(dds::topic::metric, dds::qos_kind::control);
  rt.add_drain([&] { bodies.drain(); });
  rt.start([&] { return out.matched() >= 1 && bodies.matched() >= 1; },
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

  // series[seat][point] = acceleration at t_0..t_N
  std::vector<std::vector<std::vector<double>>> series(
      seats.size(), std::vector<std::vector<double>>(points.size()));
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
        series[i][j].push_back(body_point(b, points[j]));
    }
    bodies.inbox().release_before(k + 1);
    rt.completed(k);
  }

  const double fs = 1e9 / static_cast<double>(d.s.step_ns);
  dds::metric m;
  m.run = rt.run();
  m.scenario = d.s.id;
  std::size_t count = 0;
  for (std::size_t i = 0; i < seats.size(); ++i)
    for (std::size_t j = 0; j < points.size(); ++j) {
      std::vector<metric_row> rated;
      try {
        rated = rate_body_point(seats[i], points[j], series[i][j], fs);
      } catch (const std::invalid_argument& e) {
        throw runtime::run_failure("evaluator: " + seats[i] + "." + points[j] + ": " + e.what());
      }
      for (const auto& r : rated) {
        m.seat = r.seat;
        m.point = r.point;
        m.name = r.metric;
        m.unit = r.unit;
        m.value = r.value;
        out.write(m);
        ++count;
      }
    }
  out.wait_for_acks(std::chrono::seconds(5));
  rt.finish(std::to_string(count));
}

}  // namespace busride::orchestration::adapter
