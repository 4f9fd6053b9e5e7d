// Evaluator process: collects every seat's body response of every step, then rates each body
// point per ISO 2631-1 (the evaluator stage) and publishes the metrics. Where a body sensor runs
// beside the model (--side-by-side) it also rates the measurement (metrics "measured_<name>")
// and compares model and measurement point by point (mae, mse, rmse, mape, r).
#include "busride/evaluator/evaluator_component.hpp"

#include <spdlog/spdlog.h>

#include "busride/component/seat_samples.hpp"
#include "busride/evaluator/evaluator_stage.hpp"

namespace busride::evaluator {

void run_evaluator_component(dds::participant& p, runtime::component_runtime& rt,
                             const common::distributed_setup& d) {
  // The point names of the model, in model order (as the occupant process names them).
  const auto& points = d.body_points;
  const auto steps = d.s.steps();
  const auto& seats = d.s.seats;

  using body_subscription = runtime::subscription<dds::body_response, component::seat_body>;
  body_subscription bodies(p, dds::topic::body_response, rt.run(), component::body_filer(points));
  auto out = p.create_writer<dds::metric>(dds::topic::metric, dds::qos_kind::control);
  // The three-axis floor where the vehicle model gives it (issue 13): Wd on x, y, the vector sum.
  // The occupant sends the floor it was driven by with each body response.
  const auto floor_seats = common::floor_rated_seats(d);
  const auto beside = common::measured_seats(d);
  std::optional<body_subscription> measured;
  if (!beside.empty())
    measured.emplace(p, dds::topic::measured_body, rt.run(), component::body_filer(points));
  rt.add_drain([&] {
    bodies.drain();
    if (measured) measured->drain();
  });
  auto all_in = [&](common::step_index k) {
    for (const auto& seat : seats)
      if (!bodies.inbox().has(seat, k)) return false;
    for (const auto& seat : beside)
      if (!measured->inbox().has(seat, k)) return false;
    return true;
  };
  rt.start(
      [&] {
        return out.matched() >= 1 && bodies.matched() >= common::expected_body_writers(d) &&
               (!measured || measured->matched() >= static_cast<int>(beside.size()));
      },
      [&] { return all_in(runtime::probe_step); },
      [&] {
        dds::metric probe;
        probe.run = rt.run();
        probe.name = probe_metric_name;
        out.write(probe);
      },
      runtime::grant_policy(d.grant_window, steps));

  const double fs_hz = 1e9 / static_cast<double>(d.s.step_ns);
  evaluator_stage stage(seats, points, fs_hz, floor_seats, d.seat_travel_limit_m);
  evaluator_stage measured_stage(beside, points, fs_hz);
  // Beside the model, both series of every compared point are kept for the comparison (16 bytes
  // per step and point): [seat][point] model, measured.
  std::vector<std::vector<std::vector<double>>> model_series(beside.size()),
      measured_series(beside.size());
  std::vector<std::size_t> beside_index;  // index of each compared seat in `seats`
  for (std::size_t i = 0; i < beside.size(); ++i) {
    beside_index.push_back(
        static_cast<std::size_t>(std::find(seats.begin(), seats.end(), beside[i]) - seats.begin()));
    model_series[i].resize(points.size());
    measured_series[i].resize(points.size());
  }
  rt.run_steps(
      0, steps, all_in,
      [&](common::step_index k) {
        for (std::size_t i = 0; i < seats.size(); ++i) {
          const auto& b = bodies.inbox().at(seats[i], k);
          for (std::size_t j = 0; j < points.size(); ++j) stage.record(i, j, b.acc_mps2[j]);
        }
        for (std::size_t i = 0; i < beside.size(); ++i) {
          const auto& m = measured->inbox().at(beside[i], k);
          const auto& b = bodies.inbox().at(beside[i], k);
          for (std::size_t j = 0; j < points.size(); ++j) {
            const double x = m.acc_mps2[j];
            measured_stage.record(i, j, x);
            measured_series[i][j].push_back(x);
            model_series[i][j].push_back(b.acc_mps2[j]);
          }
        }
        for (std::size_t i = 0; i < floor_seats.size(); ++i) {
          const auto& b = bodies.inbox().at(floor_seats[i], k);
          if (!b.has_floor)
            throw runtime::run_failure("evaluator: the body response of " + floor_seats[i] +
                                       " at step " + std::to_string(k) +
                                       " carries no floor acceleration to rate");
          stage.record_floor(i, b.floor_acc_mps2[0], b.floor_acc_mps2[1], b.floor_acc_mps2[2]);
        }
        bodies.inbox().release_before(k + 1);
        if (measured) measured->inbox().release_before(k + 1);
        rt.completed(k);
      },
      [] {},  // it writes nothing before the end
      [&](common::step_index k) {
        return "body responses " + std::to_string(k) + " of every seat" +
               (beside.empty() ? "" : " and the measured ones");
      });

  std::vector<metric_row> rated;
  try {
    rated = stage.rate();
    for (auto& r : measured_stage.rate()) {
      r.metric = "measured_" + r.metric;
      rated.push_back(std::move(r));
    }
    for (std::size_t i = 0; i < beside.size(); ++i)
      for (std::size_t j = 0; j < points.size(); ++j) {
        const auto rows =
            comparison_rows(beside[i], points[j], model_series[i][j], measured_series[i][j]);
        if (rows.size() < 5)
          spdlog::warn(
              "evaluator: {}.{}: MAPE or r is undefined (no sample above the MAPE floor, "
              "or a constant series) and left out",
              beside[i], points[j]);
        rated.insert(rated.end(), rows.begin(), rows.end());
      }
  } catch (const std::exception& e) {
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
  // No wait for acknowledgements here (a heartbeat period: 55 ms on Fast DDS, 113 ms on Cyclone,
  // issue 9): the writer is reliable and this process lives on until the shutdown grant, which
  // the orchestrator sends only once it holds as many metrics as `finish` tells it.
  rt.finish(std::to_string(rated.size()));
}

}  // namespace busride::evaluator
