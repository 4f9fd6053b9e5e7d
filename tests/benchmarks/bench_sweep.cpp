// Sweep throughput and the default study's wall time.
//
// Prints, side by side, scenarios per minute of one sweep (the default study's grid at 40 and
// 80 km/h: 10 scenarios) run
//   - in process (fork per scenario, the baseline), 1 and 2 workers;
//   - through DDS on a warm pool per worker (issue 32: one set of component processes runs
//     scenario after scenario), 1 and 2 workers;
//   - through DDS with a process set per scenario (`busride run` per scenario, its component
//     processes in the worker's own domain, loopback-only profiles), 1 and 2 workers;
// then the whole default study, 2 workers each, in process and, for Fast DDS and for Cyclone
// DDS, on pools (by default their four stages share one process), on pools whose stages each
// have a process of their own (`sweep --colocate none`) and with a process set per scenario
// (`--pool off`), with each one's ratio to in process (aim, issue 32: the pool within 3x of in
// process) and the per-scenario overhead: the mean set-up time of a scenario (summary.json's
// setup_s: from its start to its first step) and the wall time per scenario and worker beyond
// the in-process run's. DDS rows are skipped while this build lacks `busride run`.
// BUSRIDE_BENCH_QUICK=1 skips the whole default study.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <fmt/format.h>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>

#include "busride/distributed/pool.hpp"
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
  double setup_s = 0, stepping_s = 0;  // means per scenario (summary.json)
};

// executor: in-process, pool (its stages co-located, the default), pool-separate or dds (a
// process set per scenario); vendor: as `sweep --dds` (empty: Fast DDS), with its grant window.
measurement run(const orch::study& st, const std::string& executor, int workers, bool report,
                const std::string& vendor = "") {
  const fs::path out =
      fs::temp_directory_path() /
      fmt::format("busride-bench-sweep-{}-{}{}-{}", ::getpid(), executor, vendor, workers);
  fs::remove_all(out);
  std::unique_ptr<orch::scenario_executor> exec;
  if (executor != "in-process") {
    orch::dds_executor_options d;
    d.busride = busride_exe();
    d.workers = workers;
    d.environment = orch::loopback_dds_environment();
    d.vendor = vendor;
    d.grant_window = orch::default_grant_window(vendor);
    d.separate = executor == "pool-separate";  // `sweep --colocate none`
    exec = executor == "dds" ? orch::make_dds_executor(d) : orch::make_pool_executor(d);
  } else {
    exec = orch::make_in_process_executor();
  }
  orch::sweep_options o;
  o.out = out;
  o.workers = workers;
  o.report = report;
  const auto outcome = orch::run_sweep(st, *exec, o);
  exec.reset();  // a pool's processes end here, outside the figures of the next run
  for (const auto& f : outcome.failures) std::cerr << "failed: " << f << "\n";
  fs::remove_all(out);
  measurement m{outcome.ran, outcome.wall_s, outcome.failed};
  for (const auto& r : outcome.results.results()) {
    m.setup_s += r.setup_s();
    m.stepping_s += r.stepping_s();
  }
  if (outcome.results.results_size() > 0) {
    m.setup_s /= outcome.results.results_size();
    m.stepping_s /= outcome.results.results_size();
  }
  return m;
}

std::map<std::string, measurement> g_results;

