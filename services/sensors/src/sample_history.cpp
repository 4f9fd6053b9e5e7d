#include "busride/sensors/sample_history.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace busride::sensors {

void sample_history::push(common::time_ns key, std::span<const double> values) {
  if (!started_) started_ = true, origin_ = key;
  const common::time_ns t = key - origin_;
  if (!samples_.empty() && t <= samples_.back().t)
    throw std::invalid_argument("sample_history: keys must increase");
  samples_.push_back({t, {values.begin(), values.end()}});
}

double sample_history::at(common::time_ns t, std::size_t channel) const {
  if (!covers(t)) throw std::logic_error("sample_history: t = " + std::to_string(t) + " not in");
  if (t <= samples_.front().t) return samples_.front().values.at(channel);
  // The first sample at or after t.
  const auto after = std::lower_bound(samples_.begin(), samples_.end(), t,
                                      [](const sample& s, common::time_ns x) { return s.t < x; });
  if (after->t == t) return after->values.at(channel);
  const auto before = after - 1;
  interpolated_ = true;
  const double f = static_cast<double>(t - before->t) / static_cast<double>(after->t - before->t);
  const double a = before->values.at(channel), b = after->values.at(channel);
  return a + f * (b - a);
}

void sample_history::forget_before(common::time_ns t) {
  // Keep the last sample at or before t: it brackets t.
  while (samples_.size() > 1 && samples_[1].t <= t) samples_.pop_front();
}

}  // namespace busride::sensors
