#include "busride/runtime/step_latency.hpp"

#include <algorithm>
#include <cmath>

namespace busride::runtime {

void step_latency::add(std::int64_t ns) {
  ns = std::max<std::int64_t>(0, ns);
  const auto bin = std::min<std::size_t>(static_cast<std::size_t>(ns / 1000), bin_count - 1);
  ++bins_[bin];
  ++count_;
  max_ns_ = std::max(max_ns_, ns);
  sum_ns_ += ns;
}

double step_latency::quantile_us(double q) const {
  if (count_ == 0) return 0.0;
  const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < bins_.size(); ++b) {
    seen += bins_[b];
    if (seen >= std::max<std::uint64_t>(rank, 1))
      return b + 1 == bin_count ? max_us() : static_cast<double>(b) + 0.5;
  }
  return max_us();
}

double step_latency::mean_us() const {
  return count_ == 0 ? 0.0 : static_cast<double>(sum_ns_ / count_) / 1e3;
}

}  // namespace busride::runtime
