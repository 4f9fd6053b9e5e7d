// `busride run --colocate`: stages run as one process on the stage host, handing each other their
// values directly. A co-located run must be bit-identical to the same run as separate processes
// (one-way and two-way, both vendors), also beside a floor sensor and a body sink, and a group
// the runtime cannot run is refused before anything starts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "test_run_helpers.hpp"

namespace busride::test {
namespace {

const std::vector<std::string> scenario = {"--seats",      "front_passenger,row3",
                                           "--speed-kmh",  "40",
                                           "--duration-s", "1",
                                           "--road",       "iso8608",
                                           "--rate-hz",    "1000"};

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// Runs `busride run` with the scenario, `extra` and the time series into `dir`; the log.
std::string run_into(const std::filesystem::path& dir, const std::vector<std::string>& extra) {
  std::string log;
  EXPECT_EQ(run(with(with(with({"run"}, scenario), extra), {"--timeseries", "--out", dir.string()}),
                dir, log),
            0)
      << log;
  return log;
}

void expect_same_outputs(const std::filesystem::path& separate,
                         const std::filesystem::path& colocated) {
  for (const char* file : {"metrics.csv", "timeseries.csv"}) {
    const auto a = slurp(separate / file), b = slurp(colocated / file);
    EXPECT_FALSE(a.empty()) << separate / file;
    EXPECT_TRUE(a == b) << file << " differs between " << separate << " and " << colocated;
  }
}

TEST(Colocate, EveryStageInOneProcessIsBitIdenticalToSeparateProcesses) {
  for (const std::string vendor : {"fast", "cyclone"})
    for (const std::string coupling : {"one-way", "two-way"}) {
      const auto name = vendor + "-" + coupling;
      const auto separate = fresh_dir("separate-" + name);
      const auto colocated = fresh_dir("colocated-" + name);
      const std::vector<std::string> common = {"--dds", vendor, "--coupling", coupling};
      run_into(separate, common);
      const auto log =
          run_into(colocated, with(common, {"--colocate", "road,vehicle,occupant,evaluator"}));
      EXPECT_NE(log.find("1 components ready"), std::string::npos) << log;
      expect_same_outputs(separate, colocated);
      // The same stages as a thread of the orchestrator's process (ROS 2's component container):
      // grants and reports by the vendor's intra-process delivery.
      const auto inside = fresh_dir("in-orchestrator-" + name);
      const auto in_log =
          run_into(inside, with(common, {"--colocate", "road,vehicle,occupant,evaluator",
                                         "--colocate-in", "orchestrator"}));
      EXPECT_NE(in_log.find("road+vehicle+occupant+evaluator runs in this process"),
                std::string::npos)
          << in_log;
      EXPECT_NE(in_log.find("1 components ready"), std::string::npos) << in_log;
      expect_same_outputs(separate, inside);
    }
}

TEST(Colocate, GroupsBesideAFloorSensorAndABodySinkEqualSeparateProcesses) {
  const auto dir = fresh_dir("sensor");
  const auto floor = dir / "floor.csv";
  {
    std::ofstream out(floor);
    out << "time_s,row3.floor.acc_z\n";
    for (int i = 0; i <= 1000; ++i) out << i / 1000.0 << "," << 0.8 * std::sin(i * 0.03) << "\n";
  }
  for (const std::string vendor : {"fast", "cyclone"}) {
    const auto separate = fresh_dir("sensor-separate-" + vendor);
    const std::vector<std::string> common = {"--dds", vendor, "--sensor",
                                             "floor:row3=file:" + floor.string()};
    run_into(separate,
             with(common, {"--output-to", "body:row3=file:" + (separate / "body.csv").string()}));
    // The occupant takes front_passenger's floor from the vehicle beside it and row3's from the
    // sensor over DDS; the evaluator beside it takes every body response directly.
    for (const std::string group :
         {"vehicle,occupant", "occupant,evaluator", "road,vehicle,occupant,evaluator"}) {
      auto tag = group;
      std::replace(tag.begin(), tag.end(), ',', '-');
      const auto colocated = fresh_dir("sensor-" + vendor + "-" + tag);
      run_into(colocated, with(common, {"--colocate", group, "--output-to",
                                        "body:row3=file:" + (colocated / "body.csv").string()}));
      expect_same_outputs(separate, colocated);
      EXPECT_TRUE(slurp(separate / "body.csv") == slurp(colocated / "body.csv")) << group;
    }
    // In the orchestrator's process, the sensor and the sink still separate processes.
    const auto inside = fresh_dir("sensor-" + vendor + "-in-orchestrator");
    run_into(inside, with(common, {"--colocate", "road,vehicle,occupant,evaluator", "--colocate-in",
                                   "orchestrator", "--output-to",
                                   "body:row3=file:" + (inside / "body.csv").string()}));
    expect_same_outputs(separate, inside);
    EXPECT_TRUE(slurp(separate / "body.csv") == slurp(inside / "body.csv"));
  }
}

TEST(Colocate, AGroupTheRuntimeCannotRunIsRefusedBeforeAnythingStarts) {
  const auto dir = fresh_dir("refused");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--colocate", "vehicle,evaluator"}, "the occupant between them"},
      {{"--colocate", "road,sensor"}, "'sensor' is not a stage kind"},
      {{"--colocate", "road"}, "at least two kinds"},
      {{"--colocate", "road,vehicle", "--colocate", "vehicle,occupant"}, "in two groups"},
      {{"--colocate", "road,vehicle", "--dds-road", "cyclone", "--dds", "fast"},
       "share one participant"},
      {{"--colocate", "road,vehicle", "--sensor", "road:both=file:" + (dir / "x.csv").string()},
       "this run has no road process"},
      {{"--colocate-in", "orchestrator"}, "has nothing to host"},
      {{"--colocate", "road,vehicle", "--colocate-in", "orchestrator", "--connect"},
       "cannot be combined with --connect"},
      {{"--colocate", "road,vehicle", "--colocate-in", "orchestrator", "--secure"},
       "cannot be combined with --secure"},
      {{"--colocate", "road,vehicle", "--colocate-in", "elsewhere"}, "--colocate-in"},
  };
  for (const auto& [args, message] : cases) {
    std::string log;
    EXPECT_EQ(run(with(with({"run"}, scenario), with(args, {"--out", dir.string()})), dir, log), 2)
        << log;
    EXPECT_NE(log.find(message), std::string::npos) << log;
  }
}

}  // namespace
}  // namespace busride::test
