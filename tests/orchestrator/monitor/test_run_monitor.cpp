// `busride run --monitor` (issue 29) as a person sees it: the live page in headless Chromium
// (DevTools protocol) during a real-time run, its plotted step advancing, the final metrics it
// shows and /api/state's equal to metrics.csv; a client that stops reading changes neither the
// steps nor the latency counts of the run and is counted in dropped_frames; the server listens
// only on the address given (loopback with --secure); a port in use or an address not on this
// machine exits 2 naming it before anything is spawned.
#include <gtest/gtest.h>

#include <cmath>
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

// A busride started by the test and stopped by its pid (SIGTERM, then SIGKILL), also when an
// assertion fails.
struct running_busride {
  child ch;
  running_busride(const std::vector<std::string>& args, const fs::path& log)
      : ch(start(args, log)) {}
  ~running_busride() { stop(); }
  int stop() {
    if (ch.pid <= 0) return rc;
    ::kill(ch.pid, SIGTERM);
    rc = wait_for(ch, std::chrono::seconds(10));
    ch.pid = -1;
    return rc;
  }
  int wait(std::chrono::milliseconds timeout) {
    rc = wait_for(ch, timeout);
    ch.pid = -1;
    return rc;
  }
  // The monitor's port once the log names it (0 after `timeout`, or when the run exited).
  int port(std::chrono::milliseconds timeout = std::chrono::seconds(20)) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (const int p = monitor_port(slurp(ch.log)); p > 0) return p;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return 0;
  }
  int rc = -1;
};

json state_of(int port) {
  return json::parse(http_get("127.0.0.1", port, "/api/state").body);
}

// Polls /api/state until its status is `status` (or the deadline passes); the last state.
json wait_for_status(int port, const std::string& status,
                     std::chrono::milliseconds timeout = std::chrono::seconds(40)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  json s;
  while (std::chrono::steady_clock::now() < deadline) {
    s = state_of(port);
    if (s.value("status", "") == status) return s;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return s;
}

json summary_of(const fs::path& out) {
  return json::parse(slurp(out / "summary.json"));
}

using metric_key = std::tuple<std::string, std::string, std::string>;

// metrics.csv as (seat, point, metric) → value, values exact (%.17g).
std::map<metric_key, double> metrics_csv(const fs::path& p) {
  std::map<metric_key, double> out;
  std::istringstream in(slurp(p));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream s(line);
    for (std::string x; std::getline(s, x, ',');) f.push_back(x);
    if (f.size() >= 4) out[{f[0], f[1], f[2]}] = std::strtod(f[3].c_str(), nullptr);
  }
  return out;
}

std::map<metric_key, double> metrics_of(const json& list) {
  std::map<metric_key, double> out;
  for (const auto& m : list)
    out[{m.at("seat").get<std::string>(), m.at("point").get<std::string>(),
         m.at("metric").get<std::string>()}] = m.at("value").get<double>();
  return out;
}

int plotted_step(devtools_browser& b, const std::string& session) {
  // -1 until the page is there (the tab may still show about:blank).
  const auto v = b.evaluate(
      session, "(e => e ? Number(e.textContent) : -1)(document.getElementById('plotted-step'))");
  return v.is_number() ? v.get<int>() : -1;
}

