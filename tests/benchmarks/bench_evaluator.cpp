// Evaluation throughput: samples per second per channel for the whole ISO 2631-1 chain
// (weighting filter, r.m.s., VDV, both running r.m.s./MTVV, crest factor) and its parts.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "busride/evaluator/metrics.hpp"
#include "busride/evaluator/spectral.hpp"
#include "busride/evaluator/weighting.hpp"

namespace ev = busride::evaluator;

namespace {
std::vector<double> test_signal(std::size_t n, double fs) {
  std::vector<double> x(n);
  std::uint64_t s = 12345;
  for (std::size_t i = 0; i < n; ++i) {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    const double noise = static_cast<double>(s >> 11) / 9007199254740992.0 - 0.5;
    x[i] = std::sin(2 * M_PI * 5.0 * static_cast<double>(i) / fs) + noise;
  }
  return x;
}
}  // namespace

// Whole chain on one channel of 60 s; the argument is the sample rate.
void bm_evaluate_channel(benchmark::State& state) {
  const double fs = static_cast<double>(state.range(0));
  const auto x = test_signal(static_cast<std::size_t>(60 * fs), fs);
  for (auto _ : state) {
    auto m = ev::evaluate_channel(x, fs, ev::weighting::wk);
    benchmark::DoNotOptimize(m.a_w);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(x.size()));
  state.SetLabel("items/s = samples per second per channel");
}
BENCHMARK(bm_evaluate_channel)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

// The Wk filter alone (4 biquads), for comparison with the whole chain.
void bm_weighting_filter(benchmark::State& state) {
  const double fs = 1000;
  const auto x = test_signal(60000, fs);
  std::vector<double> y(x.size());
  for (auto _ : state) {
    ev::weighting_filter f(ev::weighting::wk, fs);
    f.filter(x, y);
    benchmark::DoNotOptimize(y.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * 60000);
}
BENCHMARK(bm_weighting_filter)->Unit(benchmark::kMillisecond);

// Filter design cost (done once per channel and rate).
void bm_filter_design(benchmark::State& state) {
  for (auto _ : state) {
    ev::weighting_filter f(ev::weighting::wk, 1000.0);
    benchmark::DoNotOptimize(f.sections().data());
  }
}
BENCHMARK(bm_filter_design)->Unit(benchmark::kMicrosecond);

void bm_welch_psd(benchmark::State& state) {
  const double fs = 1000;
  const auto x = test_signal(60000, fs);
  for (auto _ : state) {
    auto p = ev::welch_psd(x, fs);
    benchmark::DoNotOptimize(p.psd.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * 60000);
}
BENCHMARK(bm_welch_psd)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
