// The floor replay (a recorded floor accelerometer on the run's step grid) and the floor
// sensor stage built on it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "busride/common/error.hpp"
#include "busride/evaluator/acceleration_csv.hpp"
#include "busride/sensors/floor_replay.hpp"
#include "busride/sensors/floor_sensor_stage.hpp"

namespace busride {
namespace {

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

TEST(FloorSensorStage, ReadsTheRecordOnTheScenarioGridAndSaysWhenItResampled) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("busride-floor-stage-" + std::to_string(::getpid()) + ".csv");
  {
    std::ofstream out(path);
    out << "time_s,row3.floor.acc_z\n";
    for (int i = 0; i <= 500; ++i) out << i / 500.0 << "," << 2.0 * i / 500.0 << "\n";
  }
  common::scenario s;
  s.seats = {"row3"};
  s.duration_ns = common::ns_per_second;
  s.step_ns = 2'000'000;  // 500 Hz: the record's own rate
  const sensors::floor_sensor_stage same(s, "row3", path, "");
  EXPECT_TRUE(same.note().empty());
  EXPECT_NEAR(same.acceleration(250), 1.0, 1e-12);
  s.step_ns = 1'000'000;  // 1 kHz: resampled, and the note names the file and both rates
  const sensors::floor_sensor_stage fine(s, "row3", path, "");
  EXPECT_NE(fine.note().find(path.string()), std::string::npos) << fine.note();
  EXPECT_NE(fine.note().find("500 Hz"), std::string::npos) << fine.note();
  EXPECT_NE(fine.note().find("1000 Hz"), std::string::npos) << fine.note();
  EXPECT_NEAR(fine.acceleration(333), 2.0 * 0.333, 1e-9);
  s.duration_ns = 2 * common::ns_per_second;  // longer than the record
  EXPECT_THROW(sensors::floor_sensor_stage(s, "row3", path, ""), common::input_error);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace busride
