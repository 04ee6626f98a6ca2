// tests/lab/statistics_test.cpp — sample statistics, Student t and line fits against hand
// calculations and published table values; the slope CI is checked for its coverage.
#include "arenite/lab/statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

namespace arenite::lab {
namespace {

TEST(StudentT, QuantilesMatchTables) {
  // Two-sided 95 % critical values (e.g. NIST/SEMATECH e-Handbook, Table 1.3.6.7.2).
  EXPECT_NEAR(student_t_quantile(0.975, 1), 12.706204736, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 2), 4.302652730, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 3), 3.182446305, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 5), 2.570581836, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 10), 2.228138852, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 30), 2.042272456, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 1e7), 1.959963985, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.995, 4), 4.604094871, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.025, 5), -2.570581836, 1e-8);
  EXPECT_EQ(student_t_quantile(0.5, 7), 0.0);
  // Real degrees of freedom (Welch–Satterthwaite) lie between the integer neighbours.
  const double t75 = student_t_quantile(0.975, 7.5);
  EXPECT_LT(t75, student_t_quantile(0.975, 7));
  EXPECT_GT(t75, student_t_quantile(0.975, 8));
  EXPECT_THROW(student_t_quantile(1.0, 3), std::invalid_argument);
  EXPECT_THROW(student_t_quantile(0.9, 0.0), std::invalid_argument);
}

TEST(StudentT, CdfClosedForms) {
  for (double t : {-3.0, -0.5, 0.0, 0.7, 2.0, 10.0}) {
    // ν = 1 is the Cauchy distribution, ν = 2 has F(t) = 1/2 + t/(2√(2 + t²)).
    EXPECT_NEAR(student_t_cdf(t, 1), 0.5 + std::atan(t) / std::numbers::pi, 1e-13);
    EXPECT_NEAR(student_t_cdf(t, 2), 0.5 + t / (2.0 * std::sqrt(2.0 + t * t)), 1e-13);
  }
}

TEST(IncompleteBeta, KnownValues) {
  EXPECT_NEAR(regularized_incomplete_beta(0.3, 1, 1), 0.3, 1e-14);   // uniform
  EXPECT_NEAR(regularized_incomplete_beta(0.3, 2, 1), 0.09, 1e-14);  // x^a
  EXPECT_NEAR(regularized_incomplete_beta(0.3, 1, 3), 1 - std::pow(0.7, 3), 1e-14);
  EXPECT_NEAR(regularized_incomplete_beta(0.5, 5, 5), 0.5, 1e-14);  // symmetry
}

TEST(SampleStats, HandCalculation) {
  const SampleStats s = sample_stats({2, 4, 4, 4, 5, 5, 7, 9});
  EXPECT_EQ(s.n, 8u);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.sd, std::sqrt(32.0 / 7.0), 1e-14);
  EXPECT_NEAR(s.sem, std::sqrt(32.0 / 7.0) / std::sqrt(8.0), 1e-14);
  EXPECT_NEAR(s.ci95_half, 2.364624252 * s.sem, 1e-8);
  EXPECT_EQ(s.min, 2.0);
  EXPECT_EQ(s.max, 9.0);
  const SampleStats one = sample_stats({3.5});
  EXPECT_EQ(one.sd, 0.0);
  EXPECT_EQ(one.ci95_half, 0.0);
  EXPECT_THROW(sample_stats({}), std::invalid_argument);
}

TEST(FitLine, HandCalculationWithIntercept) {
  // x̄ = 2.5, ȳ = 4.75, Sxx = 5, Sxy = 9.5 → b = 1.9, a = 0; SSR = 0.70, SST = 18.75.
  const LineFit f = fit_line({1, 2, 3, 4}, {2, 4, 5, 8});
  EXPECT_NEAR(f.slope, 1.9, 1e-14);
  EXPECT_NEAR(f.intercept, 0.0, 1e-14);
  EXPECT_NEAR(f.r_squared, 1.0 - 0.70 / 18.75, 1e-14);
  EXPECT_NEAR(f.slope_se, std::sqrt(0.35 / 5.0), 1e-14);
  EXPECT_NEAR(f.intercept_se, std::sqrt(0.35 * (0.25 + 6.25 / 5.0)), 1e-14);
  EXPECT_NEAR(f.slope_intercept_cov, -2.5 * 0.35 / 5.0, 1e-14);
  EXPECT_DOUBLE_EQ(f.dof, 2.0);
  EXPECT_NEAR(f.slope_ci95_half, 4.302652730 * std::sqrt(0.07), 1e-8);
}

TEST(FitLine, HandCalculationThroughOrigin) {
  // Σxy = 2+8+15+32 = 57, Σx² = 30 → b = 1.9; residuals 0.1, 0.2, −0.7, 0.4, SSR = 0.7.
  const LineFit f = fit_line({1, 2, 3, 4}, {2, 4, 5, 8}, false);
  EXPECT_NEAR(f.slope, 1.9, 1e-14);
  EXPECT_EQ(f.intercept, 0.0);
  EXPECT_DOUBLE_EQ(f.dof, 3.0);
  EXPECT_NEAR(f.slope_se, std::sqrt(0.7 / 3.0 / 30.0), 1e-14);
  EXPECT_NEAR(f.r_squared, 1.0 - 0.7 / 109.0, 1e-14);
}

TEST(FitLine, RefusesDegenerateInput) {
  EXPECT_THROW(fit_line({1, 2}, {1, 2}), std::invalid_argument);
  EXPECT_THROW(fit_line({1, 1, 1}, {1, 2, 3}), std::invalid_argument);
  EXPECT_THROW(fit_line({1, 2, 3}, {1, 2}), std::invalid_argument);
  EXPECT_THROW(fit_line({1, 2, NAN}, {1, 2, 3}), std::invalid_argument);
}

TEST(FitLine, SlopeConfidenceIntervalCoversTheTruthNinetyFivePercent) {
  // 2000 independent noisy data sets: the 95 % interval must contain the true slope in
  // about 95 % of them (binomial SD ≈ 0.5 %).
  std::mt19937_64 rng(12345);
  std::normal_distribution<double> noise(0.0, 0.3);
  const int trials = 2000;
  int covered = 0;
  for (int k = 0; k < trials; ++k) {
    std::vector<double> x, y;
    for (int i = 0; i < 6; ++i) {
      x.push_back(i * 0.5);
      y.push_back(1.0 + 2.0 * x.back() + noise(rng));
    }
    const LineFit f = fit_line(x, y);
    if (std::fabs(f.slope - 2.0) <= f.slope_ci95_half) ++covered;
  }
  const double rate = static_cast<double>(covered) / trials;
  EXPECT_GT(rate, 0.93);
  EXPECT_LT(rate, 0.97);
}

}  // namespace
}  // namespace arenite::lab
