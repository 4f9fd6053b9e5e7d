#include "busride/evaluator/evaluator_stage.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "busride/common/error.hpp"
#include "busride/evaluator/metrics.hpp"
#include "busride/evaluator/statistics.hpp"
#include "busride/evaluator/weighting.hpp"

#include <spdlog/spdlog.h>

namespace busride::evaluator {

const std::vector<metric_def>& body_point_metrics() {
  static const std::vector<metric_def> all{{"a_w", "m/s^2"},
                                           {"vdv", "m/s^1.75"},
                                           {"mtvv", "m/s^2"},
                                           {"crest_factor", "1"},
                                           {"rms", "m/s^2"}};
  return all;
}

const std::vector<metric_def>& floor_metrics() {
  static const std::vector<metric_def> all{{"a_wx", "m/s^2"},
                                           {"a_wy", "m/s^2"},
                                           {"a_wz", "m/s^2"},
                                           {"a_v_comfort", "m/s^2"},
                                           {"a_v_health", "m/s^2"}};
  return all;
}

const std::vector<metric_def>& seat_surface_metrics() {
  static const std::vector<metric_def> all{
      {"seat_pct", "%"}, {"seat_vdv_pct", "%"}, {"travel_rms_m", "m"}, {"travel_peak_m", "m"}};
  return all;
}

const std::vector<metric_def>& travel_limit_metrics() {
  static const std::vector<metric_def> all{
      {"travel_limit_m", "m"}, {"travel_over_limit_m", "m"}, {"travel_limit_exceedances", "1"}};
  return all;
}

bool is_seat_surface_metric(std::string_view metric) {
  const auto& limits = travel_limit_metrics();
  if (std::any_of(limits.begin(), limits.end(),
                  [&](const metric_def& d) { return d.name == metric; }))
    return true;
  const auto& defs = seat_surface_metrics();
  const auto& shock = shock_metrics();
  return std::any_of(defs.begin(), defs.end(),
                     [&](const metric_def& d) { return d.name == metric; }) ||
         std::any_of(shock.begin(), shock.end(),
                     [&](const shock_metric_def& d) { return d.name == metric; });
}

seat_surface_rating::seat_surface_rating(double fs_hz, double travel_limit_m,
                                         const shock_options& shock)
    : h_(1.0 / fs_hz),
      seat_(fs_hz, weighting::wk),
      floor_(fs_hz, weighting::wk),
      shock_(fs_hz, shock),
      limit_(travel_limit_m) {}

void seat_surface_rating::add(double seat_z, double floor_x, double floor_y, double floor_z) {
  seat_.add(seat_z);
  floor_.add(floor_z);
  shock_.add(floor_x, floor_y, seat_z);
  // Newmark's average acceleration (trapezoidal) integration of the relative motion.
  const double a = seat_z - floor_z;
  if (count_ > 0) {
    const double v = v_ + 0.5 * h_ * (a_rel_ + a);
    d_ += 0.5 * h_ * (v_ + v);
    v_ = v;
  }
  a_rel_ = a;
  ++count_;
  travel_sum2_ += static_cast<long double>(d_) * d_;
  travel_peak_ = std::max(travel_peak_, std::abs(d_));
  if (limit_ > 0) {
    const bool beyond = std::abs(d_) > limit_;
    if (beyond && !beyond_) ++exceedances_;
    beyond_ = beyond;
  }
}

std::vector<metric_row> seat_surface_rating::rate(const std::string& seat) const {
  const auto s = seat_.result(), f = floor_.result();
  // A floor that does not move gives no ratio: 0 rather than a division by zero.
  const double seat_pct = f.a_w > 0 ? 100.0 * s.a_w / f.a_w : 0.0;
  const double seat_vdv_pct = f.vdv > 0 ? 100.0 * s.vdv / f.vdv : 0.0;
  const double travel_rms =
      count_ > 0 ? std::sqrt(static_cast<double>(travel_sum2_ / count_)) : 0.0;
  const double values[] = {seat_pct, seat_vdv_pct, travel_rms, travel_peak_};
  const auto& defs = seat_surface_metrics();
  if (defs.size() != std::size(values))
    throw std::logic_error("seat_surface_metrics() and seat_surface_rating::rate() disagree");
  std::vector<metric_row> rows;
  for (std::size_t q = 0; q < defs.size(); ++q) {
    if (!std::isfinite(values[q]))
      throw std::runtime_error("seat '" + seat + "' seat surface: " + defs[q].name +
                               " is not finite: the motion is beyond any rating");
    rows.push_back({seat, seat_point, defs[q].name, values[q], defs[q].unit});
  }
  shock_result shock;
  try {
    shock = shock_.result();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("seat '" + seat + "' seat surface: " + e.what());
  }
  const auto shock_rows = shock_values(shock);
  const auto& shock_defs = shock_metrics();
  for (std::size_t q = 0; q < shock_defs.size(); ++q) {
    if (!std::isfinite(shock_rows[q]))
      throw std::runtime_error("seat '" + seat + "' seat surface: " + shock_defs[q].name +
                               " is not finite: the motion is beyond any rating");
    rows.push_back({seat, seat_point, shock_defs[q].name, shock_rows[q], shock_defs[q].unit});
  }
  if (limit_ > 0) {
    const double limit_rows[] = {limit_, std::max(0.0, travel_peak_ - limit_),
                                 static_cast<double>(exceedances_)};
    const auto& limit_defs = travel_limit_metrics();
    for (std::size_t q = 0; q < limit_defs.size(); ++q)
      rows.push_back({seat, seat_point, limit_defs[q].name, limit_rows[q], limit_defs[q].unit});
  }
  return rows;
}

floor_rating::floor_rating(double fs_hz)
    : x_(fs_hz, weighting::wd), y_(fs_hz, weighting::wd), z_(fs_hz, weighting::wk) {}

void floor_rating::add(double acc_x, double acc_y, double acc_z) {
  const auto add_axis = [](channel_accumulator& a, double v, const char* axis) {
    try {
      a.add(v);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("floor ") + axis + ": " + e.what());
    }
  };
  add_axis(x_, acc_x, "x");
  add_axis(y_, acc_y, "y");
  add_axis(z_, acc_z, "z");
}