TEST(RunMonitor, LivePagePlotsAdvancingStepsAndEndsWithTheMetricsOfMetricsCsv) {
  const auto chromium = find_chromium();
  BUSRIDE_SKIP_OR_FAIL_IF(chromium.empty() ? "chromium is not installed" : "");
  const auto dir = fresh_dir("monitor-live");
  // The browser first: its start-up is then outside the run's few seconds.
  devtools_browser browser(chromium, dir / "profile", dir / "chromium.log");
  running_busride run({"run", "--seats", "row3", "--duration-s", "8", "--realtime", "--monitor",
                       "0", "--monitor-linger-s", "60", "--out", (dir / "out").string()},
                      dir / "log.txt");
  const int port = run.port();
  ASSERT_GT(port, 0) << slurp(dir / "log.txt");
  const auto page = browser.open("http://127.0.0.1:" + std::to_string(port) + "/");

  // Two readings of the live DOM a second and a half apart, both while the run is running.
  int first = -1;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline && first <= 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    first = plotted_step(browser, page);
  }
  ASSERT_GT(first, 0) << slurp(dir / "log.txt");
  const auto status1 = browser.evaluate(page, "document.getElementById('status').textContent");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const int second = plotted_step(browser, page);
  const auto status2 = browser.evaluate(page, "document.getElementById('status').textContent");
  EXPECT_EQ(status1, "running");
  EXPECT_EQ(status2, "running");
  EXPECT_GT(second, first);
  // The charts hold the plotted points (Chart.js draws them: one chart per seat).
  EXPECT_GT(browser.evaluate(page, "Chart.getChart('chart-row3').data.datasets[0].data.length")
                .get<int>(),
            0);

  const auto done = wait_for_status(port, "complete");
  ASSERT_EQ(done.value("status", ""), "complete") << done.dump(1);
  EXPECT_EQ(done.at("step"), done.at("steps"));
  for (const char* k : {"p50_us", "p99_us", "max_us"}) EXPECT_GT(done.at("latency").at(k), 0.0);
  EXPECT_TRUE(done.contains("overruns"));
  const auto csv = metrics_csv(dir / "out" / "metrics.csv");
  ASSERT_FALSE(csv.empty());
  EXPECT_EQ(metrics_of(done.at("metrics")), csv);

  // The page shows the same final figures (data-value: the number as the page received it).
  json shown;
  const auto shown_by = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < shown_by) {
    shown = browser.evaluate(
        page,
        "JSON.stringify([...document.querySelectorAll('#final-metrics tr.final')].map(r => "
        "({seat: r.dataset.seat, point: r.dataset.point, metric: r.dataset.metric, value: "
        "Number(r.dataset.value)})))");
    if (shown.is_string() && json::parse(shown.get<std::string>()).size() == csv.size()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(shown.is_string());
  EXPECT_EQ(metrics_of(json::parse(shown.get<std::string>())), csv);
  EXPECT_EQ(browser.evaluate(page, "document.getElementById('status').textContent"), "complete");
}

// Same run twice, once with a client that connects to the event stream and never reads: the
// steps, the latency counts and the metrics are those of the run without a client, and the
// frames that client missed are counted.
TEST(RunMonitor, StalledClientDoesNotSlowTheRunAndItsFramesAreCountedAsDropped) {
  const auto dir = fresh_dir("monitor-stalled");
  const std::vector<std::string> args{"run", "--seats",    "row3",      "--duration-s",
                                      "3",   "--realtime", "--monitor", "0"};
  auto with = [&](const std::string& name, std::vector<std::string> extra) {
    auto a = args;
    a.insert(a.end(), extra.begin(), extra.end());
    a.insert(a.end(), {"--out", (dir / name).string()});
    return a;
  };
  {
    running_busride alone(with("alone", {}), dir / "alone.log");
    ASSERT_EQ(alone.wait(std::chrono::seconds(60)), 0) << slurp(dir / "alone.log");
  }
  running_busride run(with("stalled", {"--monitor-linger-s", "60"}), dir / "stalled.log");
  const int port = run.port();
  ASSERT_GT(port, 0) << slurp(dir / "stalled.log");
  stalled_client stuck("127.0.0.1", port);
  const auto done = wait_for_status(port, "complete");
  ASSERT_EQ(done.value("status", ""), "complete") << slurp(dir / "stalled.log");
  EXPECT_GT(done.at("dropped_frames").get<std::uint64_t>(), 0u) << done.dump(1);
  EXPECT_GT(done.at("frames").get<std::uint64_t>(), 10u);

  const auto a = summary_of(dir / "alone"), b = summary_of(dir / "stalled");
  // summary.json prints 64-bit counts as strings (protobuf's JSON).
  auto count = [](const json& j) { return std::stoull(j.get<std::string>()); };
  EXPECT_EQ(count(a.at("steps")), count(b.at("steps")));
  EXPECT_EQ(count(a.at("steps_granted")), count(b.at("steps_granted")));
  EXPECT_EQ(count(a.at("step_latency").at("count")), count(b.at("step_latency").at("count")));
  EXPECT_EQ(slurp(dir / "alone" / "metrics.csv"), slurp(dir / "stalled" / "metrics.csv"));
  EXPECT_EQ(done.at("latency").at("count").get<std::uint64_t>(),
            count(b.at("step_latency").at("count")));
}

// A live floor sensor fed over UDP by the emulator: its lines and input age show while the run
// goes (the sensor's progress reports), and at the end its figures are summary.json's.
TEST(RunMonitor, LiveSensorFiguresShowWhileTheRunGoes) {
  const auto dir = fresh_dir("monitor-sensor");
  {
    std::ofstream rec(dir / "floor.csv");
    rec << "time_s,row3.floor.acc_z\n";
    char line[64];
    for (int ms = 0; ms <= 4000; ++ms) {
      std::snprintf(line, sizeof line, "%d.%03d,%.9f\n", ms / 1000, ms % 1000,
                    0.8 * std::sin(2 * M_PI * 4 * ms / 1000.0));
      rec << line;
    }
    ASSERT_TRUE(rec.good());
  }
  // A UDP port the kernel says is free now (not one of a fixed range DDS may use too).
  int udp_port = 0;
  {
    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    ::inet_pton(AF_INET, "127.0.0.1", &sa.sin_addr);
    socklen_t len = sizeof sa;
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa), 0);
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&sa), &len);
    udp_port = ntohs(sa.sin_port);
    ::close(fd);
  }
  const std::string udp = "127.0.0.1:" + std::to_string(udp_port);
  running_busride run(
      {"run", "--seats", "row3", "--duration-s", "4", "--sensor", "floor:row3=udp:" + udp,
       "--realtime", "--monitor", "0", "--monitor-linger-s", "60", "--out", (dir / "out").string()},
      dir / "log.txt");
  const int port = run.port();
  ASSERT_GT(port, 0) << slurp(dir / "log.txt");
  for (auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
       slurp(dir / "log.txt").find("waiting for the header") == std::string::npos &&
       std::chrono::steady_clock::now() < until;)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  running_busride emulator(
      {"emulate-device", "--from", (dir / "floor.csv").string(), "--to", "udp:" + udp},
      dir / "emulator.log");
  json live;
  for (auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
       std::chrono::steady_clock::now() < until;
       std::this_thread::sleep_for(std::chrono::milliseconds(50))) {
    live = state_of(port);
    if (live.value("status", "") == "running" && !live.at("sensors").empty() &&
        live.at("sensors").at(0).at("lines").get<std::uint64_t>() > 0)
      break;
  }
  ASSERT_EQ(live.value("status", ""), "running") << live.dump(1);
  ASSERT_FALSE(live.at("sensors").empty()) << live.dump(1);
  const auto& sensor = live.at("sensors").at(0);
  EXPECT_EQ(sensor.at("component"), "sensor-floor-row3");
  EXPECT_GT(sensor.at("lines").get<std::uint64_t>(), 0u);
  EXPECT_LT(sensor.at("lines").get<std::uint64_t>(), 4001u);  // the run is not over
  EXPECT_EQ(sensor.at("garbled"), 0);

  const auto done = wait_for_status(port, "complete");
  ASSERT_EQ(done.value("status", ""), "complete") << slurp(dir / "log.txt");
  const auto summary = summary_of(dir / "out");
  ASSERT_EQ(summary.at("sensors").size(), 1u);
  EXPECT_EQ(done.at("sensors").at(0).at("lines").get<std::uint64_t>(),
            std::stoull(summary.at("sensors").at(0).at("lines_received").get<std::string>()));
  EXPECT_EQ(done.at("sensors").at(0).at("input_age_p99_us").get<double>(),
            summary.at("sensors").at(0).at("input_age").at("p99_us").get<double>());
  EXPECT_EQ(emulator.wait(std::chrono::seconds(30)), 0) << slurp(dir / "emulator.log");
}

