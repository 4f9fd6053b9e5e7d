#pragma once
// A stream's samples on the run's step grid (issue 10): t_k = k·h after the stream's first
// sample, which is the run's t = 0 (as a replayed file's own t0 is). A sample that falls on t_k
// is used as it is — a device at the run's rate gives exactly its samples — and a step between two
// samples is interpolated linearly, the way floor_replay resamples a file. Samples are fed as they
// arrive, so the same code serves a file, a pty and a UDP socket; memory holds two samples.
#include <span>
#include <vector>

#include "busride/common/time.hpp"

namespace busride::sensors {

class step_resampler {
 public:
  explicit step_resampler(common::time_ns step_ns);

  // The next sample; times must increase (the streams drop lines whose time does not).
  void push(common::time_ns t, std::span<const double> values);
  // Whether step k can be given: a sample at or after t_k is in.
  bool ready(common::step_index k) const;
  // The values at t_k into `out` (requires ready(k); steps are asked for in increasing order).
  void at(common::step_index k, std::vector<double>& out);
  // The newest sample (hold); requires at least one sample.
  const std::vector<double>& newest() const { return newest_; }
  bool empty() const { return !started_; }
  // Some step fell between two samples (the device's rate or phase is not the run's).
  bool resampled() const { return resampled_; }
  // The time of the newest sample relative to the first (t = 0).
  common::time_ns newest_time() const { return newest_t_; }

 private:
  common::time_ns step_ns_;
  bool started_ = false;
  bool resampled_ = false;
  common::time_ns origin_ = 0;
  // The bracket: the newest sample at or before the last asked step, and the one after it.
  common::time_ns older_t_ = 0, newest_t_ = 0;
  std::vector<double> older_, newest_;
  bool have_older_ = false;
};

}  // namespace busride::sensors
