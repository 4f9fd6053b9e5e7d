#pragma once
// The round trip the distributed benchmarks set their step times against: a reliable
// `busride dds-ping` ping-pong between two of the project's processes (each woken by its
// listener), measured in the benchmark's own run.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "bench_util.hpp"
#include "busride/dds/transport.hpp"
#include "child_process.hpp"

namespace busride::bench {

// Median round trip (µs) of 2000 ping-pongs on `domain`; < 0 when the ping failed. With
// `fifo` > 0 both processes run under `chrt -f fifo` (every thread: as a --rt-priority run's).
inline double ping_once_us(const std::string& ping_vendor, const std::string& pong_vendor,
                           int domain, int fifo = 0) {
  const std::string out = "/tmp/busride-bench-ping-" + std::to_string(::getpid()) + ".txt";
  const auto d = std::to_string(domain);
  auto argv = [&](std::vector<std::string> a) {
    if (fifo > 0) a.insert(a.begin(), {"chrt", "-f", std::to_string(fifo)});
    return a;
  };
  using busride::test::spawn, busride::test::wait_for;
  const auto pong = spawn(
      argv({busride_exe, "dds-ping", "--role", "pong", "--dds", pong_vendor, "--domain", d}), {});
  const auto ping = spawn(argv({busride_exe, "dds-ping", "--role", "ping", "--dds", ping_vendor,
                                "--domain", d, "--count", "2000", "--warmup", "200"}),
                          out);
  wait_for(ping, std::chrono::seconds(60));
  wait_for(pong, std::chrono::seconds(15));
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

// The same, tried up to three times on fresh domains: a Fast DDS writer's first samples to a
// Cyclone reader can be lost for seconds after the match (services/common/dds transport.hpp),
// which the ping reports as an echo not in time.
inline double ping_median_us(const std::string& ping_vendor, const std::string& pong_vendor,
                             int& domain_seed, int fifo = 0) {
  for (int attempt = 0; attempt < 3; ++attempt) {
    const double rtt =
        ping_once_us(ping_vendor, pong_vendor, busride::dds::pick_domain_id(domain_seed++), fifo);
    if (rtt > 0) return rtt;
  }
  return -1;
}

}  // namespace busride::bench
