#pragma once
// The evaluator's work on a run: it takes every seat's body-point accelerations step by step
// and rates each point per ISO 2631-1 (Wk, vertical) at the end, in memory that does not depend
// on the run's length (each channel is accumulated as it arrives, see channel_accumulator). The
// same figures, in the same order and units, come from the in-process path (rate_body_point) and
// the evaluator process (evaluator/component). No DDS.
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "busride/evaluator/metrics.hpp"
#include "busride/evaluator/shock.hpp"
#include "busride/scenario/scenario.hpp"
#include "busride/stage/stage.hpp"

namespace busride::evaluator {

// One line of a scenario's metrics.csv: seat,point,metric,value,unit.
using metric_row = ::busride::stage::metric_row;

// Metrics reported per seat and body point, in this order.
struct metric_def {
  const char* name;
  const char* unit;
};
const std::vector<metric_def>& body_point_metrics();

// The ISO 2631-1 (Wk, vertical) figures of one body point's acceleration, in the order and units
// of body_point_metrics(). Throws std::invalid_argument for a signal the evaluator cannot rate
// (too short, non-finite, unsupported rate).
std::vector<metric_row> rate_body_point(const std::string& seat, const std::string& point,
                                        std::span<const double> acc, double fs_hz);
// The same from a channel accumulated sample by sample (Wk weighting, see channel_accumulator).
std::vector<metric_row> rate_body_point(const std::string& seat, const std::string& point,
                                        const channel_accumulator& channel);

// The floor at one seat, as a floor-fixed three-axis accelerometer reads it: x and y weighted
// with Wd, z with Wk, and the ISO 2631-1 §6.5 vector sum with the seat-surface factors for comfort
// (1, 1, 1; §8.2.3) and health (1.4, 1.4, 1; §7.2.3). Reported as point "floor", in this order.
const std::vector<metric_def>& floor_metrics();
inline constexpr const char* floor_point = "floor";

class floor_rating {
 public:
  // Throws std::invalid_argument for a sample rate the weightings do not support.
  explicit floor_rating(double fs_hz);
  // Throws std::invalid_argument naming the axis for a non-finite value.
  void add(double acc_x, double acc_y, double acc_z);
  // Rows in the order of floor_metrics(). Throws std::invalid_argument when nothing was added.
  std::vector<metric_row> rate(const std::string& seat) const;

 private:
  channel_accumulator x_, y_, z_;
};

// The seat surface of one seat, where the occupant model has its seat (point "seat") and its
// floor is rated: ISO 10326-1 SEAT values and the seat's travel, reported on point "seat" right
// after the seat point's own rows, in the order of seat_surface_metrics().
//   seat_pct      100 · a_w(seat z, Wk) / a_w(floor z, Wk)
//   seat_vdv_pct  100 · VDV(seat z, Wk) / VDV(floor z, Wk)
//   travel_rms_m, travel_peak_m   the seat point's displacement relative to the floor: the
//       relative acceleration a_seat − a_floor integrated twice by the trapezoidal rule from rest
//       (the occupant model starts at rest relative to the floor); r.m.s. and max |·|.
// then the ISO 2631-5:2004 figures of shock_metrics() (shock.hpp) of the seat surface: z from the
// seat point, x and y from the floor (the seat is rigid in x and y), and where the occupant
// model gives the seat a travel limit, the rows of travel_limit_metrics():
//   travel_limit_m             the limit
//   travel_over_limit_m        how far the travel went beyond it (max(0, travel_peak − limit))
//   travel_limit_exceedances   how many times the travel went beyond it (0: never)
const std::vector<metric_def>& seat_surface_metrics();
const std::vector<metric_def>& travel_limit_metrics();
inline constexpr const char* seat_point = "seat";
// True for a metric the seat surface adds on point "seat" (kept in a study's results whatever
// body points it lists).
bool is_seat_surface_metric(std::string_view metric);

class seat_surface_rating {
 public:
  // Throws std::invalid_argument for a sample rate the weightings do not support.
  // travel_limit_m: the occupant model's seat travel limit (0: none).
  explicit seat_surface_rating(double fs_hz, double travel_limit_m = 0,
                               const shock_options& shock = {});
  // The seat point's vertical acceleration and the floor's three axes at one step.
  void add(double seat_z, double floor_x, double floor_y, double floor_z);
  std::vector<metric_row> rate(const std::string& seat) const;
  double travel_peak_m() const { return travel_peak_; }

