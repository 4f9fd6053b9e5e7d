// Live sensors in a distributed run (issue 10): the emulator plays a recording into a pty pair
// (socat) or a UDP socket on loopback, `busride run --sensor ... --realtime` reads it in real
// time, and the metrics are compared with the offline replay of the same file. Faults end as
// specified, with the named message, and keep what was already written.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <optional>

#include "busride/evaluator/evaluator_stage.hpp"
#include "busride/sensors/sample_stream.hpp"
#include "test_run_helpers.hpp"

namespace fs = std::filesystem;
using namespace busride::test;

namespace {

// A floor acceleration at `rate_hz` (1 kHz by default): 0.8 m/s² at 4 Hz plus 0.3 m/s² at
// 11 Hz, times exact to 1 ms.
void write_recording(const fs::path& path, double seconds, bool with_time, int rate_hz = 1000) {
  std::ofstream out(path);
  out << (with_time ? "time_s,row3.floor.acc_z\n" : "row3.floor.acc_z\n");
  const int n = static_cast<int>(seconds * rate_hz + 0.5);
  const int ms_per_sample = 1000 / rate_hz;
  char line[96];
  for (int i = 0; i <= n; ++i) {
    const int ms = i * ms_per_sample;
    const double t = ms / 1000.0;
    const double a = 0.8 * std::sin(2 * M_PI * 4 * t) + 0.3 * std::sin(2 * M_PI * 11 * t + 0.4);
    if (with_time)
      std::snprintf(line, sizeof line, "%d.%03d,%.9f\n", ms / 1000, ms % 1000, a);
    else
      std::snprintf(line, sizeof line, "%.9f\n", a);
    out << line;
  }
}

// A linked pair of pseudo-terminals (socat), raw and without echo: the emulator writes one end,
// the sensor reads the other. Stopped by its pid.
struct pty_link {
  pid_t pid = -1;
  fs::path a, b;
  explicit pty_link(const fs::path& dir) : a(dir / "pty-emulator"), b(dir / "pty-sensor") {
    pid = ::fork();
    if (pid == 0) {
      const std::string left = "pty,raw,echo=0,link=" + a.string();
      const std::string right = "pty,raw,echo=0,link=" + b.string();
      ::execlp("socat", "socat", left.c_str(), right.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    for (int i = 0; i < 200 && !(fs::exists(a) && fs::exists(b)); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ~pty_link() { stop(); }
  void stop() {
    if (pid <= 0) return;
    ::kill(pid, SIGTERM);
    int status = 0;
    ::waitpid(pid, &status, 0);
    pid = -1;
  }
};

// Waits until `text` shows up in the log (the sensor is listening), at most `timeout`.
bool wait_for_log(const fs::path& log, const std::string& text,
                  std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (slurp(log).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

// The busride run of the test plus the emulator feeding it, started once the sensor listens;
// both are waited for (killed on a timeout) before the test looks at the results.
// `after_emulator` runs once the emulator is done (e.g. to pull the cable).
struct live_run {
  int run_rc = -1, emulator_rc = -1;
  std::string log, emulator_log;

  live_run(const fs::path& dir, const std::vector<std::string>& run_args,
           const std::vector<std::string>& emulator_args,
           const std::function<void()>& after_emulator = {}) {
    // A log of its own per run: a reused file could show the last run's lines.
    static int runs = 0;
    const std::string tag = std::to_string(++runs);
    const auto run = start(run_args, dir / ("run-" + tag + ".log"));
    std::optional<child> emu;
    if (!emulator_args.empty() && wait_for_log(run.log, "waiting for the header"))
      emu = start(emulator_args, dir / ("emulator-" + tag + ".log"));
    if (emu) emulator_rc = wait_for(*emu, std::chrono::seconds(60));
    if (after_emulator) after_emulator();
    run_rc = wait_for(run, std::chrono::seconds(90));
    log = slurp(run.log);
    if (emu) emulator_log = slurp(emu->log);
  }
};

std::vector<std::string> scenario(double seconds) {
  return {"run", "--seats", "row3", "--duration-s", std::to_string(seconds)};
}

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// metrics.csv without the seat surface's rows (point seat: seat_*, travel_*, shock_*).
std::string without_seat_surface(const std::string& csv) {
  std::stringstream in(csv);
  std::string out, line;
  while (std::getline(in, line)) {
    std::stringstream f(line);
    std::string seat, point, metric;
    std::getline(f, seat, ','), std::getline(f, point, ','), std::getline(f, metric, ',');
    if (point == "seat" && (metric.rfind("seat_", 0) == 0 || metric.rfind("travel_", 0) == 0 ||
                            metric.rfind("shock_", 0) == 0))
      continue;
    out += line + "\n";
  }
  return out;
}

// metrics.csv as (seat.point.metric → value).
std::map<std::string, double> metrics(const fs::path& path) {
  std::map<std::string, double> out;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::string seat, point, name, value;
    std::getline(s, seat, ','), std::getline(s, point, ','), std::getline(s, name, ',');
    std::getline(s, value, ',');
    out[seat + "." + point + "." + name] = std::stod(value);
  }
  return out;
}

fs::path offline_replay(const fs::path& dir, const fs::path& rec, double seconds) {
  std::string log;
  const auto out = dir / "offline";
  EXPECT_EQ(run(with(scenario(seconds), {"--floor-from-csv", rec.string(), "--floor-seat", "row3",
                                         "--out", out.string()}),
                dir, log),
            0)
      << log;
  return out;
}

int udp_port(int offset) {
  return 41000 + static_cast<int>(::getpid() % 2000) * 4 + offset;
}

}  // namespace

TEST(LiveSensors, RealTimeThroughAPtyEqualsTheOfflineReplay) {
  const auto dir = fresh_dir("pty");
  const auto rec = dir / "floor.csv";
  write_recording(rec, 10, true);
  const auto offline = offline_replay(dir, rec, 10);
  pty_link pty(dir);
  ASSERT_TRUE(fs::exists(pty.b)) << "socat made no pty pair";
  const live_run r(
      dir,
      with(scenario(10), {"--sensor", "floor:row3=serial:" + pty.b.string() + "@921600",
                          "--realtime", "--out", (dir / "live").string()}),
      {"emulate-device", "--from", rec.string(), "--to", "serial:" + pty.a.string() + "@921600"});
  ASSERT_EQ(r.run_rc, 0) << r.log;
  EXPECT_EQ(r.emulator_rc, 0) << r.emulator_log;
  EXPECT_EQ(slurp(dir / "live" / "metrics.csv"), slurp(offline / "metrics.csv"));
  const auto summary = slurp(dir / "live" / "summary.json");
  EXPECT_NE(summary.find("\"status\": \"complete\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"realtime_factor\": 1"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"lines_received\": \"10001\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"lines_garbled\": \"0\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"device_time\": true"), std::string::npos) << summary;
  // Every component's own step work, with one sample per step.
  for (const std::string c : {"road", "vehicle", "occupant", "evaluator", "sensor-floor-row3"})
    EXPECT_NE(summary.find("\"component\": \"" + c + "\",\n   \"kind\""), std::string::npos)
        << c << summary;
  EXPECT_NE(summary.find("\"count\": \"10001\""), std::string::npos) << summary;
}

TEST(LiveSensors, RealTimeThroughUdpEqualsTheOfflineReplay) {
  const auto dir = fresh_dir("udp");
  const auto rec = dir / "floor.csv";
  write_recording(rec, 10, true);
  const auto offline = offline_replay(dir, rec, 10);
  const std::string address = "127.0.0.1:" + std::to_string(udp_port(0));
  const live_run r(dir,
                   with(scenario(10), {"--sensor", "floor:row3=udp:" + address, "--realtime",
                                       "--dds", "cyclone", "--out", (dir / "live").string()}),
                   {"emulate-device", "--from", rec.string(), "--to", "udp:" + address});
  ASSERT_EQ(r.run_rc, 0) << r.log;
  EXPECT_EQ(r.emulator_rc, 0) << r.emulator_log;
  EXPECT_EQ(slurp(dir / "live" / "metrics.csv"), slurp(offline / "metrics.csv"));
  const auto summary = slurp(dir / "live" / "summary.json");
  EXPECT_NE(summary.find("\"lines_received\": \"10001\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"datagrams\": \"10002\""), std::string::npos) << summary;
}

// Without a time column the samples carry their arrival time: the run's grid then falls between
// them by the delivery jitter, so the figures agree within a tolerance, not exactly.
TEST(LiveSensors, ArrivalTimeAgreesWithTheOfflineReplayWithinOnePercent) {
  const auto dir = fresh_dir("arrival");
  const auto rec = dir / "floor.csv", untimed = dir / "untimed.csv";
  write_recording(rec, 5, true);
  write_recording(untimed, 5.2, false);  // a little longer: the arrival grid may run slow
  const auto offline = offline_replay(dir, rec, 5);
  const std::string address = "127.0.0.1:" + std::to_string(udp_port(1));
  const live_run r(dir,
                   with(scenario(5), {"--sensor", "floor:row3=udp:" + address, "--realtime",
                                      "--out", (dir / "live").string()}),
                   {"emulate-device", "--from", untimed.string(), "--to", "udp:" + address,
                    "--rate-hz", "1000"});
  ASSERT_EQ(r.run_rc, 0) << r.log;
  const auto live = metrics(dir / "live" / "metrics.csv"), want = metrics(offline / "metrics.csv");
  ASSERT_EQ(live.size(), want.size());
  for (const auto& [name, value] : want)
    if (name.ends_with(".a_w")) {
      EXPECT_NEAR(live.at(name), value, 0.01 * std::abs(value)) << name;
    }
  EXPECT_NE(slurp(dir / "live" / "summary.json").find("\"device_time\": false"), std::string::npos);
}

TEST(LiveSensors, GarbledLinesAreCountedUnderSoftAndMaxGarbledFailsTheRun) {
  const auto dir = fresh_dir("garbled");
  const auto rec = dir / "floor.csv";
  write_recording(rec, 2, true);
  {
    pty_link pty(dir);
    const live_run r(dir,
                     with(scenario(2), {"--sensor", "floor:row3=serial:" + pty.b.string(),
                                        "--realtime", "--out", (dir / "soft").string()}),
                     {"emulate-device", "--from", rec.string(), "--to", "serial:" + pty.a.string(),
                      "--garble-every", "400"});
    ASSERT_EQ(r.run_rc, 0) << r.log;
    const auto summary = slurp(dir / "soft" / "summary.json");
    EXPECT_NE(summary.find("\"lines_garbled\": \"5\""), std::string::npos) << summary;
    // Data line 400 is line 401 of the stream (the header is line 1).
    EXPECT_NE(r.log.find("line 401 garbled"), std::string::npos) << r.log;
  }
  const std::string address = "127.0.0.1:" + std::to_string(udp_port(2));
  const live_run r(dir,
                   with(scenario(2), {"--sensor", "floor:row3=udp:" + address, "--max-garbled", "2",
                                      "--timeseries", "--out", (dir / "hard").string()}),
                   {"emulate-device", "--from", rec.string(), "--to", "udp:" + address,
                    "--garble-every", "400"});
  EXPECT_NE(r.run_rc, 0);
  EXPECT_NE(r.log.find("3 garbled lines from udp:" + address + ", more than --max-garbled 2"),
            std::string::npos)
      << r.log;
  EXPECT_NE(r.log.find("sensor-floor-row3 at step"), std::string::npos) << r.log;
  const auto summary = slurp(dir / "hard" / "summary.json");
  EXPECT_NE(summary.find("\"status\": \"failed\""), std::string::npos) << summary;
  // The rows streamed before the failure are kept: how many depends on how far the chain was
  // behind the device when its third garbled line (data line 1200) arrived, which is load, so
  // the test asserts that rows are kept, in order from step 0, and none beyond that line.
  const auto partial = read_numeric_csv(dir / "hard" / "timeseries.csv.partial");
  ASSERT_GT(partial.rows.size(), 0u);
  EXPECT_LE(partial.rows.size(), 1200u);
  for (std::size_t r = 0; r < partial.rows.size(); ++r)
    ASSERT_NEAR(partial.rows[r][0], 0.001 * static_cast<double>(r), 1e-9) << "row " << r;
}

TEST(LiveSensors, AnUnpluggedPtyStopsTheRunNamingTheSensorAndKeepsTheRows) {
  const auto dir = fresh_dir("unplugged");
  const auto rec = dir / "floor.csv";
  write_recording(rec, 5, true);
  pty_link pty(dir);
  const live_run r(
      dir,
      with(scenario(5), {"--sensor", "floor:row3=serial:" + pty.b.string(), "--realtime",
                         "--timeseries", "--out", (dir / "live").string()}),
      {"emulate-device", "--from", rec.string(), "--to", "serial:" + pty.a.string(), "--stop-after",
       "1500"},
      [&] { pty.stop(); });  // the cable is pulled: the sensor's pty hangs up
  EXPECT_NE(r.run_rc, 0);
  EXPECT_NE(r.log.find("sensor-floor-row3 at step"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("hung up"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("before the run's end"), std::string::npos) << r.log;
  const auto summary = slurp(dir / "live" / "summary.json");
  EXPECT_NE(summary.find("\"status\": \"failed\""), std::string::npos) << summary;
  EXPECT_GE(read_numeric_csv(dir / "live" / "timeseries.csv.partial").rows.size(), 1000u);
}

TEST(LiveSensors, ASilentUdpSourceEndsTheRunAfterTheInputTimeout) {
  const auto dir = fresh_dir("silent");
  const auto rec = dir / "floor.csv";
  write_recording(rec, 3, true);
  const std::string address = "127.0.0.1:" + std::to_string(udp_port(3));
  const live_run r(
      dir,
      with(scenario(3), {"--sensor", "floor:row3=udp:" + address, "--realtime", "--input-timeout-s",
                         "1", "--out", (dir / "live").string()}),
      {"emulate-device", "--from", rec.string(), "--to", "udp:" + address, "--stop-after", "800"});
  EXPECT_NE(r.run_rc, 0);
  EXPECT_NE(r.log.find("udp:" + address + " was silent for 1 s (--input-timeout-s)"),
            std::string::npos)
      << r.log;
  EXPECT_NE(r.log.find("sensor-floor-row3 at step 80"), std::string::npos) << r.log;
  // No sample at all: the run does not start.
  const live_run none(
      dir,
      with(scenario(3), {"--sensor", "floor:row3=udp:" + address, "--input-timeout-s", "1", "--out",
                         (dir / "none").string()}),
      {});
  EXPECT_NE(none.run_rc, 0);
  EXPECT_NE(none.log.find("no sample from udp:" + address + " within 1 s"), std::string::npos)
      << none.log;
}

TEST(LiveSensors, LateInputFailStopsAtTheFirstMissingSample) {
  const auto dir = fresh_dir("late");
  const auto rec = dir / "floor.csv";
  write_recording(rec, 3, true);
  const std::string address = "127.0.0.1:" + std::to_string(udp_port(3));
  const live_run r(
      dir,
      with(scenario(3),
           {"--sensor", "floor:row3=udp:" + address, "--realtime", "--late-input", "fail",
            "--deadline-tolerance-ms", "50", "--out", (dir / "live").string()}),
      {"emulate-device", "--from", rec.string(), "--to", "udp:" + address, "--stop-after", "1000"});
  EXPECT_NE(r.run_rc, 0);
  EXPECT_NE(r.log.find("by the step's deadline (--late-input fail)"), std::string::npos) << r.log;
}

// 50 times real time gives 20 µs per step, far below one DDS round trip: the first step misses
// its deadline, and a hard deadline ends the run there.
TEST(LiveSensors, AHardDeadlineOverrunEndsTheRunWithANamedError) {
  const auto dir = fresh_dir("hard");
  std::string log;
  const int rc =
      run(with(scenario(2), {"--realtime", "50", "--deadline", "hard", "--deadline-tolerance-ms",
                             "0", "--out", (dir / "live").string()}),
          dir, log);
  EXPECT_NE(rc, 0);
  EXPECT_NE(log.find("after its deadline (--deadline hard, tolerance 0.000 ms)"), std::string::npos)
      << log;
  const auto summary = slurp(dir / "live" / "summary.json");
  EXPECT_NE(summary.find("\"status\": \"failed\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"overruns\": \"1\""), std::string::npos) << summary;
}

// A body sensor replaying the occupant model's own output is rated by the same evaluator: the
// model's metrics and time series come back exactly.
TEST(LiveSensors, ABodySensorReplayingTheModelGivesTheModelsMetrics) {
  const auto dir = fresh_dir("body");
  std::string log;
  ASSERT_EQ(run(with(scenario(2), {"--timeseries", "--out", (dir / "model").string()}), dir, log),
            0)
      << log;
  ASSERT_EQ(run(with(scenario(2),
                     {"--sensor", "body:row3=file:" + (dir / "model" / "timeseries.csv").string(),
                      "--timeseries", "--out", (dir / "sensor").string()}),
                dir, log),
            0)
      << log;
  // The body figures come back exactly. The model's run also rated row3's floor, which the
  // occupant passes on with its body responses: a body sensor in its place does not.
  // Nor its seat surface (SEAT, travel, ISO 2631-5), which needs that floor.
  const auto model_metrics = without_seat_surface(slurp(dir / "model" / "metrics.csv"));
  const auto floor_rows = model_metrics.find("row3,floor,a_wx,");
  ASSERT_NE(floor_rows, std::string::npos) << model_metrics;
  EXPECT_EQ(slurp(dir / "sensor" / "metrics.csv"), model_metrics.substr(0, floor_rows));
  EXPECT_EQ(slurp(dir / "sensor" / "timeseries.csv"), slurp(dir / "model" / "timeseries.csv"));
}

TEST(LiveSensors, BadSensorOptionsAreNamed) {
  const auto dir = fresh_dir("bad");
  std::string log;
  EXPECT_EQ(
      run(with(scenario(1), {"--sensor", "floor:row9=stdin", "--out", dir.string()}), dir, log), 2);
  EXPECT_NE(log.find("--sensor floor:row9=stdin: seat 'row9' is not among --seats row3"),
            std::string::npos)
      << log;
  EXPECT_EQ(
      run(with(scenario(1), {"--sensor", "floor:row3=ftp:x", "--out", dir.string()}), dir, log), 2);
  EXPECT_NE(log.find("--sensor floor:row3=ftp:x"), std::string::npos) << log;
  EXPECT_EQ(run(with(scenario(1), {"--sensor", "floor:row3=stdin", "--coupling", "two-way", "--out",
                                   dir.string()}),
                dir, log),
            2);
  EXPECT_NE(log.find("cannot take the seat force back"), std::string::npos) << log;
}

// A body sensor beside the model (--side-by-side): the measurement is rated by the same evaluator
// (measured_*, equal to the figures of the run that produced it) and compared with the model; the
// comparison equals the one computed offline from the two time series.
TEST(LiveSensors, SideBySideComparisonEqualsTheOfflineComparisonOfTheTwoSeries) {
  const auto dir = fresh_dir("side");
  std::string log;
  // The "measurement": the model on another random road.
  ASSERT_EQ(run(with(scenario(2), {"--road", "random", "--seed", "2", "--timeseries", "--out",
                                   (dir / "measured").string()}),
                dir, log),
            0)
      << log;
  const auto measurement = dir / "measured" / "timeseries.csv";
  ASSERT_EQ(run(with(scenario(2), {"--road", "random", "--seed", "1", "--timeseries", "--sensor",
                                   "body:row3=file:" + measurement.string(), "--side-by-side",
                                   "--out", (dir / "both").string()}),
                dir, log),
            0)
      << log;
  const auto got = metrics(dir / "both" / "metrics.csv");
  const auto own = metrics(dir / "measured" / "metrics.csv");
  for (const auto& [name, value] : own) {
    if (name.starts_with("row3.floor.")) continue;  // the measurement stands for the body only
    const auto dot = name.rfind('.');
    // The seat-surface figures (SEAT, travel, spinal dose) need the floor under the seat, which a
    // body measurement does not carry: the model's own are rated, the measurement's are not.
    if (busride::evaluator::is_seat_surface_metric(name.substr(dot + 1))) continue;
    EXPECT_EQ(got.at(name.substr(0, dot + 1) + "measured_" + name.substr(dot + 1)), value) << name;
  }
  const auto model = read_numeric_csv(dir / "both" / "timeseries.csv");
  const auto meas = read_numeric_csv(measurement);
  int compared = 0;
  for (const std::string point : {"seat", "pelvis", "chest", "head"}) {
    const std::string column = "row3." + point + ".acc_z";
    std::vector<double> m, x;
    for (const auto& row : model.rows) m.push_back(row[model.column(column)]);
    for (const auto& row : meas.rows) x.push_back(row[meas.column(column)]);
    for (const auto& r : busride::evaluator::comparison_rows("row3", point, m, x)) {
      EXPECT_EQ(got.at("row3." + point + "." + r.metric), r.value) << point << " " << r.metric;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 4 * 5);  // mae, mse, rmse, mape, r at every point
}

// --output-to: a seat's floor and body written at the step rate are the run's own time series,
// line for line; the floor written to a file replays as a floor sensor to the same metrics.
TEST(OutputSink, FloorAndBodyToFilesAreTheTimeSeriesAndReplayToTheSameMetrics) {
  const auto dir = fresh_dir("sink");
  std::string log;
  const auto floor = dir / "floor.csv", body = dir / "body.csv";
  ASSERT_EQ(
      run(with(scenario(2),
               {"--timeseries", "--output-to", "floor:row3=file:" + floor.string(), "--output-to",
                "body:row3=file:" + body.string(), "--out", (dir / "run").string()}),
          dir, log),
      0)
      << log;
  const auto series = read_numeric_csv(dir / "run" / "timeseries.csv");
  for (const auto& file : {floor, body}) {
    const auto written = read_numeric_csv(file);
    ASSERT_EQ(written.rows.size(), series.rows.size()) << file;
    for (std::size_t c = 1; c < written.header.size(); ++c) {
      const int col = series.column(written.header[c]);
      ASSERT_GE(col, 0) << written.header[c];
      for (std::size_t r = 0; r < written.rows.size(); ++r)
        ASSERT_EQ(written.rows[r][c], series.rows[r][static_cast<std::size_t>(col)])
            << file << " " << written.header[c] << " row " << r;
    }
  }
  ASSERT_EQ(run(with(scenario(2), {"--sensor", "floor:row3=file:" + floor.string(), "--out",
                                   (dir / "replay").string()}),
                dir, log),
            0)
      << log;
  // The same body metrics; the run also rated row3's three-axis floor, which a floor sensor
  // (z only) does not give, so the replay has no floor rows.
  const auto run_metrics = without_seat_surface(slurp(dir / "run" / "metrics.csv"));
  const auto floor_rows = run_metrics.find("row3,floor,a_wx,");
  ASSERT_NE(floor_rows, std::string::npos) << run_metrics;
  EXPECT_EQ(slurp(dir / "replay" / "metrics.csv"), run_metrics.substr(0, floor_rows));
  // A full disk is an error naming the sink, not a success.
  EXPECT_NE(run(with(scenario(1), {"--output-to", "floor:row3=file:/dev/full", "--out",
                                   (dir / "full").string()}),
                dir, log),
            0);
  EXPECT_NE(log.find("file:/dev/full: write failed: No space left on device"), std::string::npos)
      << log;
}

TEST(OutputSink, FloorOverUdpArrivesLineForLine) {
  const auto dir = fresh_dir("sink-udp");
  auto stream = busride::sensors::open_sample_stream(
      busride::sensors::parse_sensor_source("udp:127.0.0.1:0", "test"));
  const auto port = busride::sensors::bound_udp_port(*stream);
  std::vector<busride::sensors::sample_line> got;
  std::thread reader([&] {
    const auto give_up = busride::sensors::monotonic_now() + 60 * busride::common::ns_per_second;
    while (got.size() < 2001 && busride::sensors::monotonic_now() < give_up) {
      auto r = stream->next(busride::sensors::monotonic_now() + 100'000'000);
      if (r.status == busride::sensors::read_status::sample) got.push_back(std::move(r.sample));
      if (r.status == busride::sensors::read_status::end_of_stream) break;
    }
  });
  std::string log;
  const int rc = run(with(scenario(2), {"--timeseries", "--output-to",
                                        "floor:row3=udp:127.0.0.1:" + std::to_string(port), "--out",
                                        (dir / "run").string()}),
                     dir, log);
  reader.join();
  ASSERT_EQ(rc, 0) << log;
  const auto series = read_numeric_csv(dir / "run" / "timeseries.csv");
  ASSERT_EQ(got.size(), series.rows.size());
  ASSERT_NE(stream->header(), nullptr);
  EXPECT_EQ(stream->header()->text, "time_s,row3.floor.z,row3.floor.vel_z,row3.floor.acc_z");
  const int acc = series.column("row3.floor.acc_z");
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].time, static_cast<std::int64_t>(k) * 1'000'000);
    ASSERT_EQ(got[k].values[2], series.rows[k][static_cast<std::size_t>(acc)]) << k;
  }
}

// A road sensor replaying the road component's own output (the profile under the leading
// contacts, written by --output-to road:both) gives the road component's results: the rear
// contacts see it wheelbase / speed later. At 58.824 km/h county29's 4.085 m wheelbase is 250
// steps, so no step falls between samples; the bump road is level before the bump, as the
// measurement's held start is. Also against distance, and with two-way coupling.
TEST(RoadSensor, ReplayingTheRoadsOwnOutputGivesTheRoadsResults) {
  const auto dir = fresh_dir("road");
  const auto road = dir / "road.csv";
  auto relative_difference = [](const std::map<std::string, double>& a,
                                const std::map<std::string, double>& b) {
    double worst = 0;
    for (const auto& [name, value] : a)
      worst = std::max(worst, std::abs(value - b.at(name)) / std::max(1e-12, std::abs(value)));
    return worst;
  };
  for (const std::string coupling : {"one-way", "two-way"}) {
    const auto base = with(
        scenario(3), {"--road", "pulse-bump", "--speed-kmh", "58.824", "--coupling", coupling});
    std::string log;
    ASSERT_EQ(run(with(base, {"--output-to", "road:both=file:" + road.string(), "--out",
                              (dir / ("model-" + coupling)).string()}),
                  dir, log),
              0)
        << log;
    ASSERT_EQ(run(with(base, {"--sensor", "road:both=file:" + road.string(), "--out",
                              (dir / ("sensor-" + coupling)).string()}),
                  dir, log),
              0)
        << log;
    const auto model = metrics(dir / ("model-" + coupling) / "metrics.csv");
    const auto sensor = metrics(dir / ("sensor-" + coupling) / "metrics.csv");
    ASSERT_EQ(model.size(), sensor.size());
    EXPECT_LT(relative_difference(model, sensor), 1e-9) << coupling;
  }
  // The same profile against distance (distance_m = v·t), without a time column.
  const auto table = read_numeric_csv(road);
  const auto by_distance = dir / "road-distance.csv";
  {
    std::ofstream out(by_distance);
    out << "distance_m,left_m,right_m,left_rate_mps,right_rate_mps\n";
    char line[200];
    for (const auto& r : table.rows) {
      std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%.17g,%.17g\n", r[0] * 58.824 / 3.6, r[1],
                    r[2], r[3], r[4]);
      out << line;
    }
  }
  std::string log;
  const auto base = with(scenario(3), {"--road", "pulse-bump", "--speed-kmh", "58.824"});
  ASSERT_EQ(run(with(base, {"--sensor", "road:both=file:" + by_distance.string(), "--out",
                            (dir / "distance").string()}),
                dir, log),
            0)
      << log;
  EXPECT_LT(relative_difference(metrics(dir / "model-one-way" / "metrics.csv"),
                                metrics(dir / "distance" / "metrics.csv")),
            1e-6);
  EXPECT_NE(log.find("against distance"), std::string::npos) << log;
}

// A file in the source study's export layout (thesis §4.7.3.1: time, floor X/Y/Z, thigh CB1,
// chest CB2, head CB3, bump in mm, speed in km/h) replays as a body sensor once its columns are
// named for the model's points; a tilted accelerometer is corrected by 1 / cos θ (table 4.2).
TEST(LiveSensors, TheStudysExportLayoutReplaysAsABodySensorWithTiltCorrection) {
  const auto dir = fresh_dir("study");
  const auto file = dir / "CB_40.csv";
  const int n = 2001;
  {
    std::ofstream out(file);
    out << "Time (s),A_40_X (m/s^2),A_40_Y (m/s^2),A_40_Z (m/s^2),CB1_40_Z,CB2_40_Z,CB3_40_Z,"
           "Bump (mm),Speed (km/h)\n";
    char line[256];
    for (int i = 0; i < n; ++i) {
      const double t = i / 1000.0;
      std::snprintf(line, sizeof line, "%.3f,0.01,0.02,%.6f,%.6f,%.6f,%.9f,3,40\n", t,
                    0.4 * std::sin(2 * M_PI * 4 * t), 0.5 * std::sin(2 * M_PI * 4.5 * t),
                    0.3 * std::sin(2 * M_PI * 6 * t), 0.6 * std::sin(2 * M_PI * 5 * t));
      out << line;
    }
  }
  std::string log;
  ASSERT_EQ(
      run(with(scenario(2), {"--sensor", "body:row3=file:" + file.string(), "--body-channel",
                             "seat=A_40_Z", "--body-channel", "pelvis=CB1_40_Z", "--body-channel",
                             "chest=CB2_40_Z", "--body-channel", "head=CB3_40_Z", "--body-tilt-deg",
                             "head=5", "--out", (dir / "run").string()}),
          dir, log),
      0)
      << log;
  // The head channel as the evaluator rates it: each printed value divided by cos 5°.
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<double> corrected;
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::string field;
    for (int c = 0; c < 7; ++c) std::getline(s, field, ',');
    corrected.push_back(std::strtod(field.c_str(), nullptr) * (1.0 / std::cos(5.0 * M_PI / 180)));
  }
  const auto want = busride::evaluator::rate_body_point("row3", "head", corrected, 1000.0);
  const auto got = metrics(dir / "run" / "metrics.csv");
  for (const auto& r : want) EXPECT_EQ(got.at("row3.head." + r.metric), r.value) << r.metric;
  // A point without a column of the file is named.
  EXPECT_NE(run(with(scenario(2), {"--sensor", "body:row3=file:" + file.string(), "--out",
                                   (dir / "unmapped").string()}),
                dir, log),
            0);
  EXPECT_NE(log.find("no channel for body point 'seat'"), std::string::npos) << log;
}

// --late-input hold: a source that stops ten steps before the run's end has its last sample held
// for those steps (counted), and the run completes.
TEST(LiveSensors, LateInputHoldUsesTheLastSampleAndCountsIt) {
  const auto dir = fresh_dir("hold");
  const auto rec = dir / "floor.csv";
  write_recording(rec, 2, true);
  const std::string address = "127.0.0.1:" + std::to_string(udp_port(1));
  const live_run r(dir,
                   with(scenario(2), {"--sensor", "floor:row3=udp:" + address, "--realtime",
                                      "--late-input", "hold", "--out", (dir / "live").string()}),
                   {"emulate-device", "--from", rec.string(), "--to", "udp:" + address,
                    "--stop-after", "1991"});  // samples of steps 0 .. 1990
  ASSERT_EQ(r.run_rc, 0) << r.log;
  const auto summary = slurp(dir / "live" / "summary.json");
  EXPECT_NE(summary.find("\"held_steps\": \"10\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"lines_received\": \"1991\""), std::string::npos) << summary;
}

// A 500 Hz device in a 1 kHz run is interpolated onto the steps, with a warning stating its
// measured rate. The offline replay of the same file interpolates too (from t·fs, where the live
// reader uses the sample times), so the figures agree to rounding.
TEST(LiveSensors, ADeviceAtAnotherRateIsResampledWithAWarningStatingItsRate) {
  const auto dir = fresh_dir("rate");
  const auto rec = dir / "floor-500.csv";
  write_recording(rec, 2, true, 500);
  const auto offline = offline_replay(dir, rec, 2);
  const std::string address = "127.0.0.1:" + std::to_string(udp_port(2));
  const live_run r(dir,
                   with(scenario(2), {"--sensor", "floor:row3=udp:" + address, "--realtime",
                                      "--out", (dir / "live").string()}),
                   {"emulate-device", "--from", rec.string(), "--to", "udp:" + address});
  ASSERT_EQ(r.run_rc, 0) << r.log;
  EXPECT_NE(r.log.find("delivers at 500.000 Hz (device time), the run steps at 1000 Hz"),
            std::string::npos)
      << r.log;
  const auto live = metrics(dir / "live" / "metrics.csv"), want = metrics(offline / "metrics.csv");
  ASSERT_EQ(live.size(), want.size());
  for (const auto& [name, value] : want) EXPECT_NEAR(live.at(name), value, 1e-12 * value) << name;
  EXPECT_NE(slurp(dir / "live" / "summary.json").find("\"resampled\": true"), std::string::npos);
}

// Issue 25: the run's clock is the device's. A device whose time stamps run 100 ppm fast (a
// 1 kHz recording played at 1000.1 lines per second) is followed: summary.json reports about
// -100 ppm of drift, and every sample is used at its own device time, so the metrics are the
// offline replay's exactly.
TEST(LiveSensors, TheClockFollowsADeviceWhoseTimeStampsRun100PpmFast) {
  const auto dir = fresh_dir("drift");
  const auto rec = dir / "floor.csv";
  write_recording(rec, 4, true);
  const auto offline = offline_replay(dir, rec, 4);
  const std::string address = "127.0.0.1:" + std::to_string(udp_port(3));
  const live_run r(
      dir,
      with(scenario(4), {"--sensor", "floor:row3=udp:" + address, "--realtime", "--out",
                         (dir / "live").string()}),
      {"emulate-device", "--from", rec.string(), "--to", "udp:" + address, "--rate-hz", "1000.1"});
  ASSERT_EQ(r.run_rc, 0) << r.log;
  EXPECT_EQ(slurp(dir / "live" / "metrics.csv"), slurp(offline / "metrics.csv"));
  const auto summary = slurp(dir / "live" / "summary.json");
  const auto at = summary.find("\"drift_ppm\": ");
  ASSERT_NE(at, std::string::npos) << summary;
  const double ppm = std::atof(summary.c_str() + at + 13);
  EXPECT_NEAR(ppm, -100, 30) << summary;
}
