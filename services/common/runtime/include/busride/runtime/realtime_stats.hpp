#pragma once
// What a rig engineer reads about a real-time run (issue 25): every step's lateness (completion
// minus its deadline) in fixed µs buckets, the overrun bursts (runs of consecutive steps later
// than the tolerance), and the real-time factor of each 1 s window of simulated time. Memory is
// fixed up front apart from the list of bursts, which is reserved for a few thousand.
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "busride/common/time.hpp"

namespace busride::runtime {

struct overrun_burst {
  common::step_index first_step = 0;
  common::step_index steps = 0;
  common::time_ns worst_lateness_ns = 0;
};

class realtime_stats {
 public:
  // Bucket upper bounds in µs (a step lands in the first bucket whose bound is >= its lateness;
  // <= 0: on time). The last bound takes everything beyond.
  static constexpr std::array<std::int64_t, 17> bucket_upper_us{
      0,    10,    20,    50,    100,    200,    500,     1000,      2000,
      5000, 10000, 20000, 50000, 100000, 200000, 1000000, 3600000000};

  // step_ns: the simulated duration of a step (a window is the steps of 1 s, at least one);
  // tolerance: a step later than this is an overrun.
  realtime_stats(common::time_ns step_ns, common::time_ns tolerance_ns);

  // Step k completed at `completed_ns` (CLOCK_MONOTONIC), `late_ns` after its deadline. Steps
  // arrive in increasing order. Returns whether it is an overrun.
  bool add(common::step_index k, common::time_ns completed_ns, common::time_ns late_ns);

  const std::array<std::uint64_t, bucket_upper_us.size()>& histogram() const { return counts_; }
  const std::vector<overrun_burst>& bursts() const { return bursts_; }
  std::uint64_t steps() const { return steps_; }
  std::int64_t overruns() const { return overruns_; }
  // Real-time factor (simulated time / wall time) of each complete 1 s window: min and max;
  // 0 with no complete window.
  double window_factor_min() const { return windows_ ? factor_min_ : 0.0; }
  double window_factor_max() const { return windows_ ? factor_max_ : 0.0; }
  std::uint64_t windows() const { return windows_; }

 private:
  common::time_ns step_ns_;
  common::step_index window_steps_;
  common::time_ns tolerance_ns_;
  std::array<std::uint64_t, bucket_upper_us.size()> counts_{};
  std::vector<overrun_burst> bursts_;
  std::uint64_t steps_ = 0;
  std::int64_t overruns_ = 0;
  common::step_index last_step_ = -1;
  bool in_burst_ = false;
  common::step_index window_first_ = -1;  // first step of the current window
  common::time_ns window_start_ns_ = 0;   // when the step before it completed
  std::uint64_t windows_ = 0;
  double factor_min_ = std::numeric_limits<double>::max();
  double factor_max_ = 0;
};

}  // namespace busride::runtime
