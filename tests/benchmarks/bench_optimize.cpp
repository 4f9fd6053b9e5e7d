// `busride optimize` wall time (issue 28): the shipped seat-design study's two seat parameters
// (three scenarios per evaluation, in process), a fixed number of COBYLA evaluations with 1 and 2
// workers, and the fraction of the time spent outside the evaluations (the optimiser, the
// configs written per evaluation, evaluations.csv, best/, summary.json; no report). The travel
// constraint is replaced by modes.body_max_hz <= 2.5, which every build rates.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <map>

#include "busride/optim/optimize.hpp"

namespace orch = busride::orchestration;
namespace fs = std::filesystem;

namespace {

constexpr int evaluations = 12;

struct measurement {
  double wall_s = 0, evaluation_s = 0;
  int evaluations = 0;
};
std::map<int, measurement> g_results;

void BM_Optimize(benchmark::State& state, int workers) {
  const auto st =
      orch::load_study(fs::path(BUSRIDE_CONFIG_DIR) / "studies" / "seat-design.textproto");
  std::vector<orch::design_parameter> params;
  for (const auto& v : st.config.optimization().vary())
    params.push_back(orch::parse_design_parameter(v, "bench"));
  const orch::design_space space(st, params);
  auto executor = orch::make_in_process_executor();
  for (auto _ : state) {
    orch::optimize_options o;
    o.out = fs::temp_directory_path() /
            fmt::format("busride-bench-optimize-{}-{}", ::getpid(), workers);
    fs::remove_all(o.out);
    o.objective = st.config.optimization().objective();
    o.constraints = {"modes.body_max_hz <= 2.5"};
    o.max_evals = evaluations;
    o.workers = workers;
    o.report = false;
    const auto r = orch::run_optimize(st, space, *executor, o);
    g_results[workers] = {r.wall_s, r.evaluation_s, static_cast<int>(r.evaluations.size())};
    state.SetIterationTime(r.wall_s);
    fs::remove_all(o.out);
  }
}

}  // namespace

BENCHMARK_CAPTURE(BM_Optimize, workers_1, 1)
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_Optimize, workers_2, 2)
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kSecond);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::cout << "\nbusride optimize, seat-design (3 scenarios of 6 s per evaluation, in process):\n";
  for (const auto& [w, m] : g_results)
    std::cout << fmt::format(
        "  {} worker(s): {} evaluations in {:.2f} s ({:.3f} s each), {:.1f} % of the time "
        "outside the evaluations\n",
        w, m.evaluations, m.wall_s, m.wall_s / m.evaluations,
        100.0 * (m.wall_s - m.evaluation_s) / m.wall_s);
  if (g_results.count(1) && g_results.count(2))
    std::cout << fmt::format("  speed-up with 2 workers: {:.2f}x\n",
                             g_results[1].wall_s / g_results[2].wall_s);
  return 0;
}
