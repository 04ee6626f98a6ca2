// lab/statistics.cpp — sample statistics, Student t, straight-line least squares.
//
// The incomplete beta function is the continued fraction of Press et al., Numerical Recipes
// (3rd ed., §6.4, evaluated with the modified Lentz method), with the symmetry
// I_x(a,b) = 1 − I_{1−x}(b,a) so the fraction converges fast. Student's t CDF follows from
// P(|T| > t) = I_{ν/(ν+t²)}(ν/2, 1/2) (Abramowitz & Stegun §26.5, §26.7).
#include "arenite/lab/statistics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace arenite::lab {
namespace {

double beta_continued_fraction(double x, double a, double b) {
  constexpr int kMaxIterations = 10000;
  constexpr double kEps = 1e-16;
  constexpr double kTiny = 1e-300;
  const double qab = a + b;
  const double qap = a + 1.0;
  const double qam = a - 1.0;
  double c = 1.0;
  double d = 1.0 - qab * x / qap;
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= kMaxIterations; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1.0) < kEps) return h;
  }
  return h;  // converged to double precision long before this in every tested case
}

}  // namespace

double regularized_incomplete_beta(double x, double a, double b) {
  if (!(a > 0.0) || !(b > 0.0) || !(x >= 0.0) || !(x <= 1.0)) {
    throw std::invalid_argument(
        fmt::format("regularized_incomplete_beta: needs a, b > 0 and 0 <= x <= 1 (got x={}, "
                    "a={}, b={})",
                    x, a, b));
  }
  if (x == 0.0) return 0.0;
  if (x == 1.0) return 1.0;
  const double log_front =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  const double front = std::exp(log_front);
  if (x < (a + 1.0) / (a + b + 2.0)) return front * beta_continued_fraction(x, a, b) / a;
  return 1.0 - front * beta_continued_fraction(1.0 - x, b, a) / b;
}

double student_t_cdf(double t, double dof) {
  if (!(dof > 0.0)) throw std::invalid_argument("student_t_cdf: degrees of freedom must be > 0");
  if (std::isnan(t)) throw std::invalid_argument("student_t_cdf: t is NaN");
  if (std::isinf(t)) return t > 0 ? 1.0 : 0.0;
  const double x = dof / (dof + t * t);
  const double tail = 0.5 * regularized_incomplete_beta(x, 0.5 * dof, 0.5);  // P(T > |t|)
  return t >= 0.0 ? 1.0 - tail : tail;
}

double student_t_quantile(double p, double dof) {
  if (!(p > 0.0) || !(p < 1.0)) throw std::invalid_argument("student_t_quantile: needs 0 < p < 1");
  if (!(dof >= 0.1)) {
    throw std::invalid_argument(
        fmt::format("student_t_quantile: degrees of freedom must be >= 0.1 (got {})", dof));
  }
  if (p == 0.5) return 0.0;
  if (p < 0.5) return -student_t_quantile(1.0 - p, dof);
  // Bracket [0, hi] with cdf(hi) >= p, then bisect: the CDF is monotone, so this cannot fail.
  double lo = 0.0;
  double hi = 1.0;
  while (student_t_cdf(hi, dof) < p) {
    lo = hi;
    hi *= 2.0;
    if (hi > 1e300) return std::numeric_limits<double>::infinity();
  }
  for (int i = 0; i < 200 && hi - lo > 1e-12 * std::max(1.0, hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    if (student_t_cdf(mid, dof) < p) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

SampleStats sample_stats(const std::vector<double>& values) {
  if (values.empty()) throw std::invalid_argument("sample_stats: no values");
  SampleStats s;
  s.n = values.size();
  double sum = 0.0;
  for (double v : values) {
    if (!std::isfinite(v)) throw std::invalid_argument("sample_stats: non-finite value");
    sum += v;
  }
  s.mean = sum / static_cast<double>(s.n);
  s.min = *std::min_element(values.begin(), values.end());
  s.max = *std::max_element(values.begin(), values.end());
  if (s.n > 1) {
    double ss = 0.0;
    for (double v : values) ss += (v - s.mean) * (v - s.mean);
    s.sd = std::sqrt(ss / static_cast<double>(s.n - 1));
    s.sem = s.sd / std::sqrt(static_cast<double>(s.n));
    s.ci95_half = student_t_quantile(0.975, static_cast<double>(s.n - 1)) * s.sem;
  }
  return s;
}

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y, bool with_intercept) {
  if (x.size() != y.size()) {
    throw std::invalid_argument(
        fmt::format("fit_line: {} x values but {} y values", x.size(), y.size()));
  }
  const std::size_t min_points = with_intercept ? 3 : 2;
  if (x.size() < min_points) {
    throw std::invalid_argument(fmt::format(
        "fit_line: {} points, at least {} are needed for a slope with a confidence interval",
        x.size(), min_points));
  }
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
      throw std::invalid_argument(fmt::format("fit_line: point {} is not finite", i + 1));
    }
  }
  LineFit f;
  f.with_intercept = with_intercept;
  f.n = x.size();
  const double n = static_cast<double>(f.n);
  double ssr = 0.0;
  double sst = 0.0;
  if (with_intercept) {
    // Centred sums: stable even when x is far from zero.
    double xm = 0.0;
    double ym = 0.0;
    for (std::size_t i = 0; i < f.n; ++i) {
      xm += x[i];
      ym += y[i];
    }
    xm /= n;
    ym /= n;
    double sxx = 0.0;
    double sxy = 0.0;
    for (std::size_t i = 0; i < f.n; ++i) {
      sxx += (x[i] - xm) * (x[i] - xm);
      sxy += (x[i] - xm) * (y[i] - ym);
      sst += (y[i] - ym) * (y[i] - ym);
    }
    if (!(sxx > 0.0)) throw std::invalid_argument("fit_line: all x values are equal");
    f.slope = sxy / sxx;
    f.intercept = ym - f.slope * xm;
    for (std::size_t i = 0; i < f.n; ++i) {
      const double r = y[i] - f.predict(x[i]);
      ssr += r * r;
    }
    f.dof = n - 2.0;
    const double s2 = ssr / f.dof;
    f.residual_sd = std::sqrt(s2);
    f.slope_se = std::sqrt(s2 / sxx);
    f.intercept_se = std::sqrt(s2 * (1.0 / n + xm * xm / sxx));
    f.slope_intercept_cov = -xm * s2 / sxx;
  } else {
    double sxx = 0.0;
    double sxy = 0.0;
    for (std::size_t i = 0; i < f.n; ++i) {
      sxx += x[i] * x[i];
      sxy += x[i] * y[i];
      sst += y[i] * y[i];
    }
    if (!(sxx > 0.0)) throw std::invalid_argument("fit_line: all x values are zero");
    f.slope = sxy / sxx;
    for (std::size_t i = 0; i < f.n; ++i) {
      const double r = y[i] - f.slope * x[i];
      ssr += r * r;
    }
    f.dof = n - 1.0;
    const double s2 = ssr / f.dof;
    f.residual_sd = std::sqrt(s2);
    f.slope_se = std::sqrt(s2 / sxx);
  }
  f.r_squared = sst > 0.0 ? 1.0 - ssr / sst : 1.0;
  f.slope_ci95_half = student_t_quantile(0.975, f.dof) * f.slope_se;
  return f;
}

}  // namespace arenite::lab
