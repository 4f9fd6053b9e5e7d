// report.html: every plot gnuplot was asked for exists as a PNG and is referenced, and the page
// loads in headless Chromium with every image decoded.
#include <gtest/gtest.h>

#include <regex>
#include <set>

#include "busride/farm/sweep.hpp"
#include "chromium.hpp"
#include "skip_or_fail.hpp"
#include "test_util.hpp"

namespace orch = busride::orchestration;
namespace fs = std::filesystem;
using busride::test::read_file;

namespace {

// Two roads at 40 km/h (time series kept) and one seat-map sweep of every seat.
const char* report_study = R"(name: "report-test"
description: "small study for the report test"
sweeps {
  name: "grid"
  roads { name: "hump" preset: "sine-bump" }
  roads { name: "rough" preset: "iso-c" }
  speeds_kmh: [40, 60]
  seats: ["front_passenger", "row3"]
  points: ["head", "chest", "thigh"]
  duration_s: 3
  timeseries_speed_kmh: 40
}
sweeps {
  name: "map"
  roads { name: "rough" preset: "iso-c" }
  speeds_kmh: [40]
  seats: ["all"]
  points: ["seat", "head"]
  duration_s: 3
  seat_map: true
}
)";

bool is_png(const fs::path& p) {
  const auto bytes = read_file(p);
  return bytes.size() > 100 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

}  // namespace

class Report : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new busride::test::temp_dir("report");
    busride::test::write_file(dir_->path / "study.textproto", report_study);
    const auto st = orch::load_study(dir_->path / "study.textproto");
    auto exec = orch::make_in_process_executor();
    orch::sweep_options o;
    o.out = dir_->path / "out";
    o.workers = 2;
    outcome_ = new orch::sweep_outcome(orch::run_sweep(st, *exec, o));
  }
  static void TearDownTestSuite() {
    delete outcome_;
    delete dir_;
  }
  static busride::test::temp_dir* dir_;
  static orch::sweep_outcome* outcome_;
};
busride::test::temp_dir* Report::dir_ = nullptr;
orch::sweep_outcome* Report::outcome_ = nullptr;

TEST_F(Report, EveryPlotIsAPngReferencedFromTheHtml) {
  ASSERT_EQ(outcome_->ran, 5u);
  const fs::path out = dir_->path / "out";
  const auto html = read_file(out / "report.html");
  ASSERT_FALSE(html.empty());
  std::set<std::string> images;
  const std::regex img("<img src=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), img); it != std::sregex_iterator();
       ++it)
    images.insert((*it)[1]);
  // Time history + PSD for each of the three 40 km/h scenarios, one frequency response, the
  // occupant's seat-to-head transmissibility beside it, one map in three layers (a_w, SEAT, the
  // ISO 2631-5 spinal dose).
  EXPECT_EQ(images.size(), 3u * 2 + 1 + 1 + 3);
  for (const auto& src : images) EXPECT_TRUE(is_png(out / src)) << src;
  for (const char* expected :
       {"plots/grid.hump.40kmh.time.png", "plots/grid.rough.40kmh.psd.png",
        "plots/frf.county29.png", "plots/stht.source-4dof.png", "plots/map.map.rough.40kmh.png"})
    EXPECT_TRUE(images.count(expected)) << expected;
  // Comfort table: every scenario, seat and point with its ISO band.
  EXPECT_NE(html.find("pelvis (thigh)"), std::string::npos);
  EXPECT_NE(html.find("uncomfortable"), std::string::npos);
  EXPECT_NE(html.find("row8_5"), std::string::npos);  // the map's table lists the back bench
}

TEST_F(Report, OpensInHeadlessChromiumWithEveryImageLoaded) {
  const auto chromium = busride::test::find_chromium();
  BUSRIDE_SKIP_OR_FAIL_IF(chromium.empty() ? "chromium is not installed" : "");
  const fs::path out = dir_->path / "out";
  busride::test::temp_dir profile("chromium-profile");
  std::string dom;
  auto argv = busride::test::chromium_switches(profile.path);
  argv.insert(argv.begin(), chromium.string());
  argv.insert(argv.end(), {"--virtual-time-budget=10000", "--dump-dom",
                           "file://" + (out / "report.html").string()});
  const int rc = busride::test::run_process(argv, dom);
  ASSERT_EQ(rc, 0) << dom;
  // The page's own script counts complete images with naturalWidth > 0 on load.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(dom, m, std::regex(R"(images loaded: (\d+) of (\d+))")))
      << dom.substr(0, 2000);
  EXPECT_EQ(m[1], m[2]);
  EXPECT_EQ(std::stoi(m[2]), 11);
}
