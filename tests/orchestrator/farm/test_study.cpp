// Studies: the default study's grid, sharding, JSON, and the corpus of bad configuration files.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>

#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"
#include "busride/farm/study.hpp"
#include "busride/farm/sweep.hpp"

namespace orch = busride::orchestration;
namespace fs = std::filesystem;

TEST(Study, DefaultStudyIsTheSourceGridAndAWholeCoachMap) {
  const auto st = orch::load_study(fs::path(BUSRIDE_CONFIG_DIR) / "studies" / "default.textproto");
  // 5 roads × 5 speeds (grid) + 1 road × 2 speeds (map).
  ASSERT_EQ(st.scenarios.size(), 27u);
  std::set<std::string> roads;
  std::set<double> speeds;
  int grid = 0, map = 0;
  for (const auto& c : st.scenarios) {
    if (c.sweep == "grid") {
      ++grid;
      roads.insert(c.road);
      speeds.insert(c.spec.speed_kmh);
      EXPECT_EQ(c.spec.seats, (std::vector<std::string>{"front_passenger", "row3"}));
      // thigh is the pelvis point of the 4-DOF occupant.
      EXPECT_EQ(c.points, (std::vector<std::string>{"head", "chest", "pelvis"}));
      EXPECT_EQ(c.keep_timeseries, c.spec.speed_kmh == 40.0) << c.spec.id;
    } else {
      ++map;
      EXPECT_EQ(c.sweep, "map");
      EXPECT_EQ(c.spec.seats.size(), 29u);  // every seat of county29
      EXPECT_TRUE(c.seat_map);
      EXPECT_TRUE(c.spec.road.has_iso8608());
      EXPECT_EQ(c.spec.road.iso8608().road_class(), "C");
    }
    EXPECT_EQ(c.spec.step_ns, 1'000'000);
    EXPECT_EQ(c.spec.vehicle, "county29");
  }
  EXPECT_EQ(grid, 25);
  EXPECT_EQ(map, 2);
  EXPECT_EQ(roads,
            (std::set<std::string>{"sine-waviness", "sine-bump", "pulse-bump", "random", "iso-c"}));
  EXPECT_EQ(speeds, (std::set<double>{20, 40, 60, 80, 100}));
  ASSERT_NE(st.find("grid.sine-bump.60kmh"), nullptr);
  EXPECT_TRUE(st.find("grid.sine-bump.60kmh")->spec.road.has_sine_bump());
  // The bump must have passed both axles before the end: lead-in + length + wheelbase at 20 km/h.
  const auto& slow = st.find("grid.sine-bump.20kmh")->spec;
  const double passed_s = (10.0 + 3.7 + 4.085) / (20.0 / 3.6);
  EXPECT_GT(busride::common::to_seconds(slow.duration_ns), passed_s + 2.0);
}

TEST(Study, ShardsPartitionTheScenarios) {
  for (std::size_t n : {0u, 1u, 7u, 27u}) {
    for (int count : {1, 2, 3, 5}) {
      std::vector<std::size_t> all;
      for (int i = 1; i <= count; ++i) {
        const auto part = orch::shard_selection(n, {i, count});
        all.insert(all.end(), part.begin(), part.end());
      }
      std::sort(all.begin(), all.end());
      ASSERT_EQ(all.size(), n);
      for (std::size_t k = 0; k < n; ++k) EXPECT_EQ(all[k], k);
    }
  }
  EXPECT_EQ(orch::parse_shard("2/4").index, 2);
  EXPECT_EQ(orch::parse_shard("2/4").count, 4);
  for (const char* bad : {"0/3", "4/3", "1/0", "a/b", "2", "1/2x", "-1/2"})
    EXPECT_THROW(orch::parse_shard(bad), busride::common::input_error) << bad;
}

TEST(Study, JsonStudyIsAccepted) {
  const fs::path dir = fs::temp_directory_path() / ("busride-json-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "study.json";
  std::ofstream(file) << R"({"name": "j", "sweeps": [{"name": "s", "roads": [{"name": "hump",
    "preset": "sine-bump"}], "speedsKmh": [30, 50], "seats": ["row3"], "durationS": 2}]})";
  const auto st = orch::load_study(file);
  ASSERT_EQ(st.scenarios.size(), 2u);
  EXPECT_EQ(st.scenarios[1].spec.id, "s.hump.50kmh");
  EXPECT_EQ(st.scenarios[1].spec.duration_ns, 2'000'000'000);
  std::ofstream(file) << R"({"name": "j", "sweeps": [{"speedsKmh": "fast"}]})";
  try {
    orch::load_study(file);
    FAIL() << "a wrong type in JSON was accepted";
  } catch (const busride::common::input_error& e) {
    EXPECT_NE(std::string(e.what()).find("study.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("speeds"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(Study, PointNamesMapAStudysNamesOntoTheModelsPoints) {
  const fs::path dir = fs::temp_directory_path() / ("busride-points-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "study.textproto";
  std::ofstream(file) << R"(name: "p"
sweeps { name: "s" roads { name: "hump" preset: "sine-bump" } speeds_kmh: [30] seats: ["row3"]
  points: ["upper_body", "head", "chest"]
  point_names { name: "upper_body" model_point: "chest" } }
sweeps { name: "d" roads { name: "hump" preset: "sine-bump" } speeds_kmh: [30] seats: ["row3"]
  points: ["thigh"] })";
  const auto st = orch::load_study(file);
  ASSERT_EQ(st.scenarios.size(), 2u);
  // Results keep the model's names, each once; the report shows the study's beside them.
  EXPECT_EQ(st.scenarios[0].points, (std::vector<std::string>{"chest", "head"}));
  EXPECT_EQ(st.scenarios[0].point_labels.at("chest"), "upper_body");
  // Named points replace the default: thigh → pelvis applies only where none are given.
  EXPECT_EQ(st.scenarios[0].point_labels.count("pelvis"), 0u);
  EXPECT_EQ(st.scenarios[1].points, (std::vector<std::string>{"pelvis"}));
  EXPECT_EQ(st.scenarios[1].point_labels.at("pelvis"), "thigh");
  fs::remove_all(dir);
}

// Every file in bad_configs/ starts with "# expect: <line> <text>": loading must fail with a
// message naming "<file>:<line>:" and containing <text> (the field, or the offending value).
TEST(Study, EveryBadConfigurationIsRejectedWithFileLineAndField) {
  const fs::path dir = BUSRIDE_BAD_CONFIG_DIR;
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const auto path = entry.path();
    const std::string text = busride::common::read_text_file(path);
    std::smatch m;
    const std::regex expect(R"(^# expect: (\d+) ?(.*)\n)");
    ASSERT_TRUE(std::regex_search(text, m, expect)) << path << " lacks an expect line";
    const std::string line = m[1];
    const std::string field = m[2];
    ++files;
    try {
      orch::load_study(path);
      ADD_FAILURE() << path.filename() << " was accepted";
    } catch (const busride::common::input_error& e) {
      const std::string what = e.what();
      const std::string where = path.string() + ":" + line + ":";
      EXPECT_NE(what.find(where), std::string::npos)
          << path.filename() << ": expected '" << where << "' in: " << what;
      EXPECT_NE(what.find(field), std::string::npos)
          << path.filename() << ": expected field '" << field << "' in: " << what;
    }
  }
  EXPECT_GE(files, 20);
}
