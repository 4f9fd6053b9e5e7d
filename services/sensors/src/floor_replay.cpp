#include "busride/sensors/floor_replay.hpp"

#include <cmath>

#include "busride/common/error.hpp"

namespace busride::sensors {

namespace {

const evaluator::channel_column& pick_channel(const evaluator::acceleration_table& t,
                                              const std::string& seat, const std::string& column) {
  const std::string where = t.path;
  if (!column.empty()) {
    if (const auto* c = t.find(column)) return *c;
  } else if (const auto* c = t.find(seat + ".floor.acc_z")) {
    return *c;
  } else {
    const evaluator::channel_column* only = nullptr;
    int z = 0;
    for (const auto& c : t.channels)
      if (c.axis == 'z') ++z, only = &c;
    if (z == 1) return *only;
    if (t.channels.size() == 1) return t.channels.front();
  }
  std::string names;
  for (const auto& c : t.channels) names += (names.empty() ? "" : ", ") + c.name;
  throw common::input_error(
      where, (column.empty() ? "no column '" + seat + ".floor.acc_z' and no single vertical channel"
                             : "no acceleration column '" + column + "'") +
                 " (acceleration columns: " + (names.empty() ? "none" : names) +
                 "); choose one with --column");
}

}  // namespace

floor_replay::floor_replay(const evaluator::acceleration_table& table, const std::string& seat,
                           common::time_ns step_ns, common::step_index steps,
                           const replay_options& options)
    : source_(table.path), record_rate_hz_(table.fs_hz) {
  const auto& ch = pick_channel(table, seat, options.column);
  channel_ = ch.name;
  const double run_rate = 1e9 / static_cast<double>(step_ns);
  const auto n = static_cast<std::size_t>(steps) + 1;
  const std::string where = table.path + " column '" + ch.name + "'";
  if (!(table.fs_hz > 0) || ch.samples.size() < 2)
    throw common::input_error(where, "needs at least two samples at a uniform rate");
  if (std::abs(table.fs_hz - run_rate) <= 1e-6 * run_rate) {
    if (ch.samples.size() < n)
      throw common::input_error(
          where, "has " + std::to_string(ch.samples.size()) + " samples, the run needs " +
                     std::to_string(n) + " (t = 0 .. " +
                     std::to_string(common::to_seconds(common::step_time(steps, step_ns))) + " s)");
    acc_.assign(ch.samples.begin(), ch.samples.begin() + static_cast<std::ptrdiff_t>(n));
    return;
  }
  if (!options.allow_resample)
    throw common::input_error(where, "is sampled at " + std::to_string(table.fs_hz) +
                                         " Hz, the run steps at " + std::to_string(run_rate) +
                                         " Hz");
  // Linear interpolation onto the run's grid; position in record samples = t · fs.
  const double last = static_cast<double>(ch.samples.size() - 1);
  acc_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double pos =
        common::to_seconds(common::step_time(static_cast<common::step_index>(k), step_ns)) *
        table.fs_hz;
    if (pos > last + 1e-9)
      throw common::input_error(
          where, "ends at " + std::to_string(last / table.fs_hz) + " s, before the run's end");
    const auto i = std::min(static_cast<std::size_t>(pos), ch.samples.size() - 2);
    const double f = pos - static_cast<double>(i);
    acc_[k] = ch.samples[i] + f * (ch.samples[i + 1] - ch.samples[i]);
  }
  resampled_ = true;
}

floor_replay floor_replay::from_csv(const std::filesystem::path& path, const std::string& seat,
                                    common::time_ns step_ns, common::step_index steps,
                                    const replay_options& options) {
  return floor_replay(evaluator::read_acceleration_csv(path), seat, step_ns, steps, options);
}

double floor_replay::acceleration(common::step_index k) const {
  return acc_.at(static_cast<std::size_t>(k));
}

}  // namespace busride::sensors
