#pragma once
// Model against measurement over whole records (issue 13, the source study's table of MAE, MSE,
// RMSE, MAPE): both signals on one time grid, optionally aligned in time by cross-correlation,
// then the errors, the correlation and each signal's ISO 2631-1 a_w and VDV side by side.
#include <cstddef>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "busride/evaluator/statistics.hpp"
#include "busride/evaluator/weighting.hpp"

namespace busride::evaluator {

// A uniformly sampled signal: sample i at t0_s + i / fs_hz.
struct sampled_signal {
  std::span<const double> samples;
  double fs_hz = 0;
  double t0_s = 0;
};

// `x` at t0_s + j / fs_hz for j = 0 .. n-1 by linear interpolation; times outside the signal
// throw std::invalid_argument.
std::vector<double> resample_linear(const sampled_signal& x, double fs_hz, double t0_s,
                                    std::size_t n);

// The lag (in samples, |lag| <= max_lag) at which `model` best matches `reference`: the maximum
// of the Pearson correlation of reference[i] with model[i + lag] over their overlap. A positive
// lag means the model runs late; of equally good lags (a periodic signal) the smallest. Throws
// std::invalid_argument when max_lag leaves fewer than two overlapping samples.
long best_lag(std::span<const double> reference, std::span<const double> model, long max_lag);

struct pair_comparison {
  double rate_hz = 0;   // the common rate
  double start_s = 0;   // where the compared reference samples start
  double offset_s = 0;  // how late the model runs (0 without alignment)
  std::size_t samples = 0;
  error_measures errors;  // of the model against the reference (MAPE thresholded, see there)
  // The source study's MAPE (its eq. 4.9): the simulated value as denominator, every sample with
  // a non-zero model value; NaN when none. Blows up near zero crossings: labelled, not preferred.
  double mape_study_percent = 0;
  double r2 = 0;  // coefficient of determination 1 − Σ(ref − model)² / Σ(ref − mean ref)²
  double reference_a_w = 0, model_a_w = 0;  // m/s², weighted with `w`
  double reference_vdv = 0, model_vdv = 0;  // m/s^1.75
  weighting w = weighting::wk;
};

struct compare_options {
  bool align = false;      // find the delay by cross-correlation
  double max_lag_s = 2.0;  // search range of the alignment
  weighting w = weighting::wk;
};

// Both signals on the lower of their two rates over their common time span, aligned when asked,
// then compared. Throws std::invalid_argument when they do not overlap by two samples or more,
// or the common rate is outside what the weighting supports.
pair_comparison compare_signals(const sampled_signal& reference, const sampled_signal& model,
                                const compare_options& options = {});

// The two series exactly as compare_signals compared them (for plots): the reference from
// c.start_s and the model shifted by c.offset_s, on c.rate_hz.
std::pair<std::vector<double>, std::vector<double>> aligned_pair(const sampled_signal& reference,
                                                                 const sampled_signal& model,
                                                                 const pair_comparison& c);

}  // namespace busride::evaluator
