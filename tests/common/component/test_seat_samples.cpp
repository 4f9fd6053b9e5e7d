// Seat batches: a sample carries every seat of its publisher; readers file it seat by seat and
// address body points by name, whatever order or names the publisher uses.
#include <gtest/gtest.h>

#include "busride/common/error.hpp"
#include "busride/component/seat_samples.hpp"

namespace {
using namespace busride;
using component::seat_body;
using component::seat_floor;

TEST(SeatSamples, FloorSampleFilesEverySeatAtItsStep) {
  auto s = component::floor_sample("r", "vehicle", {"driver", "row3"}, true);
  s.k = 5;
  s.z_m = {0.1, 0.2};
  s.z_dot_mps = {1.1, 1.2};
  s.z_ddot_mps2 = {2.1, 2.2};
  runtime::step_inbox<seat_floor> in;
  component::file_seats(s, in);
  ASSERT_TRUE(in.has("driver", 5));
  ASSERT_TRUE(in.has("row3", 5));
  EXPECT_FALSE(in.has("row3", 4));
  EXPECT_EQ(in.at("row3", 5), (seat_floor{0.2, 1.2, 2.2, true}));
  EXPECT_EQ(in.at("driver", 5), (seat_floor{0.1, 1.1, 2.1, true}));
}

TEST(SeatSamples, TwoPublishersServeDisjointSeats) {
  auto vehicle = component::floor_sample("r", "vehicle", {"driver"}, true);
  auto sensor = component::floor_sample("r", "sensor:rec.csv", {"row3"}, false);
  sensor.z_ddot_mps2[0] = -3.0;
  runtime::step_inbox<seat_floor> in;
  component::file_seats(vehicle, in);
  component::file_seats(sensor, in);
  EXPECT_TRUE(in.at("driver", 0).displacement_valid);
  EXPECT_FALSE(in.at("row3", 0).displacement_valid);
  EXPECT_EQ(in.at("row3", 0).z_ddot_mps2, -3.0);
}

TEST(SeatSamples, MismatchedLengthsNameTopicStepAndSource) {
  auto s = component::floor_sample("r", "sensor:x.csv", {"a", "b"}, true);
  s.k = 12;
  s.z_dot_mps.pop_back();
  runtime::step_inbox<seat_floor> in;
  try {
    component::file_seats(s, in);
    FAIL() << "a short z_dot_mps was filed";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("FloorMotion step 12"), std::string::npos) << m;
    EXPECT_NE(m.find("sensor:x.csv"), std::string::npos) << m;
    EXPECT_NE(m.find("z_dot_mps"), std::string::npos) << m;
  }
  EXPECT_EQ(in.size(), 0u);
}

TEST(SeatSamples, SeatForcesFilePerSeat) {
  auto s = component::force_sample("r", {"a", "b", "c"});
  s.k = 3;
  s.force_n = {1.0, -2.0, 3.5};
  runtime::step_inbox<double> in;
  component::file_seats(s, in);
  EXPECT_EQ(in.at("b", 3), -2.0);
  EXPECT_EQ(in.at("c", 3), 3.5);
}

TEST(SeatSamples, BodyPointsAreReadByNameInTheReadersOrder) {
  // The publisher's own names and order (a literature model); the reader wants three of them.
  auto s = component::body_sample("r", "occupant:m", {"seat", "pelvis", "upper_torso", "head"},
                                  {"s1", "s2"});
  s.k = 0;
  s.acc_mps2 = {1, 2, 3, 4, 11, 12, 13, 14};
  s.seat_force_n = {100, 200};
  component::body_filer file({"head", "seat", "upper_torso"});
  runtime::step_inbox<seat_body> in;
  file(s, in);
  EXPECT_EQ(in.at("s1", 0), (seat_body{{4, 1, 3}, 100}));
  EXPECT_EQ(in.at("s2", 0), (seat_body{{14, 11, 13}, 200}));
  // A later sample with the same names reuses the mapping; one with other names is remapped.
  s.k = 1;
  s.point = {"head", "upper_torso", "pelvis", "seat"};
  file(s, in);
  EXPECT_EQ(in.at("s1", 1), (seat_body{{1, 4, 2}, 100}));
}

TEST(SeatSamples, AMissingBodyPointIsNamedWithWhatThePublisherHas) {
  auto s = component::body_sample("r", "sensor:udp:127.0.0.1:9000", {"seat", "head"}, {"row3"});
  component::body_filer file({"seat", "chest"});
  runtime::step_inbox<seat_body> in;
  try {
    file(s, in);
    FAIL() << "a sample without 'chest' was filed";
  } catch (const common::input_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'chest'"), std::string::npos) << m;
    EXPECT_NE(m.find("sensor:udp:127.0.0.1:9000"), std::string::npos) << m;
    EXPECT_NE(m.find("seat, head"), std::string::npos) << m;
  }
}

TEST(SeatSamples, ABodyMatrixOfTheWrongSizeIsRefused) {
  auto s = component::body_sample("r", "occupant:m", {"seat", "head"}, {"a", "b"});
  s.acc_mps2.pop_back();
  component::body_filer file({"seat"});
  runtime::step_inbox<seat_body> in;
  EXPECT_THROW(file(s, in), std::runtime_error);
}