 private:
  double h_;
  channel_accumulator seat_, floor_;
  shock_accumulator shock_;
  std::size_t count_ = 0;
  double limit_;
  std::size_t exceedances_ = 0;
  bool beyond_ = false;
  double a_rel_ = 0, v_ = 0, d_ = 0, travel_peak_ = 0;
  long double travel_sum2_ = 0;
};

// Model against measurement at one body point (a body sensor beside the model): mae, mse, rmse
// (statistics.hpp compare_series), mape (denominator: the measurement, samples above 5 % of its
// peak) and Pearson r — mape and r only where defined. Throws std::invalid_argument for series of
// different lengths or shorter than two.
std::vector<metric_row> comparison_rows(const std::string& seat, const std::string& point,
                                        std::span<const double> model,
                                        std::span<const double> measured);

// As a stage: inputs body_response per seat (the points; sampled at each step's end), when there
// are floor seats floor_motion per floor seat (acc_x, acc_y, acc_z; sampled), and when a body
// sensor runs beside the model (--side-by-side) measured_body per measured seat; no outputs;
// finish() rates (rate()), then the measurement ("measured_<metric>") and the comparison of
// model and measurement point by point (comparison_rows).
// The scenario's body_weighting ("wk" or "wb") as a weighting; throws common::input_error naming
// the scenario for another.
weighting body_weighting_of(const common::scenario& s);

class evaluator_stage final : public ::busride::stage::stage {
 public:
  // floor_seats: the seats whose floor is rated beside the body points (floor_rating);
  // measured_seats: seats of `seats` whose body is also measured; seat_travel_limit_m: the
  // occupant model's seat travel limit (0: none), reported per seat.
  evaluator_stage(std::vector<std::string> seats, std::vector<std::string> points, double fs_hz,
                  std::vector<std::string> floor_seats = {},
                  std::vector<std::string> measured_seats = {}, double seat_travel_limit_m = 0,
                  weighting body_weighting = weighting::wk);
  // Takes the acceleration of `point` (index into points) at `seat` (index into seats) for the
  // next step of that channel. Throws std::runtime_error naming the seat, point and sample for a
  // non-finite value.
  void record(std::size_t seat, std::size_t point, double acc_mps2);
  // Takes the floor acceleration at floor_seats[seat] for its next step (throws as record).
  void record_floor(std::size_t seat, double acc_x, double acc_y, double acc_z);
  // Every seat × point × metric, in that order, then every floor seat's floor_metrics(). Throws
  // std::runtime_error naming the seat and point when a channel cannot be rated.
  std::vector<metric_row> rate() const;

  std::string_view kind() const override { return "evaluator"; }
  void initialize(common::time_ns t0, std::span<const ::busride::stage::input_values> in) override;
  void do_step(common::time_ns t, common::time_ns h,
               std::span<const ::busride::stage::input_values> in) override;
  std::span<const double> output(std::size_t) const override { return {}; }
  std::vector<metric_row> finish() override;

 private:
  void record_all(std::span<const ::busride::stage::input_values> in);
  // The measurement beside the model: its own rating and, per seat and point, both series for
  // the comparison (16 bytes per step and point).
  struct measured_seat {
    std::size_t seat;                                  // index into seats_
    std::vector<std::vector<double>> model, measured;  // per point
  };
  std::unique_ptr<evaluator_stage> measured_rating_;
  std::vector<measured_seat> measured_;
  std::vector<std::string> seats_;
  std::vector<std::string> points_;
  double fs_hz_;
  std::vector<channel_accumulator> channels_;  // seat-major, point-minor
  std::vector<std::string> floor_seats_;
  std::vector<floor_rating> floors_;
  // Per floor seat: its seat surface (empty where the model has no seat point or the seat has
  // no body channels here), fed from the seat point's last recorded acceleration.
  std::vector<std::optional<seat_surface_rating>> surfaces_;
  std::vector<std::size_t> surface_body_seat_;  // index into seats_ per floor seat
  std::vector<double> last_seat_acc_;           // per seat of seats_
  std::optional<std::size_t> seat_point_index_;
};

}  // namespace busride::evaluator