// The listening sockets of the busride process, read from /proc: only ADDRESS:PORT.
void expect_listens_only_on(pid_t pid, const std::string& address, int port) {
  const auto listening = listening_addresses(pid);
  ASSERT_FALSE(listening.empty());
  for (const auto& l : listening) EXPECT_EQ(l, address + ":" + std::to_string(port));
}

TEST(RunMonitor, ListensOnlyOnTheAddressGiven) {
  const auto dir = fresh_dir("monitor-bind");
  running_busride run({"run", "--seats", "row3", "--duration-s", "1", "--monitor", "127.0.0.2:0",
                       "--monitor-linger-s", "60", "--out", (dir / "out").string()},
                      dir / "log.txt");
  const int port = run.port();
  ASSERT_GT(port, 0) << slurp(dir / "log.txt");
  expect_listens_only_on(run.ch.pid, "127.0.0.2", port);
  const auto s = json::parse(http_get("127.0.0.2", port, "/api/state").body);
  EXPECT_TRUE(s.contains("status"));
}

TEST(RunMonitor, WithSecureListensOnLoopbackOnly) {
  const auto dir = fresh_dir("monitor-secure");
  running_busride run({"run", "--seats", "row3", "--duration-s", "1", "--secure", "--monitor", "0",
                       "--monitor-linger-s", "60", "--out", (dir / "out").string()},
                      dir / "log.txt");
  const int port = run.port();
  ASSERT_GT(port, 0) << slurp(dir / "log.txt");
  expect_listens_only_on(run.ch.pid, "127.0.0.1", port);
  const auto done = wait_for_status(port, "complete");
  EXPECT_EQ(done.value("status", ""), "complete") << slurp(dir / "log.txt");
  expect_listens_only_on(run.ch.pid, "127.0.0.1", port);
}

