// Per-step wall time of the distributed chain (road, vehicle, two occupants in one process,
// evaluator, orchestrator): strict lockstep one-way and two-way and a pipelined one-way run
// (W = 16), for Fast DDS, Cyclone DDS and both mixed pairings (the vehicle on the other vendor),
// each with the processes where the scheduler puts them ("any") and pinned (`--pin-cpus`, column
// "how"),
// beside the round trip of a `busride dds-ping` ping-pong between two of the project's processes
// of the same pairing (the mean of the medians of one ping before and one after the pairing's
// runs: the round trip of this VM drifts by tens of per cent within minutes) and beside the same
// scenario in one process, all measured in this run. Prints mean µs/step, p50/p99/max
// grant-to-completion latency and the ratio of the mean to the round trip. The strict runs also
// go once with BUSRIDE_STEP_THREAD=own ("own": each step on the component's own thread, woken by
// the listener, as before issue 9's receive-thread stepping): the baseline of the same run.
// The ping-pong is between two application threads (each woken by its listener): what an
// ordinary DDS request-reply costs, and the figure the step cost is set against.
// Figures, not pass/fail. Aims (issue 9): strict ≤ 2 RTT per step, pipelined ≤ 0.5 RTT.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "busride/chain/chain.hpp"
#include "busride/distributed/distributed.hpp"

#include "bench_util.hpp"
#include "ping_rtt.hpp"

namespace {

const std::string& exe = busride::bench::busride_exe;
using busride::bench::ping_median_us;
using busride::bench::use_loopback_profiles;

// Simulated seconds per run: BUSRIDE_BENCH_CHAIN_S, default 10. A 3 s run (the default before)
// carries start-up transients — first touches, discovery traffic — worth 5–23 % of its µs/step
// (bench_lockstep_growth: 3 s against 60 s); 10 s is closer to the steady state at 1 kHz.
double bench_seconds() {
  const char* env = std::getenv("BUSRIDE_BENCH_CHAIN_S");
  const double s = env ? std::atof(env) : 10.0;
  return s > 0 ? s : 10.0;
}

busride::common::scenario bench_scenario() {
  busride::common::scenario s;
  s.id = "bench-chain";
  s.road.mutable_sine()->set_amplitude_m(0.01);
  s.road.mutable_sine()->set_wavelength_m(5.0);
  s.speed_kmh = 40;
  s.seats = {"front_passenger", "row3"};
  s.duration_ns = static_cast<busride::common::time_ns>(bench_seconds() * 1e9);
  s.step_ns = 1'000'000;
  return s;
}

struct pairing {
  const char* name;
  const char* rest;     // every process but the vehicle
  const char* vehicle;  // the vehicle
};

}  // namespace

