// Sweep throughput and the default study's wall time.
//
// Prints, side by side, scenarios per minute of one sweep (the default study's grid at 40 and
// 80 km/h: 10 scenarios) run
//   - in process (fork per scenario, the baseline), 1 and 2 workers;
//   - through DDS (`busride run` per scenario, its component processes in the worker's own
//     domain, loopback-only profiles), 1 and 2 workers;
// then the whole default study in process and through DDS, 2 workers each (aim, issue 9: through
// DDS in 30 s on this 2-core machine). DDS rows are skipped while this build lacks `busride run`.
// BUSRIDE_BENCH_QUICK=1 skips the whole default study.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <fmt/format.h>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>

#include "busride/farm/sweep.hpp"

namespace orch = busride::orchestration;
namespace fs = std::filesystem;

namespace {

fs::path busride_exe() {
  return fs::path(BUSRIDE_BINARY_DIR) / "orchestrator" / "busride";
}

bool has_run_command() {
  const std::string cmd = busride_exe().string() + " run --help > /dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

orch::study subset(const orch::study& full, const std::vector<double>& speeds) {
  orch::study st = full;
  st.scenarios.clear();
  for (const auto& c : full.scenarios)
    if (c.sweep == "grid" &&
        std::find(speeds.begin(), speeds.end(), c.spec.speed_kmh) != speeds.end())
      st.scenarios.push_back(c);
  return st;
}

struct measurement {
  std::size_t scenarios = 0;
  double wall_s = 0;
  std::size_t failed = 0;
};

measurement run(const orch::study& st, const std::string& executor, int workers, bool report) {
  const fs::path out = fs::temp_directory_path() /
                       fmt::format("busride-bench-sweep-{}-{}-{}", ::getpid(), executor, workers);
  fs::remove_all(out);
  std::unique_ptr<orch::scenario_executor> exec;
  if (executor == "dds") {
    orch::dds_executor_options d;
    d.busride = busride_exe();
    d.workers = workers;
    d.environment = orch::loopback_dds_environment();
    exec = orch::make_dds_executor(d);
  } else {
    exec = orch::make_in_process_executor();
  }
  orch::sweep_options o;
  o.out = out;
  o.workers = workers;
  o.report = report;
  const auto outcome = orch::run_sweep(st, *exec, o);
  for (const auto& f : outcome.failures) std::cerr << "failed: " << f << "\n";
  fs::remove_all(out);
  return {outcome.ran, outcome.wall_s, outcome.failed};
}

std::map<std::string, measurement> g_results;

void BM_Sweep(benchmark::State& state, std::string executor, int workers) {
  if (executor == "dds" && !has_run_command()) {
    state.SkipWithError("this build has no `busride run`");
    return;
  }
  const auto full = orch::load_study(orch::default_study_path());
  const auto st = subset(full, {40.0, 80.0});
  measurement m;
  for (auto _ : state) m = run(st, executor, workers, false);
  state.counters["scenarios"] = static_cast<double>(m.scenarios);
  state.counters["scenarios_per_min"] = 60.0 * static_cast<double>(m.scenarios) / m.wall_s;
  state.counters["failed"] = static_cast<double>(m.failed);
  g_results[fmt::format("{} x{}", executor, workers)] = m;
}

// The whole default study with 2 workers on one executor (the in-process run is the baseline).
void BM_DefaultStudy(benchmark::State& state, std::string executor) {
  if (std::getenv("BUSRIDE_BENCH_QUICK")) {
    state.SkipWithError("BUSRIDE_BENCH_QUICK set");
    return;
  }
  if (executor == "dds" && !has_run_command()) {
    state.SkipWithError("this build has no `busride run`");
    return;
  }
  const auto st = orch::load_study(orch::default_study_path());
  measurement m;
  for (auto _ : state) m = run(st, executor, 2, true);
  state.counters["wall_s"] = m.wall_s;
  state.counters["scenarios"] = static_cast<double>(m.scenarios);
  g_results["default study, " + executor + " x2"] = m;
}

BENCHMARK_CAPTURE(BM_Sweep, in_process_1, std::string("in-process"), 1)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Sweep, in_process_2, std::string("in-process"), 2)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Sweep, dds_1, std::string("dds"), 1)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Sweep, dds_2, std::string("dds"), 2)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_DefaultStudy, in_process, std::string("in-process"))
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_DefaultStudy, dds, std::string("dds"))
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::cout << "\nSweep throughput (default grid at 40 and 80 km/h, 10 scenarios of 2 seats, 6 s "
               "at 1 kHz):\n";
  std::cout << fmt::format("  {:<26} {:>10} {:>12} {:>16}\n", "executor x workers", "scenarios",
                           "wall (s)", "scenarios/min");
  for (const auto& [name, m] : g_results)
    std::cout << fmt::format(
        "  {:<26} {:>10} {:>12.2f} {:>16.1f}{}\n", name, m.scenarios, m.wall_s,
        m.wall_s > 0 ? 60.0 * static_cast<double>(m.scenarios) / m.wall_s : 0.0,
        m.failed ? fmt::format("  ({} failed)", m.failed) : "");
  if (g_results.count("default study, dds x2") && g_results.count("default study, in-process x2")) {
    const double dds = g_results["default study, dds x2"].wall_s;
    const double inproc = g_results["default study, in-process x2"].wall_s;
    std::cout << fmt::format(
        "Default study, 2 workers: through DDS {:.1f} s, in process {:.1f} s (ratio {:.1f}; aim "
        "30 s through DDS: {})\n",
        dds, inproc, inproc > 0 ? dds / inproc : 0.0, dds <= 30.0 ? "met" : "not met");
  }
  return 0;
}
