// Lockstep logic without processes: grant policy and step-indexed inboxes. Expected values are
// derived by hand from the rules in docs/time-and-lockstep.md#grants.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "busride/runtime/alloc_counter.hpp"
#include "busride/runtime/grant_policy.hpp"
#include "busride/runtime/step_inbox.hpp"

namespace busride {
namespace {

using runtime::grant_policy;

TEST(GrantPolicy, StrictLockstepGrantsOneStepAfterEveryReport) {
  const grant_policy p(1, 10);
  EXPECT_EQ(p.stride(), 1);
  EXPECT_EQ(p.next_grant(-1, -1), 0);            // the initial step
  EXPECT_EQ(p.next_grant(-1, 0), std::nullopt);  // nobody finished step 0 yet
  EXPECT_EQ(p.next_grant(0, 0), 1);
  EXPECT_EQ(p.next_grant(9, 9), 10);
  EXPECT_EQ(p.next_grant(10, 10), std::nullopt);  // never beyond the last step
  // W = 1 reports every step.
  for (int k = 0; k <= 10; ++k) EXPECT_TRUE(p.should_report(k, k));
}

TEST(GrantPolicy, WindowPipelinesAndThinsGrantsToTheStride) {
  const grant_policy p(16, 1000);
  EXPECT_EQ(p.stride(), 8);
  EXPECT_EQ(p.next_grant(-1, -1), 15);           // steps 0..15 in flight at once
  EXPECT_EQ(p.next_grant(6, 15), std::nullopt);  // only 7 new steps: below the stride
  EXPECT_EQ(p.next_grant(7, 15), 23);
  EXPECT_EQ(p.next_grant(990, 1000), std::nullopt);
  EXPECT_EQ(p.next_grant(986, 999), 1000);  // the end is in reach: granted at once
  // Reports: every 8th step, the grant, and the last step.
  EXPECT_TRUE(p.should_report(8, 15));
  EXPECT_FALSE(p.should_report(9, 15));
  EXPECT_TRUE(p.should_report(15, 15));
  EXPECT_TRUE(p.should_report(1000, 1000));
}

TEST(GrantPolicy, ALeadingSourceHearsEverySixteenthStrictGrantAndIsNeverShort) {
  // Strict lockstep grants 0, 1, 2, ...: the lead-grant topic carries 0, 16, 32, ... and the
  // last step. A source leading by 2 · 16 then may always publish beyond the next step.
  constexpr common::step_index last = 100, stride = 16, lead = 2 * stride;
  common::step_index last_lead = -1;
  std::vector<common::step_index> sent;
  for (common::step_index g = 0; g <= last; ++g) {
    if (grant_policy::lead_grant_due(g, last_lead, last, stride)) {
      sent.push_back(g);
      last_lead = g;
    }
    // The step after the grant, and all of its batch of 16, is within the source's reach.
    const auto batch_end = (g + 1) / stride * stride + stride - 1;
    EXPECT_GE(last_lead + lead, std::min(batch_end, last)) << "grant " << g;
  }
  EXPECT_EQ(sent, (std::vector<common::step_index>{0, 16, 32, 48, 64, 80, 96, 100}));
  // A pipelined window grants in strides: a lead grant as soon as 16 steps have passed.
  EXPECT_FALSE(grant_policy::lead_grant_due(31, 16, 1000, stride));
  EXPECT_TRUE(grant_policy::lead_grant_due(35, 16, 1000, stride));
}

TEST(GrantPolicy, EveryComponentReachingTheGrantAlwaysYieldsTheNextGrant) {
  // The no-deadlock property: whatever W, when every component stands at the grant (and so
  // reports it), a larger grant follows until the last step.
  for (int w : {1, 2, 3, 7, 16, 64}) {
    const grant_policy p(w, 237);
    common::step_index g = *p.next_grant(-1, -1);
    int grants = 1;
    while (g < 237) {
      EXPECT_TRUE(p.should_report(g, g));
      const auto next = p.next_grant(g, g);
      ASSERT_TRUE(next.has_value()) << "W=" << w << " stuck at " << g;
      EXPECT_EQ(*next, std::min<common::step_index>(g + w, 237));
      g = *next;
      ++grants;
    }
    EXPECT_EQ(grants, (237 + w) / w);
  }
  EXPECT_THROW(grant_policy(0, 10), std::invalid_argument);
}

TEST(StepInbox, MatchesByKeyAndStepNotByArrival) {
  runtime::step_inbox<double> in;
  in.put("row3", 2, 2.5);
  in.put("front", 1, 1.0);
  in.put("row3", 1, 1.5);  // arrives after step 2: still step 1's value
  EXPECT_EQ(in.at("row3", 1), 1.5);
  EXPECT_EQ(in.at("row3", 2), 2.5);
  EXPECT_FALSE(in.has("front", 2));
  in.put("row3", 1, 1.5);  // an identical duplicate is harmless
  EXPECT_THROW(in.put("row3", 1, 9.0), std::runtime_error);
  in.release_before(2);
  EXPECT_FALSE(in.has("row3", 1));
  EXPECT_EQ(in.size(), 1u);
  in.put("row3", 1, 7.0);  // a late sample of a consumed step is dropped
  EXPECT_FALSE(in.has("row3", 1));
  EXPECT_THROW(in.at("front", 5), std::logic_error);
}

// Samples far ahead of the floor (a leading road, a sink's slack) and releases that jump over many
// steps: every sample stays filed under its own step, whatever the storage's length.
TEST(StepInbox, KeepsSamplesFarAheadAndForgetsOnlyWhatIsReleased) {
  runtime::step_inbox<double> in;
  for (common::step_index k = 0; k < 1000; k += 7) in.put("row3", k, 0.5 * k);
  in.put("row3", 5000, -1.0);
  in.put("front", 3, 3.0);
  for (common::step_index k = 0; k < 1000; ++k) EXPECT_EQ(in.has("row3", k), k % 7 == 0) << k;
  EXPECT_EQ(in.at("row3", 994), 497.0);
  EXPECT_EQ(in.at("row3", 5000), -1.0);
  EXPECT_EQ(in.size(), 1000u / 7 + 1 + 1 + 1);
  in.release_before(500);
  EXPECT_FALSE(in.has("front", 3));
  EXPECT_FALSE(in.has("row3", 497));
  EXPECT_EQ(in.at("row3", 504), 252.0);
  EXPECT_EQ(in.size(), (994u - 504) / 7 + 1 + 1);
  in.release_before(4999);
  EXPECT_EQ(in.size(), 1u);
  EXPECT_EQ(in.at("row3", 5000), -1.0);
  in.put("row3", 5000 + 1024, 2.0);  // a power of two after the kept one: both kept
  EXPECT_EQ(in.at("row3", 5000), -1.0);
  EXPECT_EQ(in.at("row3", 6024), 2.0);
  EXPECT_EQ(in.size(), 2u);
}

// Issue 25: once it has seen its keys, filing, finding and releasing a step allocates nothing, also
// for values with a vector (every slot starts as a copy of the first value and keeps its storage).
TEST(StepInbox, AStepAllocatesNothingOnceWarm) {
  if (!runtime::alloc_counting()) GTEST_SKIP() << "not counted in a sanitizer build";
  runtime::step_inbox<std::vector<double>> in;
  const std::vector<std::string> seats{"front_passenger_window_seat", "row3_aisle_seat_left"};
  const std::vector<double> value(12, 0.25);
  auto step = [&](common::step_index k) {
    for (const auto& seat : seats) in.put(seat, k + 8, value);  // 8 steps ahead
    for (const auto& seat : seats) EXPECT_EQ(in.at(seat, k).size(), 12u);
    in.release_before(k + 1);
  };
  for (const auto& seat : seats)
    for (common::step_index k = 0; k < 8; ++k) in.put(seat, k, value);
  const auto before = runtime::thread_allocations();
  for (common::step_index k = 0; k < 1000; ++k) step(k);
  EXPECT_EQ(runtime::thread_allocations() - before, 0u);
}

}  // namespace
}  // namespace busride
