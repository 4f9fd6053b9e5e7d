// What summary.json says about a real-time run (issue 25): lateness buckets, overrun bursts and
// the real-time factor of each 1 s window, from step lateness fed by hand.
#include <gtest/gtest.h>

#include <numeric>

#include "busride/runtime/realtime_stats.hpp"

namespace busride::runtime {
namespace {

constexpr common::time_ns ms = 1'000'000;

TEST(RealtimeStats, BucketsAddUpToTheStepsAndThoseAboveTheToleranceToTheOverruns) {
  realtime_stats s(ms, 0);  // 1 kHz, tolerance 0
  // Steps 1..10: on time but 3, 4, 5 (one burst) and 8 (another), and 9 early by 2 ms.
  const common::time_ns late[] = {0, -5000, 1, 250'000, 12 * ms, 0, -1, 3 * ms, -2 * ms, 0};
  for (int k = 1; k <= 10; ++k) s.add(k, k * ms, late[k - 1]);
  const auto& h = s.histogram();
  EXPECT_EQ(std::accumulate(h.begin(), h.end(), std::uint64_t{0}), 10u);
  EXPECT_EQ(s.overruns(), 4);
  EXPECT_EQ(h[0], 6u);  // <= 0
  // 1 ns rounds up to 1 µs: the 10 µs bucket; 250 µs: the 500 µs one; 12 ms: 20 ms; 3 ms: 5 ms.
  const auto bucket = [&](std::int64_t upper) {
    for (std::size_t i = 0; i < h.size(); ++i)
      if (realtime_stats::bucket_upper_us[i] == upper) return h[i];
    return std::uint64_t{999};
  };
  EXPECT_EQ(bucket(10), 1u);
  EXPECT_EQ(bucket(500), 1u);
  EXPECT_EQ(bucket(20000), 1u);
  EXPECT_EQ(bucket(5000), 1u);
  ASSERT_EQ(s.bursts().size(), 2u);
  EXPECT_EQ(s.bursts()[0].first_step, 3);
  EXPECT_EQ(s.bursts()[0].steps, 3);
  EXPECT_EQ(s.bursts()[0].worst_lateness_ns, 12 * ms);
  EXPECT_EQ(s.bursts()[1].first_step, 8);
  EXPECT_EQ(s.bursts()[1].steps, 1);
}

TEST(RealtimeStats, ATolerancePutsSmallLatenessOutOfTheBursts) {
  realtime_stats s(ms, 100'000);  // tolerance 100 µs
  s.add(1, ms, 50'000);
  s.add(2, 2 * ms, 100'000);
  s.add(3, 3 * ms, 100'001);
  EXPECT_EQ(s.overruns(), 1);
  ASSERT_EQ(s.bursts().size(), 1u);
  EXPECT_EQ(s.bursts()[0].first_step, 3);
}

TEST(RealtimeStats, EachWholeSecondWindowHasItsRealTimeFactor) {
  realtime_stats s(ms, 0);
  // 1 kHz: steps 1..1000 start the clock at step 1; window 2..1001 takes 0.5 s (x2), window
  // 1002..2001 takes 2 s (x0.5); the part window after it does not count.
  common::time_ns t = 0;
  s.add(1, t, 0);
  for (int k = 2; k <= 1001; ++k) s.add(k, t += ms / 2, 0);
  for (int k = 1002; k <= 2001; ++k) s.add(k, t += 2 * ms, 0);
  for (int k = 2002; k <= 2500; ++k) s.add(k, t += 10 * ms, 0);
  EXPECT_EQ(s.windows(), 2u);
  EXPECT_DOUBLE_EQ(s.window_factor_max(), 2.0);
  EXPECT_DOUBLE_EQ(s.window_factor_min(), 0.5);
}

}  // namespace
}  // namespace busride::runtime