// A listening socket of the test's own holds a port.
struct held_port {
  int fd = -1, port = 0;
  held_port() {
    fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    ::inet_pton(AF_INET, "127.0.0.1", &sa.sin_addr);
    if (::bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0 || ::listen(fd, 1) != 0)
      throw std::runtime_error("cannot hold a port");
    socklen_t len = sizeof sa;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&sa), &len);
    port = ntohs(sa.sin_port);
  }
  ~held_port() { ::close(fd); }
};

TEST(RunMonitor, PortInUseOrAddressNotHereExitsTwoNamingItBeforeSpawning) {
  const auto dir = fresh_dir("monitor-bad");
  held_port held;
  const std::string taken = "127.0.0.1:" + std::to_string(held.port);
  for (const std::string& where : {taken, std::string("192.0.2.1:8080")}) {
    std::string log;
    const std::string id = "monitor-bad-" + std::to_string(::getpid());
    EXPECT_EQ(run({"run", "--seats", "row3", "--duration-s", "1", "--run-id", id, "--monitor",
                   where, "--out", (dir / "out").string()},
                  dir, log),
              2)
        << log;
    EXPECT_NE(log.find("--monitor " + where), std::string::npos) << log;
    EXPECT_EQ(log.find("components ready"), std::string::npos) << log;
    EXPECT_TRUE(processes_with("--run " + id).empty());
  }
  std::string log;
  EXPECT_EQ(
      run({"run", "--seats", "row3", "--monitor", "localhost:80", "--out", (dir / "out").string()},
          dir, log),
      2)
      << log;
  EXPECT_NE(log.find("--monitor localhost:80"), std::string::npos) << log;
}

}  // namespace
