// Live samples onto the run's steps: the step resampler (floor and body sensors), the sample
// history (the road sensor's delayed contacts), the channel picks, and the reader thread with its
// jitter buffer (live_input) fed through a pipe.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "busride/common/error.hpp"
#include "busride/sensors/csv_line.hpp"
#include "busride/sensors/live_input.hpp"
#include "busride/sensors/posix_fd.hpp"
#include "busride/sensors/sample_history.hpp"
#include "busride/sensors/sample_stream.hpp"
#include "busride/sensors/sensor_channels.hpp"
#include "busride/sensors/step_resampler.hpp"

namespace busride::sensors {
namespace {

constexpr common::time_ns ms = 1'000'000;

TEST(StepResampler, SamplesOnTheGridAreUsedAsTheyAreAndTheFirstSampleIsTZero) {
  step_resampler r(ms);
  EXPECT_FALSE(r.ready(0));
  std::vector<double> out;
  const common::time_ns start = 5'000 * ms;  // a device clock that does not start at 0
  for (int k = 0; k < 4; ++k) {
    const double v[] = {0.1 * k + 0.3, -1.0 * k};
    r.push(start + k * ms, v);
    ASSERT_TRUE(r.ready(k));
    EXPECT_FALSE(r.ready(k + 1));
    r.at(k, out);
    EXPECT_EQ(out, (std::vector<double>{v[0], v[1]}));
  }
  EXPECT_FALSE(r.resampled());
}

TEST(StepResampler, ASlowerDeviceIsInterpolatedLinearlyBetweenItsSamples) {
  // 400 Hz samples of a ramp x = 2 t (t in s) onto a 1 kHz grid: linear interpolation is exact.
  step_resampler r(ms);
  std::vector<double> out;
  common::time_ns t = 0;
  for (common::step_index k = 0; k <= 20; ++k) {
    while (!r.ready(k)) {
      const double x = 2.0 * common::to_seconds(t);
      r.push(t, std::span<const double>(&x, 1));
      t += 2'500'000;
    }
    r.at(k, out);
    EXPECT_NEAR(out[0], 2.0 * common::to_seconds(k * ms), 1e-15) << k;
  }
  EXPECT_TRUE(r.resampled());
  EXPECT_THROW(r.push(0, std::vector<double>{1.0}), std::invalid_argument);
}

TEST(SampleHistory, DelayedLookupsInterpolateAndTheStartIsHeld) {
  sample_history h;
  for (int i = 0; i <= 10; ++i) {
    const double v[] = {static_cast<double>(i), 10.0 * i};
    h.push(1'000 * ms + i * 10 * ms, v);  // 100 Hz, keyed from its first sample
  }
  EXPECT_TRUE(h.covers(100 * ms));
  EXPECT_FALSE(h.covers(101 * ms));
  EXPECT_EQ(h.at(30 * ms, 0), 3.0);  // on a sample: the sample
  EXPECT_FALSE(h.interpolated());
  EXPECT_DOUBLE_EQ(h.at(35 * ms, 1), 35.0);  // between two: linear
  EXPECT_TRUE(h.interpolated());
  EXPECT_EQ(h.at(-250 * ms, 0), 0.0);  // before the measurement: its start, held
  h.forget_before(55 * ms);
  EXPECT_DOUBLE_EQ(h.at(55 * ms, 0), 5.5);  // what brackets 55 ms is kept
  EXPECT_THROW(h.push(1'000 * ms, std::vector<double>{0.0, 0.0}), std::invalid_argument);
}

stream_header header_of(const std::string& line) {
  return parse_stream_header(line, "test");
}

TEST(SensorChannels, FloorBodyAndRoadNamesFollowTheTimeSeries) {
  const auto floor = pick_floor_channels(
      header_of("time_s,row3.floor.z,row3.floor.vel_z,row3.floor.acc_z"), "row3", "", "t");
  EXPECT_EQ(floor.names, (std::vector<std::string>{"row3.floor.acc_z", "row3.floor.z",
                                                   "row3.floor.vel_z"}));
  EXPECT_TRUE(floor.displacement);
  EXPECT_FALSE(pick_floor_channels(header_of("time_s,acc"), "row3", "", "t").displacement);
  EXPECT_THROW(pick_floor_channels(header_of("time_s,a,b"), "row3", "", "t"), common::input_error);
  const auto body = pick_body_channels(header_of("time_s,head.acc_z,row3.seat.acc_z"), "row3",
                                       {"seat", "head"}, "t");
  EXPECT_EQ(body.index, (std::vector<std::size_t>{1, 0}));
  try {
    pick_body_channels(header_of("time_s,head.acc_z"), "row3", {"seat", "head"}, "sensor-x");
    FAIL() << "a missing point must be named";
  } catch (const common::input_error& e) {
    EXPECT_NE(std::string(e.what()).find("body point 'seat'"), std::string::npos) << e.what();
  }
  const auto road = pick_road_channels(header_of("distance_m,left_m,right_m,left_rate_mps"),
                                       "both", "t");
  EXPECT_EQ(road.left, 1);
  EXPECT_EQ(road.right, 2);
  EXPECT_EQ(road.left_rate, 3);
  EXPECT_EQ(road.right_rate, -1);  // differentiated
  EXPECT_EQ(road.distance, 0);
  const auto one = pick_road_channels(header_of("time_s,elevation_m"), "left", "t");
  EXPECT_EQ(one.left, 0);
  EXPECT_EQ(one.right, -1);  // the other track is level
  EXPECT_THROW(pick_road_channels(header_of("time_s,x"), "both", "t"), common::input_error);
  EXPECT_THROW(pick_road_channels(header_of("time_s,left_m"), "middle", "t"), common::input_error);
}

struct pipe_pair {
  unique_fd read, write;
  pipe_pair() {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe failed");
    read = unique_fd(fds[0]);
    write = unique_fd(fds[1]);
  }
  void put(const std::string& text) const {
    ASSERT_EQ(::write(write.get(), text.data(), text.size()), static_cast<ssize_t>(text.size()));
  }
};

TEST(LiveInput, DeliversEverySampleInOrderAndNamesTheEnd) {
  pipe_pair p;
  set_nonblocking(p.read.get(), "pipe");
  live_input in(adopt_byte_stream(std::move(p.read), "pipe:test"), {4});  // a tiny buffer
  // More lines than the buffer holds: the reader waits for room, nothing is dropped.
  std::thread writer([&] {
    p.put("time_s,acc\n");
    for (int i = 0; i < 50; ++i) p.put(std::to_string(i) + ".001," + std::to_string(i) + "\n");
    p.put("garbage line\n");
    p.write.reset();  // EOF
  });
  sample_line s;
  for (int i = 0; i < 50; ++i) {
    ASSERT_EQ(in.next(monotonic_now() + 5'000 * ms, s), live_input::outcome::sample) << i;
    EXPECT_EQ(s.values.at(0), i);
    EXPECT_EQ(s.time, i * 1'000'000'000LL + ms);
  }
  EXPECT_EQ(in.next(monotonic_now() + 5'000 * ms, s), live_input::outcome::ended);
  writer.join();
  const auto st = in.status();
  ASSERT_TRUE(st.header.has_value());
  EXPECT_EQ(st.header->channels, (std::vector<std::string>{"acc"}));
  EXPECT_EQ(st.counters.received, 51);
  EXPECT_EQ(st.counters.garbled, 1);
  ASSERT_EQ(st.problems.size(), 1u);
  EXPECT_EQ(st.problems[0].where.line, 52);
  EXPECT_NE(st.end_message.find("pipe:test"), std::string::npos) << st.end_message;
}

TEST(LiveInput, ASilentSourceTimesOutAtTheDeadline) {
  pipe_pair p;
  set_nonblocking(p.read.get(), "pipe");
  live_input in(adopt_byte_stream(std::move(p.read), "pipe:silent"));
  p.put("time_s,acc\n0,1\n");
  sample_line s;
  ASSERT_EQ(in.next(monotonic_now() + 5'000 * ms, s), live_input::outcome::sample);
  EXPECT_EQ(in.next(monotonic_now() + 30 * ms, s), live_input::outcome::timeout);
  EXPECT_FALSE(in.has_sample());
}

}  // namespace
}  // namespace busride::sensors
