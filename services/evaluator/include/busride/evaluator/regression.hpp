#pragma once
// Ordinary least squares with an intercept (issue 13, the source study's regression equations
// with R², its table 3.9): coefficients, their standard errors and the coefficient of
// determination.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace busride::evaluator {

struct regression_term {
  std::string name;  // "intercept" or the regressor's name
  double coefficient = 0;
  double standard_error = 0;
};

struct regression_result {
  std::vector<regression_term> terms;  // intercept first, then the regressors in order
  double r2 = 0;
  double adjusted_r2 = 0;
  double residual_std = 0;  // √(RSS / (n − p))
  std::size_t samples = 0;
};

// y ≈ b0 + Σ b_i x_i. Throws std::invalid_argument for series of different lengths, fewer
// samples than terms + 1, a non-finite value, or regressors that are collinear (naming them).
regression_result least_squares(std::span<const double> y,
                                const std::vector<std::span<const double>>& regressors,
                                const std::vector<std::string>& names);

}  // namespace busride::evaluator
