// lab/statistics.hpp — the small statistics the lab reductions need.
//
// Promise: sample statistics (mean, sample SD with n−1, standard error, 95 % confidence
// interval of the mean), the Student t distribution (CDF from the regularized incomplete
// beta function, quantile by bracketed bisection to 1e-12 — valid for any real degrees of
// freedom ≥ 0.1, so Welch–Satterthwaite effective degrees of freedom work), and ordinary
// least-squares straight-line fits y = a + b·x (or y = b·x through the origin) with R²,
// standard errors, the slope–intercept covariance and the 95 % confidence interval of the
// slope. Impossible calls (too few points, all x equal) throw std::invalid_argument; the
// lab-data layer checks its inputs first and turns such cases into InputError with the file
// named.
#pragma once

#include <cstddef>
#include <vector>

namespace arenite::lab {

/// Mean ± SD of a set of measurements (one per sample).
struct SampleStats {
  std::size_t n = 0;
  double mean = 0.0;
  double sd = 0.0;         ///< sample standard deviation (n − 1); 0 for n = 1
  double sem = 0.0;        ///< standard error of the mean, sd/√n; 0 for n = 1
  double ci95_half = 0.0;  ///< t(0.975, n−1)·sem; 0 for n = 1 (no interval from one value)
  double min = 0.0;
  double max = 0.0;
};

/// Throws std::invalid_argument for an empty vector or a non-finite value.
SampleStats sample_stats(const std::vector<double>& values);

/// P(T ≤ t) for Student's t with `dof` (> 0, real) degrees of freedom.
double student_t_cdf(double t, double dof);
/// The t with P(T ≤ t) = p, for 0 < p < 1 and dof > 0 (e.g. p = 0.975: two-sided 95 %).
double student_t_quantile(double p, double dof);
/// Regularized incomplete beta I_x(a, b), a, b > 0, 0 ≤ x ≤ 1 (continued fraction).
double regularized_incomplete_beta(double x, double a, double b);

/// Least-squares straight line through (x, y).
struct LineFit {
  bool with_intercept = true;
  std::size_t n = 0;
  double slope = 0.0;
  double intercept = 0.0;     ///< 0 when fitted through the origin
  double slope_se = 0.0;      ///< standard error of the slope
  double intercept_se = 0.0;  ///< 0 when fitted through the origin
  double slope_intercept_cov = 0.0;
  double residual_sd = 0.0;      ///< √(SSR/dof)
  double dof = 0.0;              ///< n − 2 with intercept, n − 1 through the origin
  double r_squared = 0.0;        ///< see fit_line
  double slope_ci95_half = 0.0;  ///< t(0.975, dof)·slope_se
  double predict(double x) const { return intercept + slope * x; }
};

/// Fits y = a + b·x (with_intercept) or y = b·x. Needs ≥ 3 points (so that a confidence
/// interval exists with an intercept; 2 through the origin) and x not all equal.
/// R² = 1 − SSR/SST with SST = Σ(y − ȳ)² with an intercept; through the origin the
/// uncentred R² = 1 − SSR/Σy² (the usual convention for a regression without constant).
/// A perfect fit gives slope_se = 0 and R² = 1.
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y,
                 bool with_intercept = true);

}  // namespace arenite::lab
