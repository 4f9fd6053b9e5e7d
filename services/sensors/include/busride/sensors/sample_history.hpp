#pragma once
// The recent past of a measured road profile (issue 10, road sensor): samples keyed by integer
// nanoseconds since the first, looked up at any earlier time by linear interpolation, so the rear
// contacts of a vehicle see what the front ones saw wheelbase / speed earlier, as the road
// component samples one profile at every contact. A time that falls on a sample gives the sample
// itself; before the first sample the first is held (the road before the measurement began is
// taken as level with its start). Memory holds what the longest delay needs.
#include <cstdint>
#include <deque>
#include <span>
#include <vector>

#include "busride/common/time.hpp"

namespace busride::sensors {

class sample_history {
 public:
  // Adds the next sample; keys must increase. The first key becomes t = 0.
  void push(common::time_ns key, std::span<const double> values);
  bool empty() const { return samples_.empty(); }
  // Whether the value at t (relative to the first sample) can be given: a sample at or after it.
  bool covers(common::time_ns t) const { return !samples_.empty() && newest() >= t; }
  // Channel `channel` at t (requires covers(t) and t not before what forget_before dropped).
  double at(common::time_ns t, std::size_t channel) const;
  // Drops samples no lookup at or after `t` needs.
  void forget_before(common::time_ns t);
  common::time_ns newest() const { return samples_.back().t; }
  // Some lookup fell between two samples.
  bool interpolated() const { return interpolated_; }

 private:
  struct sample {
    common::time_ns t;
    std::vector<double> values;
  };
  std::deque<sample> samples_;
  bool started_ = false;
  common::time_ns origin_ = 0;
  mutable bool interpolated_ = false;
};

}  // namespace busride::sensors
