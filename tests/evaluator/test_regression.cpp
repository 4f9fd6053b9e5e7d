// Least squares against constructed signals whose coefficients, standard errors and R² are known
// in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "busride/evaluator/regression.hpp"

namespace busride::evaluator {
namespace {

TEST(Regression, OrthogonalSignalsGiveTheClosedFormCoefficientsErrorsAndR2) {
  // y = 2 + 0.5 x1 − 1.5 x2 + e, with x1, x2, e sines of 3, 3 (cosine) and 17 Hz over 10 whole
  // seconds: mutually orthogonal, so b is exact, RSS = Σe² = n·0.1²/2, Var(b1) = σ² / Σx1².
  const std::size_t n = 10000;
  std::vector<double> x1(n), x2(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / 1000.0;
    x1[i] = std::sin(2 * std::numbers::pi * 3 * t);
    x2[i] = std::cos(2 * std::numbers::pi * 3 * t);
    y[i] = 2 + 0.5 * x1[i] - 1.5 * x2[i] + 0.1 * std::sin(2 * std::numbers::pi * 17 * t);
  }
  const auto r = least_squares(y, {x1, x2}, {"x1", "x2"});
  ASSERT_EQ(r.terms.size(), 3u);
  EXPECT_EQ(r.terms[0].name, "intercept");
  EXPECT_NEAR(r.terms[0].coefficient, 2.0, 1e-10);
  EXPECT_NEAR(r.terms[1].coefficient, 0.5, 1e-10);
  EXPECT_NEAR(r.terms[2].coefficient, -1.5, 1e-10);
  const double sigma2 = (n * 0.01 / 2) / static_cast<double>(n - 3);
  EXPECT_NEAR(r.terms[1].standard_error, std::sqrt(sigma2 / (n / 2.0)), 1e-9);
  EXPECT_NEAR(r.terms[0].standard_error, std::sqrt(sigma2 / n), 1e-9);
  const double var_y = (0.25 + 2.25) / 2 + 0.01 / 2;
  EXPECT_NEAR(r.r2, 1 - (0.01 / 2) / var_y, 1e-9);
  EXPECT_LT(r.adjusted_r2, r.r2);
  EXPECT_NEAR(r.residual_std, std::sqrt(sigma2), 1e-12);
}

TEST(Regression, CollinearRegressorsAreNamed) {
  std::vector<double> x(100), twice(100), y(100);
  for (int i = 0; i < 100; ++i) x[i] = i, twice[i] = 2.0 * i, y[i] = std::sin(i);
  try {
    least_squares(y, {x, twice}, {"speed", "double speed"});
    FAIL() << "collinear regressors must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("speed, double speed"), std::string::npos) << e.what();
  }
  EXPECT_THROW(least_squares(y, {std::vector<double>(99, 1.0)}, {"short"}), std::invalid_argument);
}

}  // namespace
}  // namespace busride::evaluator
