#pragma once
// Step latency of a lockstep run, as the orchestrator sees it: from the moment a grant is written
// to the moment every component that bounds the grant has reported the granted step. Kept as a
// histogram of 1 µs bins up to 1 s (plus the exact maximum), so percentiles are exact to 1 µs
// and memory does not grow with the run (an 8-hour run has 28.8 million steps).
#include <array>
#include <cstdint>
#include <vector>

namespace busride::runtime {

class step_latency {
 public:
  step_latency() : bins_(bin_count, 0), blocks_(bin_count / block_bins, 0) {}
  // One step's latency in nanoseconds (negative values count as 0).
  void add(std::int64_t ns);
  std::uint64_t count() const { return count_; }
  // The q-quantile (0 < q ≤ 1) in microseconds, to the bin (1 µs); 0 without samples. Latencies
  // beyond the last bin are counted there and reported as the maximum.
  double quantile_us(double q) const;
  double max_us() const { return static_cast<double>(max_ns_) / 1e3; }
  double mean_us() const;
  // Latencies below `us` microseconds, to the bin (a live view's histogram, busride run
  // --monitor: a few thousand additions, so it can be asked for on the stepping thread).
  std::uint64_t count_below_us(double us) const;

 private:
  static constexpr std::size_t bin_count = 1'000'000;  // 1 µs bins: 0 .. 1 s
  std::vector<std::uint32_t> bins_;
  // Counts of 1000 bins each (1 ms): a quantile walks these, then one block's bins, instead of
  // all 10^6 bins, so a running run can report its percentiles cheaply.
  static constexpr std::size_t block_bins = 1000;
  std::vector<std::uint64_t> blocks_;
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
  long double sum_ns_ = 0;
};

// Its p50, p99, max (µs) and count into a summary message with those fields (config::
// LatencySummary; a template so that the runtime does not depend on the schema).
template <class summary>
void fill_latency(summary& out, const step_latency& l) {
  out.set_p50_us(l.quantile_us(0.50));
  out.set_p99_us(l.quantile_us(0.99));
  out.set_max_us(l.max_us());
  out.set_count(l.count());
}

}  // namespace busride::runtime
