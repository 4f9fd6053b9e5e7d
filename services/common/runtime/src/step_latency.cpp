#include "busride/runtime/step_latency.hpp"

#include <algorithm>
#include <cmath>

namespace busride::runtime {

void step_latency::add(std::int64_t ns) {
  ns = std::max<std::int64_t>(0, ns);
  const auto bin = std::min<std::size_t>(static_cast<std::size_t>(ns / 1000), bin_count - 1);
  ++bins_[bin];
  ++blocks_[bin / block_bins];
  ++count_;
  max_ns_ = std::max(max_ns_, ns);
  sum_ns_ += ns;
}

double step_latency::quantile_us(double q) const {
  if (count_ == 0) return 0.0;
  const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
  const std::uint64_t wanted = std::max<std::uint64_t>(rank, 1);
  std::uint64_t seen = 0;
  std::size_t block = 0;
  while (block < blocks_.size() && seen + blocks_[block] < wanted) seen += blocks_[block++];
  if (block == blocks_.size()) return max_us();
  for (std::size_t b = block * block_bins; b < (block + 1) * block_bins; ++b) {
    seen += bins_[b];
    if (seen >= wanted) return b + 1 == bin_count ? max_us() : static_cast<double>(b) + 0.5;
  }
  return max_us();
}

std::uint64_t step_latency::count_below_us(double us) const {
  if (!(us > 0)) return 0;
  const auto end = std::min<std::size_t>(static_cast<std::size_t>(us), bin_count);
  std::uint64_t n = 0;
  std::size_t b = 0;
  for (; (b + 1) * block_bins <= end; ++b) n += blocks_[b];
  for (std::size_t i = b * block_bins; i < end; ++i) n += bins_[i];
  return n;
}

double step_latency::mean_us() const {
  return count_ == 0 ? 0.0 : static_cast<double>(sum_ns_ / count_) / 1e3;
}

}  // namespace busride::runtime
