// The step-latency histogram: quantiles by rank, to the 1 µs bin, and the exact maximum.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "busride/runtime/step_latency.hpp"

namespace busride::runtime {
namespace {

TEST(StepLatency, QuantilesFollowTheRankOfTheSortedSamples) {
  step_latency l;
  EXPECT_EQ(l.quantile_us(0.5), 0.0);
  for (int us = 1; us <= 100; ++us) l.add(us * 1000 + 200);  // 1.2 µs .. 100.2 µs
  EXPECT_EQ(l.count(), 100u);
  EXPECT_DOUBLE_EQ(l.quantile_us(0.50), 50.5);  // 50th sample is 50.2 µs: bin [50, 51)
  EXPECT_DOUBLE_EQ(l.quantile_us(0.99), 99.5);
  EXPECT_DOUBLE_EQ(l.max_us(), 100.2);
  EXPECT_NEAR(l.mean_us(), 50.7, 1e-9);
}

TEST(StepLatency, BeyondTheLastBinCountsAsTheMaximum) {
  step_latency l;
  l.add(5'000'000'000);  // 5 s
  l.add(-3);             // clock oddity: counted as 0
  EXPECT_DOUBLE_EQ(l.quantile_us(1.0), 5e6);
  EXPECT_DOUBLE_EQ(l.quantile_us(0.5), 0.5);
}

// Samples on both sides of the 1 ms blocks the quantile walks first: the same ranks as one
// sample after another, and the counts below a bound add up bin by bin.
TEST(StepLatency, QuantilesAndCountsAcrossBlocksAreThoseOfTheSortedSamples) {
  step_latency l;
  std::vector<std::int64_t> ns;
  for (int i = 0; i < 3000; ++i) ns.push_back((i * 7919LL) % 5'000'000 + 999);  // 1 µs .. 5 ms
  for (const auto v : ns) l.add(v);
  std::sort(ns.begin(), ns.end());
  for (const double q : {0.001, 0.25, 0.5, 0.9, 0.99, 1.0}) {
    const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(ns.size())));
    EXPECT_DOUBLE_EQ(l.quantile_us(q), static_cast<double>(ns[rank - 1] / 1000) + 0.5) << q;
  }
  for (const double us : {0.0, 1.0, 999.0, 1000.0, 1001.0, 2500.0, 5000.0, 2e6}) {
    const auto below = std::count_if(
        ns.begin(), ns.end(), [&](std::int64_t v) { return static_cast<double>(v / 1000) < us; });
    EXPECT_EQ(l.count_below_us(us), static_cast<std::uint64_t>(below)) << us;
  }
}

}  // namespace
}  // namespace busride::runtime