// Several steps per sample (issue 9): what a writer adds with add_step is what a reader files,
// step by step, with nothing shifted between steps or seats.
TEST(SeatSamples, AFloorBatchFilesEverySeatOfEveryStep) {
  auto s = component::floor_sample("r", "vehicle", {"driver", "row3"}, true);
  component::clear_steps(s);
  for (common::step_index k = 7; k < 10; ++k) {
    const auto at = component::add_step(s, k, 1'000'000) * 2;
    for (std::size_t seat = 0; seat < 2; ++seat) {
      const double v = static_cast<double>(k) + 0.1 * static_cast<double>(seat);
      s.z_m[at + seat] = v, s.z_dot_mps[at + seat] = 10 + v, s.z_ddot_mps2[at + seat] = 20 + v;
      s.x_ddot_mps2[at + seat] = 30 + v, s.y_ddot_mps2[at + seat] = 40 + v;
    }
  }
  EXPECT_EQ(s.k, 7);
  EXPECT_EQ(s.steps, 3);
  EXPECT_EQ(s.time_ns, 7'000'000);
  EXPECT_EQ(s.z_m.size(), 6u);
  runtime::step_inbox<seat_floor> in;
  component::file_seats(s, in);
  EXPECT_EQ(in.size(), 6u);
  EXPECT_EQ(in.at("driver", 7), (seat_floor{7.0, 17.0, 27.0, true, 37.0, 47.0}));
  EXPECT_EQ(in.at("row3", 9), (seat_floor{9.1, 19.1, 29.1, true, 39.1, 49.1}));
  EXPECT_FALSE(in.has("row3", 10));
  // A step out of order is the writer's bug, not a sample to send.
  EXPECT_THROW(component::add_step(s, 11, 1'000'000), std::logic_error);
}

TEST(SeatSamples, ABatchWhoseStepsDoNotMatchItsValuesIsRefused) {
  auto s = component::floor_sample("r", "sensor:x.csv", {"a", "b"}, true);
  s.k = 40;
  s.steps = 2;  // says two steps, holds one
  runtime::step_inbox<seat_floor> in;
  try {
    component::file_seats(s, in);
    FAIL() << "a sample of 2 steps with the values of one was filed";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("FloorMotion step 40"), std::string::npos) << m;
    EXPECT_NE(m.find("steps × seats"), std::string::npos) << m;
  }
  s.steps = 0;  // a writer that forgot the field
  try {
    component::file_seats(s, in);
    FAIL() << "a sample of 0 steps was filed";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("holds 0 steps"), std::string::npos) << e.what();
  }
  EXPECT_EQ(in.size(), 0u);
}

TEST(SeatSamples, ABodyBatchFilesEachStepsPointsAndFloor) {
  auto s = component::body_sample("r", "occupant:m", {"seat", "head"}, {"s1", "s2"}, true);
  component::clear_steps(s);
  for (common::step_index k = 0; k < 2; ++k) {
    const auto at = component::add_step(s, k, 1'000'000, true);
    for (std::size_t seat = 0; seat < 2; ++seat) {
      const auto v = at * 2 + seat;
      const double base = 100.0 * static_cast<double>(k) + 10.0 * static_cast<double>(seat);
      s.acc_mps2[2 * v] = base + 1, s.acc_mps2[2 * v + 1] = base + 2;
      s.seat_force_n[v] = base + 3;
      for (std::size_t a = 0; a < 3; ++a) s.floor_acc_mps2[3 * v + a] = base + 4 + a;
    }
  }
  component::body_filer file({"head", "seat"});
  runtime::step_inbox<seat_body> in;
  file(s, in);
  EXPECT_EQ(in.at("s1", 0), (seat_body{{2, 1}, 3, true, {4, 5, 6}}));
  EXPECT_EQ(in.at("s2", 1), (seat_body{{112, 111}, 113, true, {114, 115, 116}}));
  s.seat_force_n.pop_back();
  EXPECT_THROW(file(s, in), std::runtime_error);
}

TEST(SeatSamples, AWheelBatchSplitsIntoOneSamplePerStep) {
  dds::wheel_input s;
  s.run = "r";
  component::clear_steps(s);
  for (common::step_index k = 32; k < 35; ++k) {
    const auto at = component::add_step(s, k, 2'000'000, 4);
    for (std::size_t c = 0; c < 4; ++c) {
      s.elevation_m[at * 4 + c] = static_cast<double>(k) + 0.01 * static_cast<double>(c);
      s.elevation_rate_mps[at * 4 + c] = -static_cast<double>(k);
    }
  }
  runtime::step_inbox<dds::wheel_input> in;
  component::file_steps(s, in, 2'000'000);
  ASSERT_EQ(in.size(), 3u);
  const auto& w = in.at("", 33);
  EXPECT_EQ(w.k, 33);
  EXPECT_EQ(w.steps, 1);
  EXPECT_EQ(w.time_ns, 66'000'000);
  EXPECT_EQ(w.elevation_m, (std::vector<double>{33.0, 33.01, 33.02, 33.03}));
  EXPECT_EQ(w.elevation_rate_mps, (std::vector<double>(4, -33.0)));
  s.elevation_rate_mps.pop_back();
  EXPECT_THROW(component::file_steps(s, in, 2'000'000), std::runtime_error);
}

}  // namespace