std::vector<metric_row> floor_rating::rate(const std::string& seat) const {
  const double x = x_.result().a_w, y = y_.result().a_w, z = z_.result().a_w;
  const double values[] = {x, y, z, vector_sum(x, y, z, comfort_seat_factors),
                           vector_sum(x, y, z, health_seat_factors)};
  const auto& defs = floor_metrics();
  if (defs.size() != std::size(values))
    throw std::logic_error("floor_metrics() and floor_rating::rate() disagree");
  std::vector<metric_row> rows;
  for (std::size_t q = 0; q < defs.size(); ++q) {
    if (!std::isfinite(values[q]))  // finite samples can still overflow a²
      throw std::runtime_error("seat '" + seat + "' floor: " + defs[q].name +
                               " is not finite: the floor motion is beyond any rating");
    rows.push_back({seat, floor_point, defs[q].name, values[q], defs[q].unit});
  }
  return rows;
}

std::vector<metric_row> rate_body_point(const std::string& seat, const std::string& point,
                                        const channel_accumulator& channel) {
  const auto m = channel.result();
  const double values[] = {m.a_w, m.vdv, m.mtvv, m.crest_factor, channel.unweighted_rms()};
  const auto& defs = body_point_metrics();
  static_assert(std::size(values) == 5);
  if (defs.size() != std::size(values))
    throw std::logic_error("body_point_metrics() and rate_body_point() disagree");
  std::vector<metric_row> rows;
  for (std::size_t q = 0; q < defs.size(); ++q) {
    // Never a silent NaN or infinity in a results file: finite samples can still overflow a⁴.
    if (!std::isfinite(values[q])) {
      char figures[160];
      std::snprintf(figures, sizeof figures, "a_w %.6g, VDV %.6g, peak %.6g m/s^2", m.a_w, m.vdv,
                    m.peak);
      throw std::runtime_error("seat '" + seat + "' point '" + point + "': " + defs[q].name +
                               " is not finite (" + figures +
                               "): the body response is beyond any rating; check the road and "
                               "vehicle inputs");
    }
    rows.push_back({seat, point, defs[q].name, values[q], defs[q].unit});
  }
  return rows;
}

std::vector<metric_row> rate_body_point(const std::string& seat, const std::string& point,
                                        std::span<const double> acc, double fs_hz) {
  if (acc.empty()) throw std::invalid_argument("cannot evaluate an empty signal");
  channel_accumulator channel(fs_hz, weighting::wk);
  for (double v : acc) channel.add(v);
  return rate_body_point(seat, point, channel);
}

