// Real-time runs at 1 kHz (issue 10): `busride run --realtime` for 60 s (BUSRIDE_BENCH_REALTIME_S)
// of county29, front passenger + row 3, ISO 8608 class C at 60 km/h, strict lockstep, for all four
// vendor pairings (every process on one vendor, the vehicle on the other), one-way and two-way;
// then a live floor sensor fed over UDP on loopback by `busride emulate-device`, per vendor.
// Printed per run: overruns (tolerance 1 ms) and the worst lateness, grant-to-completion latency
// p50 / p99 / max, and — as the baseline measured in the same run — the same scenario as fast
// as it goes (µs/step), with the real-time p99 as a share of the 1 ms step. Figures, not pass/fail.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench_util.hpp"

namespace {

const std::string& exe = busride::bench::busride_exe;

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The number after `"key": ` (quoted or not) at or after `from` in summary.json; NaN if absent.
double field(const std::string& json, const std::string& key, std::size_t from = 0) {
  const auto at = json.find("\"" + key + "\": ", from);
  if (at == std::string::npos) return std::nan("");
  std::size_t i = at + key.size() + 4;
  if (json[i] == '"') ++i;
  return std::atof(json.c_str() + i);
}

int run(const std::vector<std::string>& args, const std::string& log) {
  std::string cmd = exe;
  for (const auto& a : args) cmd += " '" + a + "'";
  cmd += " >" + log + " 2>&1";
  return std::system(cmd.c_str());
}

double us_per_step(const std::string& log) {
  const auto text = slurp(log);
  const auto m = text.find(" us/step)");
  if (m == std::string::npos) return -1;
  const auto open = text.rfind('(', m);
  return std::atof(text.c_str() + open + 1);
}

void print_row(const std::string& label, const std::string& coupling, double baseline_us,
               const std::string& dir, int rc) {
  const auto json = slurp(dir + "/summary.json");
  if (rc != 0 || json.find("\"status\": \"complete\"") == std::string::npos) {
    std::printf("%-24s %-8s failed (exit %d): see %s.log\n", label.c_str(), coupling.c_str(), rc,
                dir.c_str());
    return;
  }
  const auto lat = json.find("\"step_latency\"");
  const double p99 = field(json, "p99_us", lat);
  std::printf("%-24s %-8s %9.0f %9.0f %9.0f %9.0f %7.0f%% %9.0f %9.3f", label.c_str(),
              coupling.c_str(), baseline_us, field(json, "p50_us", lat), p99,
              field(json, "max_us", lat), p99 / 10.0, field(json, "overruns"),
              field(json, "max_lateness_ms"));
  const auto sensors = json.find("\"input_age\"");
  if (sensors != std::string::npos)
    std::printf("   input age p50 %.0f us p99 %.0f us max %.0f us", field(json, "p50_us", sensors),
                field(json, "p99_us", sensors), field(json, "max_us", sensors));
  std::printf("\n");
  std::fflush(stdout);
}

}  // namespace

int main() {
  busride::bench::use_loopback_profiles();
  const char* env = std::getenv("BUSRIDE_BENCH_REALTIME_S");
  const std::string seconds = env ? env : "60";
  const std::string dir = "/tmp/busride-bench-realtime-" + std::to_string(::getpid());
  std::system(("mkdir -p " + dir).c_str());
  std::printf("%s s at 1 kHz in real time; latency = grant to completion of the chain's end (us)\n",
              seconds.c_str());
  std::printf("%-24s %-8s %9s %9s %9s %9s %8s %9s %9s\n", "vendors (rest/vehicle)", "coupling",
              "fast us/st", "rt p50", "rt p99", "rt max", "p99/1ms", "overruns", "late ms");
  const std::vector<std::string> road{"run",     "--preset",    "county29", "--road",
                                      "iso8608", "--iso-class", "C",        "--speed-kmh",
                                      "60",      "--rate-hz",   "1000"};
  auto scenario = road;
  scenario.insert(scenario.end(), {"--seats", "front_passenger,row3"});
  const char* pairs[][2] = {
      {"fast", "fast"}, {"cyclone", "cyclone"}, {"fast", "cyclone"}, {"cyclone", "fast"}};
  for (const auto& pr : pairs)
    for (const char* coupling : {"one-way", "two-way"}) {
      auto args = scenario;
      args.insert(args.end(), {"--coupling", coupling, "--dds", pr[0], "--dds-vehicle", pr[1],
                               "--duration-s", seconds});
      auto fast = args;
      fast.insert(fast.end(), {"--out", dir + "/fast"});
      run(fast, dir + "/fast.log");
      auto rt = args;
      rt.insert(rt.end(), {"--realtime", "--out", dir + "/rt"});
      const int rc = run(rt, dir + "/rt.log");
      print_row(std::string(pr[0]) + "/" + pr[1], coupling, us_per_step(dir + "/fast.log"),
                dir + "/rt", rc);
    }
  // A live floor sensor at row 3: a recording of the seat's floor played over UDP in real time.
  auto record = road;
  record.insert(record.end(), {"--seats", "row3", "--duration-s", seconds, "--timeseries", "--out",
                               dir + "/model"});
  run(record, dir + "/model.log");
  const std::string port = std::to_string(43000 + ::getpid() % 1000);
  for (const char* vendor : {"fast", "cyclone"}) {
    auto args = road;
    args.insert(args.end(), {"--seats", "row3", "--duration-s", seconds, "--dds", vendor,
                             "--sensor", "floor:row3=udp:127.0.0.1:" + port});
    auto fast = args;
    fast.insert(fast.end(), {"--out", dir + "/sensor-fast"});
    auto rt = args;
    rt.insert(rt.end(), {"--realtime", "--out", dir + "/sensor-rt"});
    double baseline = -1;
    int rc = -1;
    for (int pass = 0; pass < 2; ++pass) {
      const auto& a = pass == 0 ? fast : rt;
      const std::string log = dir + (pass == 0 ? "/sensor-fast.log" : "/sensor-rt.log");
      std::remove(log.c_str());  // the player must not see an earlier run's lines
      std::thread player([&] {
        // Start the device once the sensor listens.
        for (int i = 0; i < 400 && slurp(log).find("waiting for the header") == std::string::npos;
             ++i)
          std::this_thread::sleep_for(std::chrono::milliseconds(25));
        run({"emulate-device", "--from", dir + "/model/timeseries.csv", "--to",
             "udp:127.0.0.1:" + port, "--quiet"},
            dir + "/emulator.log");
      });
      const int r = run(a, log);
      player.join();
      if (pass == 0)
        baseline = us_per_step(log);
      else
        rc = r;
    }
    print_row(std::string("udp floor sensor ") + vendor, "one-way", baseline, dir + "/sensor-rt",
              rc);
  }
  std::system(("rm -rf " + dir).c_str());
  return 0;
}
