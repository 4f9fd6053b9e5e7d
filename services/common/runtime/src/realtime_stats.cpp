#include "busride/runtime/realtime_stats.hpp"

#include <algorithm>
#include <stdexcept>

namespace busride::runtime {

realtime_stats::realtime_stats(common::time_ns step_ns, common::time_ns tolerance_ns)
    : step_ns_(step_ns),
      window_steps_(std::max<common::step_index>(
          1, common::ns_per_second / std::max<common::time_ns>(1, step_ns))),
      tolerance_ns_(tolerance_ns) {
  if (step_ns <= 0) throw std::invalid_argument("realtime_stats: the step must be positive");
  bursts_.reserve(4096);  // off the step path for all but a pathological run
}

bool realtime_stats::add(common::step_index k, common::time_ns completed_ns,
                         common::time_ns late_ns) {
  ++steps_;
  const auto late_us = late_ns <= 0 ? std::int64_t{0} : (late_ns + 999) / 1000;  // rounded up
  const auto* bucket =
      std::lower_bound(bucket_upper_us.begin(), bucket_upper_us.end() - 1, late_us);
  ++counts_[static_cast<std::size_t>(bucket - bucket_upper_us.begin())];

  const bool overrun = late_ns > tolerance_ns_;
  if (overrun) {
    ++overruns_;
    if (in_burst_ && k == last_step_ + 1) {
      auto& b = bursts_.back();
      ++b.steps;
      b.worst_lateness_ns = std::max(b.worst_lateness_ns, late_ns);
    } else {
      bursts_.push_back({k, 1, late_ns});
    }
  }
  in_burst_ = overrun;
  last_step_ = k;

  // Windows of window_steps_ steps, measured between the completions of their last steps.
  if (window_first_ < 0) {
    window_first_ = k + 1;
    window_start_ns_ = completed_ns;
  } else if (k - window_first_ + 1 >= window_steps_) {
    const auto wall = completed_ns - window_start_ns_;
    const auto simulated =
        static_cast<double>(k - window_first_ + 1) * static_cast<double>(step_ns_);
    if (wall > 0) {
      const double factor = simulated / static_cast<double>(wall);
      factor_min_ = std::min(factor_min_, factor);
      factor_max_ = std::max(factor_max_, factor);
      ++windows_;
    }
    window_first_ = k + 1;
    window_start_ns_ = completed_ns;
  }
  return overrun;
}

}  // namespace busride::runtime
