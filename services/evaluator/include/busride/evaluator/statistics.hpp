#pragma once
// Correlation matrix of several series and model-vs-measurement error measures.
#include <cstddef>
#include <span>
#include <vector>

namespace busride::evaluator {

// Pearson correlation of x and y (same length >= 2). A constant series has no defined
// correlation: the result is NaN then, and callers print it as such (never silently 0).
double correlation(std::span<const double> x, std::span<const double> y);

// Symmetric matrix of Pearson correlations, row-major, series.size()^2 entries; diagonal 1
// (NaN for a constant series). Throws std::invalid_argument when lengths differ.
std::vector<double> correlation_matrix(const std::vector<std::span<const double>>& series);

struct error_measures {
  double mae = 0, mse = 0, rmse = 0;
  // MAPE in percent over the samples where |reference| > mape_floor only: a relative error near a
  // zero crossing is meaningless and would blow up. mape_samples counts the samples used; MAPE is
  // NaN when none qualifies.
  double mape_percent = 0;
  std::size_t mape_samples = 0;
  double mape_floor = 0;
  double correlation = 0;
  std::size_t samples = 0;
};

// Errors of `model` against `reference` (same length >= 2). mape_floor_fraction sets the guard as
// a fraction of max |reference| (default 5 %).
error_measures compare_series(std::span<const double> model, std::span<const double> reference,
                              double mape_floor_fraction = 0.05);

}  // namespace busride::evaluator
