#pragma once
// The clock of a live source (issue 25): when its sample at device time t (after its first
// sample) arrives on CLOCK_MONOTONIC, so that the run grants step k as soon as sample k is in
// (plus a margin) and follows the drift between the device's time stamps and the host.
//
// Arrival = device time + transport delay, and the delay is never below the link's own: so the
// clock is the lower envelope of (arrival − device time). Its slope (drift) comes from the
// earliest arrival of the first whole second against that of the latest whole second; its
// offset from the latest second's, lowered at once when a sample arrives earlier than predicted
// (a source running ahead then waits only the margin). A device without time stamps has
// device time = arrival time − the first arrival: drift 0, anchored on its arrivals.
#include <cstdint>

#include "busride/common/time.hpp"

namespace busride::sensors {

class source_clock {
 public:
  // block_ns: the length of one envelope block of device time (1 s).
  explicit source_clock(common::time_ns block_ns = common::ns_per_second);

  // A sample: its device time relative to the source's first sample, and its arrival.
  void add(common::time_ns device_ns, common::time_ns arrival_ns);
  bool empty() const { return samples_ == 0; }
  // Predicted arrival of the sample at device time t: offset() + t·(1 + drift_ppm()·1e-6).
  common::time_ns offset_ns() const;
  double drift_ppm() const { return drift_ * 1e6; }
  common::time_ns arrival_of(common::time_ns device_ns) const;

 private:
  struct low {
    common::time_ns device = 0;
    common::time_ns lag = 0;  // arrival − device time
  };
  common::time_ns block_ns_;
  std::int64_t samples_ = 0;
  bool have_first_ = false, have_last_ = false;
  low first_{}, last_{}, current_{};  // first and latest whole block, and the block going on
  common::time_ns current_block_ = -1;
  double drift_ = 0;
};

}  // namespace busride::sensors
