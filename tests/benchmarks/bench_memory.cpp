// Peak memory (max RSS) and wall time of `busride simulate` and `busride run --timeseries`
// against the run's duration, each a child process measured with wait4(). Both stream their
// CSV (simulate to standard output, sent to /dev/null here; run to its folder), so the peak
// should not depend on the duration. Figures, not pass/fail. BUSRIDE_BENCH_EXPOSURE=1 adds the
// 8-hour exposure (28 800 s at 1 kHz, several minutes).
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "bench_util.hpp"

namespace {

const std::string& exe = busride::bench::busride_exe;
using busride::bench::use_loopback_profiles;

struct measured {
  int status = -1;
  double wall_s = 0;
  double max_rss_mb = 0;  // of the process itself (the run's components are its own children)
};

// Runs argv with stdout to `out_file`; wait4 gives the child's own peak RSS.
measured measure(std::vector<std::string> args, const std::string& out_file) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!std::freopen(out_file.c_str(), "w", stdout)) ::_exit(126);
    if (!std::freopen("/dev/null", "w", stderr)) ::_exit(126);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  measured m;
  struct rusage ru {};
  ::wait4(pid, &m.status, 0, &ru);
  m.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  m.max_rss_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB
  return m;
}

void row(const char* what, double duration_s, const measured& m, double base_mb) {
  std::printf("%-28s %10.0f %10.2f %12.1f %10.2f %s\n", what, duration_s, m.wall_s, m.max_rss_mb,
              base_mb > 0 ? m.max_rss_mb / base_mb : 1.0,
              WIFEXITED(m.status) && WEXITSTATUS(m.status) == 0 ? "" : "FAILED");
  std::fflush(stdout);
}

}  // namespace

int main() {
  use_loopback_profiles();
  std::printf("%-28s %10s %10s %12s %10s\n", "command", "duration s", "wall s", "peak RSS MB",
              "RSS/first");
  std::vector<double> durations{10, 60, 600, 3600};
  if (const char* e = std::getenv("BUSRIDE_BENCH_EXPOSURE"); e && std::string(e) == "1")
    durations.push_back(28800);
  double base = 0;
  for (double d : durations) {
    const auto m = measure({exe, "simulate", "--road", "iso8608", "--speed-kmh", "60", "--seats",
                            "front_passenger,row3", "--duration-s", std::to_string(d), "--rate-hz",
                            "1000", "--out", "-"},
                           "/dev/null");
    if (base == 0) base = m.max_rss_mb;
    row("simulate --out - (1 kHz)", d, m, base);
  }
  const auto dir = std::filesystem::temp_directory_path() /
                   ("busride-bench-memory-" + std::to_string(::getpid()));
  base = 0;
  for (double d : {5.0, 30.0, 60.0}) {
    const auto m =
        measure({exe, "run", "--road", "iso8608", "--speed-kmh", "60", "--seats",
                 "front_passenger,row3", "--duration-s", std::to_string(d), "--rate-hz", "1000",
                 "--dds", "cyclone", "--grant-window", "16", "--timeseries", "--out", dir.string()},
                "/dev/null");
    if (base == 0) base = m.max_rss_mb;
    row("run --timeseries (W 16)", d, m, base);
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return 0;
}
