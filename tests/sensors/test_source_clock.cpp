// The clock of a live source (issue 25): the lower envelope of arrival − device time, its drift
// from whole seconds, lowered at once by a sample that arrives early.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "busride/sensors/source_clock.hpp"

namespace busride::sensors {
namespace {

constexpr common::time_ns ms = 1'000'000;

// A 1 kHz device whose time stamps run 100 ppm fast: sample i (device time i ms) arrives at
// base + i ms / 1.0001 plus a delay of 20 µs and up to 2 ms more.
TEST(SourceClock, FollowsADeviceRunning100PpmFastFromItsEarliestArrivals) {
  source_clock c;
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<common::time_ns> jitter(0, 2 * ms);
  const common::time_ns base = 5'000'000'000;
  auto on_time = [&](std::int64_t i) {
    return base + static_cast<common::time_ns>(std::llround(i * ms / 1.0001)) + 20'000;
  };
  for (std::int64_t i = 0; i <= 5000; ++i)
    c.add(i * ms, on_time(i) + (i % 97 == 0 ? 0 : jitter(rng)));  // some arrive without delay
  EXPECT_NEAR(c.drift_ppm(), -99.99, 1.0);
  // The predicted arrival of a later sample: within a few µs of the undelayed one.
  EXPECT_NEAR(static_cast<double>(c.arrival_of(6000 * ms)), static_cast<double>(on_time(6000)),
              10'000);
}

TEST(SourceClock, ASampleEarlierThanPredictedMovesTheClockAtOnce) {
  source_clock c;
  for (std::int64_t i = 0; i < 2500; ++i) c.add(i * ms, 1'000'000'000 + i * ms + 500'000);
  EXPECT_EQ(c.arrival_of(3000 * ms), 1'000'000'000 + 3000 * ms + 500'000);
  c.add(2500 * ms, 1'000'000'000 + 2500 * ms + 100'000);  // 400 µs ahead
  EXPECT_EQ(c.arrival_of(3000 * ms), 1'000'000'000 + 3000 * ms + 100'000);
}

// A device without time stamps: its device time is its arrival after the first.
TEST(SourceClock, ADeviceWithoutTimeStampsIsAnchoredOnItsArrivals) {
  source_clock c;
  const common::time_ns first = 777'000'000;
  common::time_ns a = first;
  for (int i = 0; i < 3000; ++i, a += ms + (i % 3) * 1000) c.add(a - first, a);
  EXPECT_EQ(c.drift_ppm(), 0.0);
  EXPECT_EQ(c.arrival_of(0), first);
  EXPECT_EQ(c.arrival_of(10 * ms), first + 10 * ms);
}

}  // namespace
}  // namespace busride::sensors
