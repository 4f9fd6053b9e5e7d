// Evaluator process: collects every seat's body response of every step, then rates each body
// point per ISO 2631-1 (the evaluator stage) and publishes the metrics. Where a body sensor runs
// beside the model (--side-by-side) it also rates the measurement (metrics "measured_<name>")
// and compares model and measurement point by point (mae, mse, rmse, mape, r).
#include "busride/evaluator/evaluator_component.hpp"

#include "busride/evaluator/evaluator_stage.hpp"

namespace busride::evaluator {

component::stage_process evaluator_process(const common::distributed_setup& d) {
  component::stage_process p;
  // The point names of the model, in model order (as the occupant process names them); the
  // three-axis floor where the vehicle model gives it (Wd on x, y, the vector sum).
  p.stage = std::make_unique<evaluator_stage>(
      d.s.seats, d.body_points, 1e9 / static_cast<double>(d.s.step_ns),
      common::floor_rated_seats(d), common::measured_seats(d), d.seat_travel_limit_m,
      body_weighting_of(d.s));
  p.publishes_metrics = true;
  return p;
}

}  // namespace busride::evaluator
