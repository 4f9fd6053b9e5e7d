// Reliable DDS round-trip time between two busride processes, per vendor (docs/dds.md quotes about
// 75 µs Cyclone, 140 µs Fast DDS with a WaitSet). This process pings; a copy of itself started
// with --pong echoes. Both use the shipped loopback profiles. Reports median, p90 and p99.
#include <benchmark/benchmark.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "busride/dds/ping.hpp"
#include "busride/dds/transport.hpp"

extern char** environ;
namespace dds = busride::dds;
using namespace std::chrono_literals;

namespace {

void ping_pong(benchmark::State& state, dds::vendor v) {
  const int domain = dds::pick_domain_id(static_cast<std::uint64_t>(::getpid()) * 7 +
                                         static_cast<std::uint64_t>(v));
  const std::string d = std::to_string(domain);
  char self[] = "/proc/self/exe";
  char pong[] = "--pong";
  std::string vs = dds::to_string(v);
  char* argv[] = {self, pong, vs.data(), const_cast<char*>(d.c_str()), nullptr};
  pid_t pid = -1;
  if (posix_spawn(&pid, self, nullptr, nullptr, argv, environ) != 0) {
    state.SkipWithError("cannot start the pong process");
    return;
  }
  {
    auto p = dds::make_participant(v, domain, "bench-ping");
    for (auto _ : state) {
      const auto st = dds::run_ping(*p, static_cast<int>(state.range(0)), 200, 10s);
      state.counters["median_us"] = st.quantile(0.5);
      state.counters["p90_us"] = st.quantile(0.9);
      state.counters["p99_us"] = st.quantile(0.99);
      state.counters["round_trips"] = static_cast<double>(st.rtt_us.size());
    }
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
}

}  // namespace

BENCHMARK_CAPTURE(ping_pong, cyclone, dds::vendor::cyclone)
    ->Arg(2000)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(ping_pong, fast, dds::vendor::fast)
    ->Arg(2000)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  if (argc == 4 && std::strcmp(argv[1], "--pong") == 0) {
    try {
      auto p = dds::make_participant(dds::parse_vendor(argv[2]), std::atoi(argv[3]), "bench-pong");
      dds::run_pong(*p, 10s);
      return 0;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "pong: %s\n", e.what());
      return 1;
    }
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