weighting body_weighting_of(const common::scenario& s) {
  const auto w = parse_weighting(s.body_weighting);
  if (!w || (*w != weighting::wk && *w != weighting::wb))
    throw common::input_error(
        "scenario '" + s.id + "'",
        "field body_weighting must be wk or wb, got '" + s.body_weighting + "'");
  return *w;
}

evaluator_stage::evaluator_stage(std::vector<std::string> seats, std::vector<std::string> points,
                                 double fs_hz, std::vector<std::string> floor_seats,
                                 std::vector<std::string> measured_seats,
                                 double seat_travel_limit_m, weighting body_weighting)
    : seats_(std::move(seats)),
      points_(std::move(points)),
      fs_hz_(fs_hz),
      floor_seats_(std::move(floor_seats)) {
  namespace st = ::busride::stage;
  inputs_.push_back(
      {std::string(st::topic::body_response), true, seats_, points_, st::hold::sample});
  if (!floor_seats_.empty())
    inputs_.push_back({std::string(st::topic::floor_motion),
                       true,
                       floor_seats_,
                       {"acc_x", "acc_y", "acc_z"},
                       st::hold::sample});
  if (!measured_seats.empty()) {
    inputs_.push_back(
        {std::string(st::topic::measured_body), true, measured_seats, points_, st::hold::sample});
    measured_rating_ = std::make_unique<evaluator_stage>(
        measured_seats, points_, fs_hz_, std::vector<std::string>{}, std::vector<std::string>{},
        0.0, body_weighting);
    for (const auto& seat : measured_seats) {
      const auto at = std::find(seats_.begin(), seats_.end(), seat);
      if (at == seats_.end())
        throw std::invalid_argument("evaluator: measured seat '" + seat +
                                    "' is not a seat of the run");
      measured_.push_back({static_cast<std::size_t>(at - seats_.begin()),
                           std::vector<std::vector<double>>(points_.size()),
                           std::vector<std::vector<double>>(points_.size())});
    }
  }
  channels_.reserve(seats_.size() * points_.size());
  try {
    for (std::size_t i = 0; i < seats_.size() * points_.size(); ++i)
      channels_.emplace_back(fs_hz_, body_weighting);
    for (std::size_t i = 0; i < floor_seats_.size(); ++i) floors_.emplace_back(fs_hz_);
    const auto p = std::find(points_.begin(), points_.end(), seat_point);
    if (p != points_.end()) seat_point_index_ = static_cast<std::size_t>(p - points_.begin());
    last_seat_acc_.assign(seats_.size(), 0.0);
    surfaces_.resize(floor_seats_.size());
    surface_body_seat_.assign(floor_seats_.size(), 0);
    for (std::size_t f = 0; f < floor_seats_.size() && seat_point_index_; ++f) {
      const auto s = std::find(seats_.begin(), seats_.end(), floor_seats_[f]);
      if (s == seats_.end()) continue;
      surface_body_seat_[f] = static_cast<std::size_t>(s - seats_.begin());
      surfaces_[f].emplace(fs_hz_, seat_travel_limit_m);
    }
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("cannot rate body points sampled at " + std::to_string(fs_hz_) +
                             " Hz: " + e.what());
  }
}

void evaluator_stage::record_all(std::span<const ::busride::stage::input_values> in) {
  const auto body = in[0].end;
  const auto n = points_.size();
  for (std::size_t i = 0; i < seats_.size(); ++i)
    for (std::size_t j = 0; j < n; ++j) record(i, j, body[i * n + j]);
  std::size_t port = 1;
  if (!floor_seats_.empty()) {
    const auto floor = in[port++].end;  // acc_x, acc_y, acc_z per floor seat
    for (std::size_t i = 0; i < floor_seats_.size(); ++i)
      record_floor(i, floor[3 * i], floor[3 * i + 1], floor[3 * i + 2]);
  }
  if (measured_.empty()) return;
  const auto measured = in[port].end;
  for (std::size_t i = 0; i < measured_.size(); ++i)
    for (std::size_t j = 0; j < n; ++j) {
      const double x = measured[i * n + j];
      measured_rating_->record(i, j, x);
      measured_[i].measured[j].push_back(x);
      measured_[i].model[j].push_back(body[measured_[i].seat * n + j]);
    }
}