int main() {
  using namespace busride;
  use_loopback_profiles();
  auto s = bench_scenario();
  const auto steps = static_cast<double>(s.steps());

  const auto t0 = std::chrono::steady_clock::now();
  const auto series = orchestration::run_in_process(s);
  const double inproc_us =
      1e6 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / steps;

  std::printf(
      "chain: road, vehicle, occupant (2 seats), evaluator, orchestrator; %.0f steps of "
      "1 ms\nin-process: %.2f us/step (%zu rows)\n\n",
      steps, inproc_us, series.rows());
  std::printf("%-14s %-8s %3s %-6s %9s %8s %8s %9s %8s %9s %10s\n", "vendors", "coupling", "W",
              "how", "us/step", "p50 us", "p99 us", "max us", "rtt us", "step/rtt", "step/inproc");
  int domain_seed = ::getpid();
  const pairing pairings[] = {{"fast", "fast", "fast"},
                              {"cyclone", "cyclone", "cyclone"},
                              {"fast+cyc-veh", "fast", "cyclone"},
                              {"cyc+fast-veh", "cyclone", "fast"}};
  struct mode {
    common::coupling coupling;
    int window;
  };
  const mode modes[] = {{common::coupling::one_way, 1},
                        {common::coupling::two_way, 1},
                        {common::coupling::one_way, 16}};
  // Pinned runs pin this process too (as `busride run --pin-cpus` pins the orchestrator), so
  // they run in a child of their own, one after the other, never beside another run.
  struct outcome {
    double us = 0, p50 = 0, p99 = 0, max = 0;
    char error[400] = {};
  };
  struct variant {
    const char* label;
    bool pinned;
    bool own_thread;  // BUSRIDE_STEP_THREAD=own: the baseline
  };
  const variant variants[] = {{"any", false, false}, {"pinned", true, false}, {"own", false, true}};
  auto run = [&](const pairing& pr, const mode& m, const variant& v) {
    orchestration::run_options o;
    s.coupling_mode = m.coupling;
    o.setup.s = s;
    o.setup.grant_window = m.window;
    o.default_vendor = dds::parse_vendor(pr.rest);
    o.vendor["vehicle"] = dds::parse_vendor(pr.vehicle);
    o.executable = exe;
    o.domain = dds::pick_domain_id(domain_seed++);
    o.run_id = std::string("bench-") + pr.name + "-" + std::to_string(m.window);
    o.pin_cpus = v.pinned;
    int pipe_fd[2];
    outcome out;
    if (::pipe(pipe_fd) != 0) return out;
    std::fflush(stdout);
    const pid_t child = ::fork();
    if (child == 0) {
      ::close(pipe_fd[0]);
      if (v.own_thread) ::setenv("BUSRIDE_STEP_THREAD", "own", 1);  // the components inherit it
      outcome r;
      try {
        const auto res = orchestration::run_distributed(o);
        r.us = 1e6 * res.wall_s / steps;
        r.p50 = res.latency_p50_us, r.p99 = res.latency_p99_us, r.max = res.latency_max_us;
      } catch (const std::exception& e) {
        std::snprintf(r.error, sizeof r.error, "%s", e.what());
      }
      const bool sent = ::write(pipe_fd[1], &r, sizeof r) == static_cast<ssize_t>(sizeof r);
      ::_exit(sent ? 0 : 1);
    }
    ::close(pipe_fd[1]);
    if (::read(pipe_fd[0], &out, sizeof out) != static_cast<ssize_t>(sizeof out))
      std::snprintf(out.error, sizeof out.error, "the run's process ended without a result");
    ::close(pipe_fd[0]);
    int status = 0;
    ::waitpid(child, &status, 0);
    return out;
  };
  for (const auto& pr : pairings) {
    const double rtt_before = ping_median_us(pr.rest, pr.vehicle, domain_seed);
    std::vector<std::pair<std::string, outcome>> rows;
    for (const auto& m : modes)
      for (const auto& v : variants) {
        if (v.own_thread && m.window > 1) continue;  // the baseline of the strict runs
        char label[64];
        std::snprintf(label, sizeof label, "%-14s %-8s %3d %-6s", pr.name,
                      common::to_string(m.coupling).c_str(), m.window, v.label);
        rows.emplace_back(label, run(pr, m, v));
      }
    const double rtt_after = ping_median_us(pr.rest, pr.vehicle, domain_seed);
    const double rtt = rtt_before > 0 && rtt_after > 0 ? (rtt_before + rtt_after) / 2
                                                       : std::max(rtt_before, rtt_after);
    for (const auto& [label, r] : rows) {
      if (r.error[0] != 0)
        std::printf("%s failed: %s\n", label.c_str(), r.error);
      else
        std::printf("%s %9.1f %8.0f %8.0f %9.0f %8.1f %9.2f %10.1f\n", label.c_str(), r.us, r.p50,
                    r.p99, r.max, rtt, r.us / rtt, r.us / inproc_us);
    }
    std::printf("%-14s round trip %.1f us before and %.1f us after its runs\n", pr.name, rtt_before,
                rtt_after);
    std::fflush(stdout);
  }
  return 0;
}
