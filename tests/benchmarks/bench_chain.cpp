// Per-step wall time of the distributed chain (road, vehicle, two occupants in one process,
// evaluator, orchestrator) for W = 1 and W = 16 on each vendor, beside the round trip of a
// `busride dds-ping` ping-pong between two of the project's processes on the same vendor and
// beside the same scenario in one process, all measured in this run. Figures, not pass/fail.
// Aim (DESIGN §3): strict lockstep within 2 round trips per step; W = 16 below 1 per step.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "busride/orchestration/chain.hpp"
#include "busride/orchestration/distributed.hpp"

namespace {

const std::string exe = BUSRIDE_BINARY_DIR "/orchestrator/busride";

void use_loopback_profiles() {
  const std::string cfg = BUSRIDE_CONFIG_DIR "/dds/";
  ::setenv("CYCLONEDDS_URI", ("file://" + cfg + "cyclonedds-loopback.xml").c_str(), 1);
  ::setenv("FASTRTPS_DEFAULT_PROFILES_FILE", (cfg + "fastdds-loopback.xml").c_str(), 1);
  ::setenv("FASTDDS_DEFAULT_PROFILES_FILE", (cfg + "fastdds-loopback.xml").c_str(), 1);
}

pid_t spawn(std::vector<std::string> args, const std::string& out_file) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(stdout);  // or the child inherits and repeats the buffered table
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!out_file.empty() && !std::freopen(out_file.c_str(), "w", stdout)) ::_exit(126);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

// Median round trip (µs) of a reliable ping-pong between two busride processes.
double ping_median_us(const std::string& vendor, int domain) {
  const std::string out = "/tmp/busride-bench-ping-" + std::to_string(::getpid()) + ".txt";
  const auto d = std::to_string(domain);
  const pid_t pong = spawn({exe, "dds-ping", "--role", "pong", "--dds", vendor, "--domain", d}, "");
  const pid_t ping = spawn({exe, "dds-ping", "--role", "ping", "--dds", vendor, "--domain", d,
                            "--count", "2000", "--warmup", "200"},
                           out);
  int status = 0;
  ::waitpid(ping, &status, 0);
  ::waitpid(pong, &status, 0);
  std::FILE* f = std::fopen(out.c_str(), "r");
  double median = -1;
  if (f) {
    char line[512];
    while (std::fgets(line, sizeof line, f))
      if (const char* m = std::strstr(line, "median=")) median = std::atof(m + 7);
    std::fclose(f);
  }
  std::remove(out.c_str());
  return median;
}

busride::common::scenario bench_scenario() {
  busride::common::scenario s;
  s.id = "bench-chain";
  s.road.mutable_sine()->set_amplitude_m(0.01);
  s.road.mutable_sine()->set_wavelength_m(5.0);
  s.speed_kmh = 40;
  s.seats = {"front_passenger", "row3"};
  s.duration_ns = 2 * busride::common::ns_per_second;
  s.step_ns = 1'000'000;
  return s;
}

}  // namespace

int main() {
  using namespace busride;
  use_loopback_profiles();
  const auto s = bench_scenario();
  const auto steps = static_cast<double>(s.steps());

  const auto t0 = std::chrono::steady_clock::now();
  const auto series = orchestration::run_in_process(s);
  const double inproc_us =
      1e6 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / steps;

  std::printf(
      "chain: road, vehicle, occupant (2 seats), evaluator, orchestrator; %.0f steps of "
      "1 ms\nin-process: %.2f us/step (%zu rows)\n\n",
      steps, inproc_us, series.rows());
  std::printf("%-8s %4s %12s %12s %14s %14s\n", "vendor", "W", "us/step", "ping rtt us", "step/rtt",
              "step/in-proc");
  int domain_seed = ::getpid();
  for (const char* vendor : {"fast", "cyclone"}) {
    const double rtt = ping_median_us(vendor, dds::pick_domain_id(domain_seed++));
    for (int w : {1, 16}) {
      orchestration::run_options o;
      o.setup.s = s;
      o.setup.grant_window = w;
      o.default_vendor = dds::parse_vendor(vendor);
      o.executable = exe;
      o.domain = dds::pick_domain_id(domain_seed++);
      o.run_id = std::string("bench-") + vendor + "-" + std::to_string(w);
      try {
        const auto r = orchestration::run_distributed(o);
        const double us = 1e6 * r.wall_s / steps;
        std::printf("%-8s %4d %12.1f %12.1f %14.2f %14.1f\n", vendor, w, us, rtt, us / rtt,
                    us / inproc_us);
      } catch (const std::exception& e) {
        std::printf("%-8s %4d failed: %s\n", vendor, w, e.what());
      }
      std::fflush(stdout);
    }
  }
  return 0;
}