void BM_Sweep(benchmark::State& state, std::string executor, int workers) {
  if (executor != "in-process" && !has_run_command()) {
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

// The whole default study with 2 workers on one executor and vendor (the in-process run is the
// baseline).
void BM_DefaultStudy(benchmark::State& state, std::string executor, std::string vendor) {
  if (std::getenv("BUSRIDE_BENCH_QUICK")) {
    state.SkipWithError("BUSRIDE_BENCH_QUICK set");
    return;
  }
  if (executor != "in-process" && !has_run_command()) {
    state.SkipWithError("this build has no `busride run`");
    return;
  }
  const auto st = orch::load_study(orch::default_study_path());
  measurement m;
  for (auto _ : state) m = run(st, executor, 2, true, vendor);
  state.counters["wall_s"] = m.wall_s;
  state.counters["scenarios"] = static_cast<double>(m.scenarios);
  g_results["default study, " + executor + (vendor.empty() ? "" : " " + vendor) + " x2"] = m;
}

BENCHMARK_CAPTURE(BM_Sweep, in_process_1, std::string("in-process"), 1)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Sweep, in_process_2, std::string("in-process"), 2)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Sweep, pool_1, std::string("pool"), 1)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Sweep, pool_2, std::string("pool"), 2)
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
BENCHMARK_CAPTURE(BM_DefaultStudy, in_process, std::string("in-process"), std::string())
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();
#define BUSRIDE_DEFAULT_STUDY(name, executor, vendor)                                  \
  BENCHMARK_CAPTURE(BM_DefaultStudy, name, std::string(executor), std::string(vendor)) \
      ->Iterations(1)                                                                  \
      ->Unit(benchmark::kSecond)                                                       \
      ->UseRealTime();
BUSRIDE_DEFAULT_STUDY(pool_fast, "pool", "fast")
BUSRIDE_DEFAULT_STUDY(pool_separate_fast, "pool-separate", "fast")
BUSRIDE_DEFAULT_STUDY(dds_fast, "dds", "fast")
BUSRIDE_DEFAULT_STUDY(pool_cyclone, "pool", "cyclone")
BUSRIDE_DEFAULT_STUDY(pool_separate_cyclone, "pool-separate", "cyclone")
BUSRIDE_DEFAULT_STUDY(dds_cyclone, "dds", "cyclone")
#undef BUSRIDE_DEFAULT_STUDY

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::cout << "\nSweep throughput (default grid at 40 and 80 km/h, 10 scenarios of 2 seats, 6 s "
               "at 1 kHz; pool = DDS on a warm pool per worker, its stages in one process, "
               "pool-separate = each stage in a process of its own, dds = a process set per "
               "scenario):\n";
  std::cout << fmt::format("  {:<40} {:>9} {:>9} {:>14} {:>13} {:>15}\n", "executor x workers",
                           "scenarios", "wall (s)", "scenarios/min", "setup/scen (s)",
                           "stepping/scen (s)");
  for (const auto& [name, m] : g_results)
    std::cout << fmt::format(
        "  {:<40} {:>9} {:>9.2f} {:>14.1f} {:>13.3f} {:>15.3f}{}\n", name, m.scenarios, m.wall_s,
        m.wall_s > 0 ? 60.0 * static_cast<double>(m.scenarios) / m.wall_s : 0.0, m.setup_s,
        m.stepping_s, m.failed ? fmt::format("  ({} failed)", m.failed) : "");
  const std::string base = "default study, in-process x2";
  if (g_results.count(base)) {
    const auto& in = g_results[base];
    std::cout << fmt::format("Default study, 2 workers: in process {:.2f} s\n", in.wall_s);
    for (const char* v : {"fast", "cyclone"})
      for (const char* e : {"pool", "pool-separate", "dds"}) {
        const auto label = fmt::format("{} {}", e, v);
        const auto key = fmt::format("default study, {} x2", label);
        if (!g_results.count(key)) continue;
        const auto& m = g_results[key];
        // Wall time beyond in process, per scenario and worker: what one scenario costs more.
        const double overhead =
            m.scenarios > 0 ? (m.wall_s - in.wall_s) * 2.0 / static_cast<double>(m.scenarios) : 0.0;
        std::cout << fmt::format(
            "  {:<22} {:>6.2f} s, ratio to in process {:.2f}{}; per scenario: set-up {:.3f} s, "
            "{:.3f} s of wall per worker beyond in process{}\n",
            label, m.wall_s, in.wall_s > 0 ? m.wall_s / in.wall_s : 0.0,
            std::string(e) == "pool"
                ? (m.wall_s <= 3.0 * in.wall_s ? " (aim <= 3: met)" : " (aim <= 3: not met)")
                : "",
            m.setup_s, overhead, m.failed ? fmt::format(" ({} failed)", m.failed) : "");
      }
  }
  return 0;
}
