#include "busride/sensors/floor_sensor_stage.hpp"

#include <fmt/format.h>

namespace busride::sensors {
namespace {

replay_options with_column(const std::string& column) {
  replay_options o;
  o.column = column;
  return o;
}

}  // namespace

floor_sensor_stage::floor_sensor_stage(const common::scenario& s, const std::string& seat,
                                       const std::filesystem::path& csv, const std::string& column)
    : replay_(floor_replay::from_csv(csv, seat, s.step_ns, s.steps(), with_column(column))),
      run_rate_hz_(1e9 / static_cast<double>(s.step_ns)) {}

std::string floor_sensor_stage::note() const {
  if (!replay_.resampled()) return {};
  return fmt::format("{} is sampled at {} Hz; resampled linearly to the run's {} Hz",
                     replay_.source(), replay_.record_rate_hz(), run_rate_hz_);
}

}  // namespace busride::sensors
