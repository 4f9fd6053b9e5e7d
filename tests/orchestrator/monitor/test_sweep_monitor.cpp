// `busride sweep --monitor` (issue 29) in headless Chromium (DevTools protocol): the scenarios
// done advance between two readings of the live page, and at the end /api/state's results are
// the rows of results.csv, the page's comfort table holds every a_w row, each worker's count adds
// up, and each finished scenario's link opens a page with its plots and metrics.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <thread>

#include "chromium.hpp"
#include "monitor_test_util.hpp"
#include "skip_or_fail.hpp"
#include "test_run_helpers.hpp"

namespace fs = std::filesystem;
using namespace busride::test;
using json = nlohmann::json;

namespace {

// 3 roads × 4 speeds, 30 s each: long enough in process to look at the page while it runs.
const char* study_text = R"(name: "monitor-test"
description: "small study for the sweep monitor test"
sweeps {
  name: "grid"
  roads { name: "hump" preset: "sine-bump" }
  roads { name: "rough" preset: "iso-c" }
  roads { name: "pulse" preset: "pulse-bump" }
  speeds_kmh: [20, 40, 60, 80]
  seats: ["front_passenger", "row3"]
  points: ["seat", "head"]
  duration_s: 30
}
)";

std::string text_of(devtools_browser& b, const std::string& session, const std::string& id) {
  const auto v =
      b.evaluate(session, "(e => e ? e.textContent : '')(document.getElementById('" + id + "'))");
  return v.is_string() ? v.get<std::string>() : "";
}

int number_of(devtools_browser& b, const std::string& session, const std::string& id) {
  const auto t = text_of(b, session, id);
  return t.empty() ? -1 : std::atoi(t.c_str());
}

// results.csv as rows of JSON objects with its columns and numbers.
json results_csv(const fs::path& p) {
  json rows = json::array();
  std::istringstream in(slurp(p));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  {
    std::stringstream h(line);
    for (std::string f; std::getline(h, f, ',');) head.push_back(f);
  }
  while (std::getline(in, line)) {
    std::stringstream s(line);
    json row;
    std::size_t i = 0;
    for (std::string f; std::getline(s, f, ','); ++i) {
      if (head[i] == "value" || head[i] == "speed_kmh")
        row[head[i]] = std::strtod(f.c_str(), nullptr);
      else
        row[head[i]] = f;
    }
    rows.push_back(row);
  }
  return rows;
}

TEST(SweepMonitor, LivePageFillsInAndEndsWithTheRowsOfResultsCsv) {
  const auto chromium = find_chromium();
  BUSRIDE_SKIP_OR_FAIL_IF(chromium.empty() ? "chromium is not installed" : "");
  const auto dir = fresh_dir("sweep-monitor");
  {
    std::ofstream study(dir / "study.textproto");
    study << study_text;
    ASSERT_TRUE(study.good());
  }
  // The browser first: its start-up is then outside the sweep's few seconds.
  devtools_browser browser(chromium, dir / "profile", dir / "chromium.log");
  child ch = start({"sweep", (dir / "study.textproto").string(), "--executor", "in-process",
                    "--workers", "1", "--timeseries", "--no-report", "--progress", "none",
                    "--monitor", "0", "--monitor-linger-s", "60", "--out", (dir / "out").string()},
                   dir / "log.txt");
  struct stop_child {
    child& c;
    ~stop_child() {
      ::kill(c.pid, SIGTERM);
      wait_for(c, std::chrono::seconds(10));
    }
  } stopper{ch};
  int port = 0;
  for (auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
       port == 0 && std::chrono::steady_clock::now() < until;
       std::this_thread::sleep_for(std::chrono::milliseconds(50)))
    port = monitor_port(slurp(dir / "log.txt"));
  ASSERT_GT(port, 0) << slurp(dir / "log.txt");

  const auto page = browser.open("http://127.0.0.1:" + std::to_string(port) + "/");
  int first = -1;
  auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < until &&
         (first < 1 || text_of(browser, page, "status") != "running")) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    first = number_of(browser, page, "scenarios-done");
  }
  ASSERT_GE(first, 1);
  ASSERT_EQ(text_of(browser, page, "status"), "running");
  EXPECT_EQ(number_of(browser, page, "scenarios-total"), 12);
  int second = first;
  until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < until && second == first) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    second = number_of(browser, page, "scenarios-done");
  }
  EXPECT_GT(second, first);
  EXPECT_GT(text_of(browser, page, "eta").size(), 1u);  // an ETA once scenarios have finished

  json done;
  until = std::chrono::steady_clock::now() + std::chrono::seconds(40);
  while (std::chrono::steady_clock::now() < until) {
    done = json::parse(http_get("127.0.0.1", port, "/api/state").body);
    if (done.value("status", "") == "complete") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_EQ(done.value("status", ""), "complete") << slurp(dir / "log.txt");
  EXPECT_EQ(done.at("scenarios_total"), 12);
  EXPECT_EQ(done.at("scenarios_done"), 12);
  EXPECT_EQ(done.at("scenarios_failed"), 0);
  const auto csv = results_csv(dir / "out" / "results.csv");
  ASSERT_GT(csv.size(), 12u);
  json shown = json::array();
  for (const auto& r : done.at("results")) {
    json row;
    for (const char* k : {"scenario", "sweep", "road", "speed_kmh", "vehicle", "occupant", "seat",
                          "point", "metric", "value", "unit"})
      row[k] = r.at(k);
    shown.push_back(row);
  }
  EXPECT_EQ(shown, csv);

  // The page at the end: every a_w row in the comfort table, the worker's 12, a link each.
  std::size_t a_w_rows = 0;
  for (const auto& r : csv) a_w_rows += r.at("metric") == "a_w";
  until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < until && text_of(browser, page, "status") != "complete")
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(browser.evaluate(page, "document.querySelectorAll('#comfort tr.result').length"),
            a_w_rows);
  EXPECT_EQ(browser.evaluate(page,
                             "document.querySelector('#workers tr[data-worker=\"0\"] "
                             "td:nth-child(2)').textContent"),
            "12");
  EXPECT_EQ(browser.evaluate(page, "Chart.getChart('map-chart').data.datasets[0].data.length"),
            2);  // front_passenger and row3 on the comfort map
  const auto links = browser.evaluate(
      page, "[...document.querySelectorAll('a.scenario-link')].map(a => a.getAttribute('href'))");
  ASSERT_EQ(links.size(), 12u);

  const std::string first_link = links.at(0).get<std::string>();
  const std::string id = first_link.substr(first_link.find('=') + 1);
  const auto scenario = browser.open("http://127.0.0.1:" + std::to_string(port) + first_link);
  const auto metric_lines = read_numeric_csv(dir / "out" / "scenarios" / id / "metrics.csv").rows;
  json rows, charts;
  until = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while (std::chrono::steady_clock::now() < until) {
    rows = browser.evaluate(scenario,
                            "document.querySelectorAll('#scenario-metrics tbody tr').length");
    charts = browser.evaluate(scenario, "document.querySelectorAll('#charts canvas').length");
    if (rows == metric_lines.size() && charts.is_number() && charts.get<int>() > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_EQ(rows, metric_lines.size());
  EXPECT_EQ(charts, 2);  // a chart per seat of the scenario's time series
}

}  // namespace
