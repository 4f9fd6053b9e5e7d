#pragma once
// Reliable ping-pong over the transport: the cost of one lockstep exchange
// (docs/dds.md#cost-of-an-exchange). The ping side writes a wheel_input with k = i on topic
// "busride_ping"; the pong side echoes it on "busride_pong"; both block in
// participant::wait_for_data, as a component does.
#include <chrono>
#include <vector>

#include "busride/dds/transport.hpp"

namespace busride::dds {

struct ping_stats {
  std::vector<double> rtt_us;       // sorted round-trip times
  double quantile(double f) const;  // f in [0, 1], nearest rank
};

// Echoes until the stop sample (k = -1). Throws std::runtime_error if no peer matches, or nothing
// arrives, within `timeout`.
void run_pong(participant& p, std::chrono::nanoseconds timeout);

// `warmup` unmeasured then `count` measured round trips, then sends the stop sample.
// Throws std::runtime_error on a timeout.
ping_stats run_ping(participant& p, int count, int warmup, std::chrono::nanoseconds timeout);

}  // namespace busride::dds
