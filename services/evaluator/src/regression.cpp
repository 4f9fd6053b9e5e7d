#include "busride/evaluator/regression.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>

namespace busride::evaluator {

regression_result least_squares(std::span<const double> y,
                                const std::vector<std::span<const double>>& regressors,
                                const std::vector<std::string>& names) {
  const auto n = y.size();
  const auto p = regressors.size() + 1;
  if (names.size() != regressors.size())
    throw std::invalid_argument("least_squares: one name per regressor");
  if (n < p + 1)
    throw std::invalid_argument("least_squares: " + std::to_string(n) + " samples for " +
                                std::to_string(p) + " terms");
  Eigen::MatrixXd X(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(p));
  Eigen::VectorXd Y(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(y[i])) throw std::invalid_argument("least_squares: y is not finite");
    Y(static_cast<Eigen::Index>(i)) = y[i];
    X(static_cast<Eigen::Index>(i), 0) = 1.0;
  }
  for (std::size_t j = 0; j < regressors.size(); ++j) {
    if (regressors[j].size() != n)
      throw std::invalid_argument("least_squares: '" + names[j] + "' has " +
                                  std::to_string(regressors[j].size()) + " samples, y has " +
                                  std::to_string(n));
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(regressors[j][i]))
        throw std::invalid_argument("least_squares: '" + names[j] + "' is not finite");
      X(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j + 1)) = regressors[j][i];
    }
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(X);
  if (qr.rank() < static_cast<Eigen::Index>(p)) {
    std::string list;
    for (const auto& s : names) list += (list.empty() ? "" : ", ") + s;
    throw std::invalid_argument("least_squares: the regressors (" + list +
                                ") and the intercept are collinear");
  }
  const Eigen::VectorXd b = qr.solve(Y);
  const Eigen::VectorXd residual = Y - X * b;
  const double rss = residual.squaredNorm();
  const double mean = Y.mean();
  const double tss = (Y.array() - mean).square().sum();
  regression_result r;
  r.samples = n;
  const double dof = static_cast<double>(n - p);
  r.residual_std = std::sqrt(rss / dof);
  r.r2 = tss > 0 ? 1.0 - rss / tss : 1.0;
  r.adjusted_r2 = 1.0 - (1.0 - r.r2) * static_cast<double>(n - 1) / dof;
  // Var(b) = σ² (XᵀX)⁻¹.
  const Eigen::MatrixXd cov = (rss / dof) * (X.transpose() * X).inverse();
  for (std::size_t j = 0; j < p; ++j)
    r.terms.push_back({j == 0 ? "intercept" : names[j - 1], b(static_cast<Eigen::Index>(j)),
                       std::sqrt(cov(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(j)))});
  return r;
}

}  // namespace busride::evaluator
