// Cost of the in-process chain: 10 s at 1 kHz of the 7-DOF county29 vehicle + 2 occupants,
// integrated with CVODE and with the exact (matrix-exponential) discretisation.
// Figures only; the ratio CVODE/exact is printed by Google Benchmark's side-by-side times.
#include <benchmark/benchmark.h>

#include "busride/chain/chain.hpp"
#include "road.pb.h"

namespace {

busride::common::scenario bench_scenario(busride::linear::integrator method) {
  busride::common::scenario s;
  s.vehicle = "county29";
  s.seat_layout = "county29";
  s.seats = {"front_passenger", "row3"};
  s.speed_kmh = 40.0;
  s.duration_ns = 10 * busride::common::ns_per_second;
  s.step_ns = 1'000'000;
  s.method = method;
  auto* iso = s.road.mutable_iso8608();
  iso->set_road_class("C");
  s.road.set_seed(7);
  return s;
}

void run_chain(benchmark::State& state, busride::linear::integrator method) {
  const auto s = bench_scenario(method);
  for (auto _ : state) {
    auto series = busride::orchestration::run_in_process(s);
    benchmark::DoNotOptimize(series.values.data());
  }
  state.counters["steps"] = static_cast<double>(s.steps());
  // Steps per second of wall time; its inverse is the cost of one 1 ms step.
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(s.steps()),
                                                     benchmark::Counter::kIsIterationInvariantRate);
}

void BM_chain_10s_1kHz_exact(benchmark::State& state) {
  run_chain(state, busride::linear::integrator::exact);
}
void BM_chain_10s_1kHz_cvode(benchmark::State& state) {
  run_chain(state, busride::linear::integrator::cvode);
}

BENCHMARK(BM_chain_10s_1kHz_exact)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_chain_10s_1kHz_cvode)->Unit(benchmark::kMillisecond)->MinTime(1.0);

}  // namespace

BENCHMARK_MAIN();
