// Does a run get slower the longer it runs? µs per step of the same scenario (county29, front
// passenger + row 3, ISO 8608 class C at 60 km/h, 1 kHz, strict lockstep) as a 3 s and a 60 s
// `busride run`, for all four vendor pairings (every process on one vendor, the vehicle on the
// other), one-way and two-way, each pair measured back to back in this run. The ratio
// 60 s / 3 s should stay near 1 (aim: within 10 %). Figures, not pass/fail. BUSRIDE_BENCH_LONG_S
// sets the long duration (default 60).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bench_util.hpp"

namespace {

const std::string& exe = busride::bench::busride_exe;
using busride::bench::use_loopback_profiles;

// us/step and p99 latency from `busride run`'s log (standard error); negative on failure.
std::pair<double, double> run_us_per_step(const std::vector<std::string>& args) {
  std::string cmd = exe;
  for (const auto& a : args) cmd += " " + a;
  cmd += " 2>&1";
  std::FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return {-1, -1};
  double us = -1, p99 = -1;
  char line[1024];
  while (std::fgets(line, sizeof line, p)) {
    if (const char* m = std::strstr(line, " us/step)")) {
      const char* open = m;
      while (open > line && *open != '(') --open;
      us = std::atof(open + 1);
    }
    if (const char* m = std::strstr(line, "p99 ")) p99 = std::atof(m + 4);
  }
  ::pclose(p);
  return {us, p99};
}

}  // namespace

int main() {
  use_loopback_profiles();
  const char* long_env = std::getenv("BUSRIDE_BENCH_LONG_S");
  const std::string long_s = long_env ? long_env : "60";
  const std::string dir = "/tmp/busride-bench-growth-" + std::to_string(::getpid());
  std::printf("%-22s %-8s %10s %10s %8s %10s %10s\n", "vendors (rest/vehicle)", "coupling",
              "3 s us/st", (long_s + " s us/st").c_str(), "ratio", "3 s p99", "long p99");
  const char* pairs[][2] = {
      {"fast", "fast"}, {"cyclone", "cyclone"}, {"fast", "cyclone"}, {"cyclone", "fast"}};
  for (const auto& pr : pairs)
    for (const char* coupling : {"one-way", "two-way"}) {
      std::vector<std::string> base{
          "run",    "--preset",  "county29",      "--seats",    "front_passenger,row3",
          "--road", "iso8608",   "--iso-class",   "C",          "--speed-kmh",
          "60",     "--rate-hz", "1000",          "--coupling", coupling,
          "--dds",  pr[0],       "--dds-vehicle", pr[1],        "--out",
          dir};
      auto with = [&](const std::string& d) {
        auto a = base;
        a.insert(a.end(), {"--duration-s", d});
        return a;
      };
      const auto short_run = run_us_per_step(with("3"));
      const auto long_run = run_us_per_step(with(long_s));
      std::printf("%-22s %-8s %10.1f %10.1f %8.2f %10.0f %10.0f\n",
                  (std::string(pr[0]) + "/" + pr[1]).c_str(), coupling, short_run.first,
                  long_run.first, short_run.first > 0 ? long_run.first / short_run.first : -1.0,
                  short_run.second, long_run.second);
      std::fflush(stdout);
    }
  std::system(("rm -rf " + dir).c_str());
  return 0;
}
