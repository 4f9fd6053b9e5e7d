#include "busride/evaluator/filters.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace busride::evaluator {
namespace {

void run(const biquad& q, std::vector<double>& x) {
  double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
  // Start at rest on the first sample (no step transient from zero).
  if (!x.empty()) {
    const double dc = (q.b0 + q.b1 + q.b2) / (1 + q.a1 + q.a2);
    x1 = x2 = x.front();
    y1 = y2 = x.front() * dc;
  }
  for (double& v : x) {
    const double y = q.b0 * v + q.b1 * x1 + q.b2 * x2 - q.a1 * y1 - q.a2 * y2;
    x2 = x1, x1 = v, y2 = y1, y1 = y;
    v = y;
  }
}

}  // namespace

std::vector<biquad> butterworth_lowpass_sections(double fs_hz, double cutoff_hz) {
  if (!(cutoff_hz > 0) || !(cutoff_hz < fs_hz / 2))
    throw std::invalid_argument("low-pass cutoff must lie between 0 and half the sample rate (" +
                                std::to_string(fs_hz / 2) + " Hz), got " +
                                std::to_string(cutoff_hz) + " Hz");
  const double k = std::tan(std::numbers::pi * cutoff_hz / fs_hz);
  std::vector<biquad> stages;
  for (int i = 0; i < 2; ++i) {
    // Poles of the 4th-order prototype at angles (2i + 1)π/8 from the negative real axis.
    const double q = 1.0 / (2.0 * std::cos((2 * i + 1) * std::numbers::pi / 8));
    const double norm = 1.0 / (1.0 + k / q + k * k);
    const double b0 = k * k * norm;
    stages.push_back({b0, 2 * b0, b0, 2 * (k * k - 1) * norm, (1 - k / q + k * k) * norm});
  }
  return stages;
}

std::vector<double> butterworth_lowpass(std::span<const double> x, double fs_hz, double cutoff_hz,
                                        bool zero_phase) {
  const auto stages = butterworth_lowpass_sections(fs_hz, cutoff_hz);
  std::vector<double> y(x.begin(), x.end());
  for (const auto& s : stages) run(s, y);
  if (zero_phase) {
    std::reverse(y.begin(), y.end());
    for (const auto& s : stages) run(s, y);
    std::reverse(y.begin(), y.end());
  }
  return y;
}

std::vector<double> moving_average(std::span<const double> x, std::size_t window) {
  if (window == 0 || window % 2 == 0)
    throw std::invalid_argument("moving-average window must be an odd number of samples, got " +
                                std::to_string(window));
  const std::size_t half = window / 2;
  std::vector<double> prefix(x.size() + 1, 0.0);
  for (std::size_t i = 0; i < x.size(); ++i) prefix[i + 1] = prefix[i] + x[i];
  std::vector<double> y(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const std::size_t lo = i >= half ? i - half : 0, hi = std::min(x.size(), i + half + 1);
    y[i] = (prefix[hi] - prefix[lo]) / static_cast<double>(hi - lo);
  }
  return y;
}

}  // namespace busride::evaluator
