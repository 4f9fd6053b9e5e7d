#pragma once
// Time is integer nanoseconds everywhere (docs/time-and-lockstep.md#time): never accumulate
// floating-point time.
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace busride::common {

using time_ns = std::int64_t;
using step_index = std::int64_t;

inline constexpr time_ns ns_per_second = 1'000'000'000;

// t_k = k·h, exact in integers.
constexpr time_ns step_time(step_index k, time_ns step_ns) {
  return k * step_ns;
}

constexpr double to_seconds(time_ns t) {
  return static_cast<double>(t) / 1e9;
}

// Step length for a sample rate; the rate must divide 1 s into whole nanoseconds.
inline time_ns step_from_rate_hz(double rate_hz) {
  if (!(rate_hz > 0.0) || rate_hz > 1e9)
    throw std::invalid_argument("rate must be in (0, 1e9] Hz, got " + std::to_string(rate_hz));
  const double h = 1e9 / rate_hz;
  const auto h_ns = static_cast<time_ns>(h + 0.5);
  if (h_ns <= 0 || std::abs(static_cast<double>(h_ns) - h) > 1e-6 * h)
    throw std::invalid_argument("rate " + std::to_string(rate_hz) +
                                " Hz does not give a whole number of nanoseconds per step");
  return h_ns;
}

// Number of steps that cover a duration (rounded to the nearest step).
inline step_index steps_in(time_ns duration, time_ns step_ns) {
  return (duration + step_ns / 2) / step_ns;
}

inline time_ns seconds_to_ns(double s) {
  if (!(s >= 0.0) || s > 9.2e9)
    throw std::invalid_argument("duration must be finite, non-negative and below 9.2e9 s, got " +
                                std::to_string(s) + " s");
  return static_cast<time_ns>(s * 1e9 + 0.5);
}

}  // namespace busride::common
