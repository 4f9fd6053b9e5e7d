#pragma once
// The source study's measurement processing (its §4.7.3, eqs. 4.3 and 4.4): a 4th-order
// Butterworth low-pass — optionally run forward and backward for zero phase — and a moving
// average, for `busride analyze`.
#include <cstddef>
#include <span>
#include <vector>

#include "busride/evaluator/weighting.hpp"

namespace busride::evaluator {

// 4th-order Butterworth low-pass at cutoff_hz (−3 dB), digital by the bilinear transform with
// the cutoff pre-warped, as two cascaded biquads (Q = 0.5412, 1.3066). zero_phase: filtered
// forward, then backward (magnitude squared, −6 dB at the cutoff, no phase lag). Throws
// std::invalid_argument unless 0 < cutoff_hz < fs_hz / 2.
std::vector<double> butterworth_lowpass(std::span<const double> x, double fs_hz, double cutoff_hz,
                                        bool zero_phase = false);

// The two biquads of that low-pass (direct form, a0 = 1), for a filter run sample by sample.
std::vector<biquad> butterworth_lowpass_sections(double fs_hz, double cutoff_hz);

// Centred moving average over `window` samples (odd, ≥ 1); near the ends the window shrinks to
// what is there. Throws std::invalid_argument for an even or zero window.
std::vector<double> moving_average(std::span<const double> x, std::size_t window);

}  // namespace busride::evaluator