std::vector<metric_row> evaluator_stage::finish() {
  auto rows = rate();
  if (!measured_rating_) return rows;
  for (auto& r : measured_rating_->rate()) {
    r.metric = "measured_" + r.metric;
    rows.push_back(std::move(r));
  }
  for (const auto& m : measured_)
    for (std::size_t j = 0; j < points_.size(); ++j) {
      const auto compared = comparison_rows(seats_[m.seat], points_[j], m.model[j], m.measured[j]);
      if (compared.size() < 5)
        spdlog::warn(
            "evaluator: {}.{}: MAPE or r is undefined (no sample above the MAPE floor, or a "
            "constant series) and left out",
            seats_[m.seat], points_[j]);
      rows.insert(rows.end(), compared.begin(), compared.end());
    }
  return rows;
}

void evaluator_stage::initialize(common::time_ns,
                                 std::span<const ::busride::stage::input_values> in) {
  record_all(in);
}

void evaluator_stage::do_step(common::time_ns, common::time_ns,
                              std::span<const ::busride::stage::input_values> in) {
  record_all(in);
}

void evaluator_stage::record(std::size_t seat, std::size_t point, double acc_mps2) {
  try {
    channels_[seat * points_.size() + point].add(acc_mps2);
    if (seat_point_index_ && point == *seat_point_index_) last_seat_acc_[seat] = acc_mps2;
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(seats_[seat] + "." + points_[point] + ": " + e.what());
  }
}

void evaluator_stage::record_floor(std::size_t seat, double acc_x, double acc_y, double acc_z) {
  try {
    floors_[seat].add(acc_x, acc_y, acc_z);
    // The seat point of this step was recorded before its floor (record_all, the component).
    if (surfaces_[seat])
      surfaces_[seat]->add(last_seat_acc_[surface_body_seat_[seat]], acc_x, acc_y, acc_z);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(floor_seats_[seat] + ": " + e.what());
  }
}

// Seat-major, each seat's floor right after its body points (its seat surface after its seat
// point): the order of the distributed run's metrics.csv, so both paths write the same file.
std::vector<metric_row> evaluator_stage::rate() const {
  std::vector<metric_row> rows;
  std::vector<bool> floor_done(floor_seats_.size(), false);
  auto add_floor = [&](std::size_t i) {
    std::vector<metric_row> rated;
    try {
      rated = floors_[i].rate(floor_seats_[i]);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(floor_seats_[i] + ".floor: " + e.what());
    }
    rows.insert(rows.end(), rated.begin(), rated.end());
    floor_done[i] = true;
  };
  for (std::size_t i = 0; i < seats_.size(); ++i) {
    for (std::size_t j = 0; j < points_.size(); ++j) {
      std::vector<metric_row> rated;
      try {
        rated = rate_body_point(seats_[i], points_[j], channels_[i * points_.size() + j]);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(seats_[i] + "." + points_[j] + ": " + e.what());
      }
      rows.insert(rows.end(), rated.begin(), rated.end());
      // The seat surface's rows right after the seat point's own: where the distributed run's
      // sort (seat, point, then body_point_metrics) puts them too.
      if (seat_point_index_ && j == *seat_point_index_)
        for (std::size_t f = 0; f < floor_seats_.size(); ++f)
          if (surfaces_[f] && surface_body_seat_[f] == i) {
            const auto surface = surfaces_[f]->rate(floor_seats_[f]);
            rows.insert(rows.end(), surface.begin(), surface.end());
          }
    }
    for (std::size_t f = 0; f < floor_seats_.size(); ++f)
      if (!floor_done[f] && floor_seats_[f] == seats_[i]) add_floor(f);
  }
  for (std::size_t f = 0; f < floor_seats_.size(); ++f)
    if (!floor_done[f]) add_floor(f);
  return rows;
}

std::vector<metric_row> comparison_rows(const std::string& seat, const std::string& point,
                                        std::span<const double> model,
                                        std::span<const double> measured) {
  const auto e = compare_series(model, measured);
  std::vector<metric_row> out{{seat, point, "mae", e.mae, "m/s^2"},
                              {seat, point, "mse", e.mse, "m^2/s^4"},
                              {seat, point, "rmse", e.rmse, "m/s^2"}};
  // Undefined figures (no sample above the MAPE floor, a constant series) are left out, never NaN.
  if (std::isfinite(e.mape_percent)) out.push_back({seat, point, "mape", e.mape_percent, "%"});
  if (std::isfinite(e.correlation)) out.push_back({seat, point, "r", e.correlation, "1"});
  return out;
}

}  // namespace busride::evaluator
