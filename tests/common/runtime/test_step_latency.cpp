// The step-latency histogram: quantiles by rank, to the 1 µs bin, and the exact maximum.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace busride::runtime
