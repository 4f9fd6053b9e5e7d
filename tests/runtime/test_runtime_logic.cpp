// Lockstep logic without processes: grant policy, step-indexed inboxes, the scenario text form,
// the floor replay. Expected values are derived by hand from the rules in DESIGN §2.
#include <gtest/gtest.h>

#include <cmath>

#include "busride/common/error.hpp"
#include "busride/evaluator/acceleration_csv.hpp"
#include "busride/orchestration/distributed.hpp"
#include "busride/runtime/grant_policy.hpp"
#include "busride/runtime/step_inbox.hpp"
#include "busride/sensors/floor_replay.hpp"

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
  EXPECT_EQ(p.stride(), 4);
  EXPECT_EQ(p.next_grant(-1, -1), 15);           // steps 0..15 in flight at once
  EXPECT_EQ(p.next_grant(2, 15), std::nullopt);  // only 3 new steps: below the stride
  EXPECT_EQ(p.next_grant(3, 15), 19);
  EXPECT_EQ(p.next_grant(990, 1000), std::nullopt);
  EXPECT_EQ(p.next_grant(986, 999), 1000);  // the end is in reach: granted at once
  // Reports: every 4th step, the grant, and the last step.
  EXPECT_TRUE(p.should_report(8, 15));
  EXPECT_FALSE(p.should_report(9, 15));
  EXPECT_TRUE(p.should_report(15, 15));
  EXPECT_TRUE(p.should_report(1000, 1000));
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

TEST(DistributedSetup, TextFormRoundTripsEveryFieldExactly) {
  orchestration::distributed_setup d;
  d.s.id = "sweep-7";
  d.s.speed_kmh = 0.1 + 0.2;  // 0.30000000000000004: needs all 17 digits
  d.s.seats = {"front_passenger", "row3"};
  d.s.duration_ns = 1'234'567'891;
  d.s.step_ns = 500'000;
  d.s.method = linear::integrator::cvode;
  d.s.coupling_mode = orchestration::coupling::one_way;
  d.s.road.set_correlation(1.0 / 3.0);  // doubles inside the road message too
  d.s.road.mutable_sine()->set_amplitude_m(0.1 + 0.2);
  d.grant_window = 16;
  d.timeseries = true;
  d.sensor_csv["row3"] = "/tmp/floor.csv";
  const auto back = orchestration::from_config_text(orchestration::to_config_text(d), "t");
  EXPECT_EQ(back.s.id, d.s.id);
  EXPECT_EQ(back.s.speed_kmh, d.s.speed_kmh);
  EXPECT_EQ(back.s.seats, d.s.seats);
  EXPECT_EQ(back.s.duration_ns, d.s.duration_ns);
  EXPECT_EQ(back.s.step_ns, d.s.step_ns);
  EXPECT_EQ(back.s.method, d.s.method);
  EXPECT_EQ(back.s.road.SerializeAsString(), d.s.road.SerializeAsString());
  EXPECT_EQ(back.grant_window, 16);
  EXPECT_TRUE(back.timeseries);
  EXPECT_EQ(back.sensor_csv, d.sensor_csv);
}

TEST(DistributedSetup, BadTextNamesLineAndField) {
  try {
    orchestration::from_config_text("id: x\nspeed_kmh: fast\nroad:\n", "assignment");
    FAIL() << "no error";
  } catch (const common::input_error& e) {
    EXPECT_NE(std::string(e.what()).find("assignment:2 field speed_kmh"), std::string::npos)
        << e.what();
  }
  orchestration::distributed_setup d;
  d.s.coupling_mode = orchestration::coupling::two_way;
  d.sensor_csv["row3"] = "x.csv";
  EXPECT_THROW(orchestration::validate(d), common::input_error);  // sensor + two-way
}

TEST(FloorReplay, SameRateIsSampleForSampleAndOtherRatesInterpolateLinearly) {
  // A ramp a(t) = 3 t recorded at 500 Hz: linear interpolation is exact on a ramp.
  std::string csv = "time_s,row3.floor.acc_z\n";
  for (int i = 0; i <= 500; ++i)
    csv += std::to_string(i / 500.0) + "," + std::to_string(3.0 * i / 500.0) + "\n";
  const auto table = evaluator::parse_acceleration_csv(csv, "ramp.csv");
  const sensors::floor_replay same(table, "row3", 2'000'000, 400);  // 500 Hz run
  EXPECT_FALSE(same.resampled());
  EXPECT_EQ(same.acceleration(123), table.channels[0].samples[123]);
  const sensors::floor_replay fine(table, "row3", 1'000'000, 1000);  // 1 kHz run
  EXPECT_TRUE(fine.resampled());
  EXPECT_NEAR(fine.acceleration(333), 3.0 * 0.333, 1e-9);
  EXPECT_THROW(sensors::floor_replay(table, "row3", 1'000'000, 1001), common::input_error);
  EXPECT_THROW(sensors::floor_replay(table, "row9", 2'000'000, 10, {"nope", true}),
               common::input_error);
}

}  // namespace
}  // namespace busride
