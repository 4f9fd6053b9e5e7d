#include "busride/evaluator/evaluator_stage.hpp"

#include <stdexcept>

#include "busride/evaluator/metrics.hpp"

namespace busride::evaluator {

const std::vector<metric_def>& body_point_metrics() {
  static const std::vector<metric_def> all{{"a_w", "m/s^2"},
                                           {"vdv", "m/s^1.75"},
                                           {"mtvv", "m/s^2"},
                                           {"crest_factor", "1"},
                                           {"rms", "m/s^2"}};
  return all;
}

std::vector<metric_row> rate_body_point(const std::string& seat, const std::string& point,
                                        std::span<const double> acc, double fs_hz) {
  const auto m = evaluate_channel(acc, fs_hz, weighting::wk);
  const double values[] = {m.a_w, m.vdv, m.mtvv, m.crest_factor, rms(acc)};
  const auto& defs = body_point_metrics();
  static_assert(std::size(values) == 5);
  if (defs.size() != std::size(values))
    throw std::logic_error("body_point_metrics() and rate_body_point() disagree");
  std::vector<metric_row> rows;
  for (std::size_t q = 0; q < defs.size(); ++q)
    rows.push_back({seat, point, defs[q].name, values[q], defs[q].unit});
  return rows;
}

evaluator_stage::evaluator_stage(std::vector<std::string> seats, std::vector<std::string> points,
                                 double fs_hz)
    : seats_(std::move(seats)),
      points_(std::move(points)),
      fs_hz_(fs_hz),
      series_(seats_.size() * points_.size()) {}

std::vector<metric_row> evaluator_stage::rate() const {
  std::vector<metric_row> rows;
  for (std::size_t i = 0; i < seats_.size(); ++i)
    for (std::size_t j = 0; j < points_.size(); ++j) {
      std::vector<metric_row> rated;
      try {
        rated = rate_body_point(seats_[i], points_[j], series_[i * points_.size() + j], fs_hz_);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(seats_[i] + "." + points_[j] + ": " + e.what());
      }
      rows.insert(rows.end(), rated.begin(), rated.end());
    }
  return rows;
}

}  // namespace busride::evaluator
