// lab/photo_stress.cpp — PSA reduction: strain-optic law, Mavko force, k1, k2, K0.
#include "arenite/lab/photo_stress.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace arenite::lab {

double principal_strain_difference(double retardation_m, double t, double f) {
  if (!(t > 0.0)) throw std::invalid_argument("coating thickness must be > 0");
  if (!(f > 0.0)) throw std::invalid_argument("strain-optic coefficient must be > 0");
  return retardation_m / (2.0 * t * f);
}

double deviator_stress(double strain_difference, double e, double nu) {
  if (!(e > 0.0)) throw std::invalid_argument("Young's modulus must be > 0");
  if (!(nu > -1.0) || !(nu < 0.5))
    throw std::invalid_argument("Poisson's ratio must be in (-1, 0.5)");
  return e * strain_difference / (1.0 + nu);
}

double grain_area(double d, GrainArea kind) {
  if (!(d > 0.0)) throw std::invalid_argument("grain diameter must be > 0");
  const double r = 0.5 * d;
  return kind == GrainArea::SphereSurface ? 4.0 * std::numbers::pi * r * r
                                          : std::numbers::pi * r * r;
}

double mavko_grain_force(double stress, double area, double c, double phi) {
  if (!(area > 0.0)) throw std::invalid_argument("grain area must be > 0");
  if (!(c > 0.0)) throw std::invalid_argument("coordination number must be > 0");
  if (!(phi >= 0.0) || !(phi < 1.0)) throw std::invalid_argument("porosity must be in [0, 1)");
  return stress * area / (c * (1.0 - phi));
}

RatioEstimate ratio_with_uncertainty(double a, double ua, double dof_a, double b, double ub,
                                     double dof_b) {
  if (b == 0.0) throw std::invalid_argument("ratio_with_uncertainty: denominator is zero");
  RatioEstimate r;
  r.value = a / b;
  // u(a/b)² = (∂/∂a)² ua² + (∂/∂b)² ub² = (ua/b)² + (a ub/b²)²
  const double ca = ua / std::fabs(b);
  const double cb = std::fabs(a) * ub / (b * b);
  r.standard_uncertainty = std::sqrt(ca * ca + cb * cb);
  if (r.standard_uncertainty > 0.0) {
    double denom = 0.0;
    if (ca > 0.0) denom += std::pow(ca, 4) / dof_a;
    if (cb > 0.0) denom += std::pow(cb, 4) / dof_b;
    r.effective_dof = std::pow(r.standard_uncertainty, 4) / denom;
    const double t = student_t_quantile(0.975, *r.effective_dof);
    r.ci95_low = r.value - t * r.standard_uncertainty;
    r.ci95_high = r.value + t * r.standard_uncertainty;
  } else {
    r.ci95_low = r.ci95_high = r.value;
  }
  return r;
}

PhotoStressResult reduce_photo_stress(const PhotoStressSteps& s, const PhotoStressParameters& p) {
  const std::size_t n = s.load_fraction.size();
  if (s.retardation_perp_m.size() != n || s.retardation_par_m.size() != n ||
      s.displacement_perp_m.size() != n || s.displacement_par_m.size() != n) {
    throw std::invalid_argument("photo-stress: the load-step columns differ in length");
  }
  if (n < 3) {
    throw std::invalid_argument(
        fmt::format("photo-stress: {} load steps, at least 3 are needed to fit k1 and k2 with a "
                    "confidence interval",
                    n));
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (s.retardation_perp_m[i] < 0.0 || s.retardation_par_m[i] < 0.0) {
      throw std::invalid_argument(fmt::format(
          "photo-stress: load step {}: retardation is a magnitude and must be >= 0", i + 1));
    }
  }
  PhotoStressResult r;
  r.parameters = p;
  r.load_fraction = s.load_fraction;
  r.displacement_perp_m = s.displacement_perp_m;
  r.displacement_par_m = s.displacement_par_m;
  r.grain_area_m2 = grain_area(p.grain_diameter_m, p.grain_area);
  for (std::size_t i = 0; i < n; ++i) {
    const double d_perp = principal_strain_difference(
        s.retardation_perp_m[i], p.coating_thickness_m, p.strain_optic_coefficient);
    const double d_par = principal_strain_difference(s.retardation_par_m[i], p.coating_thickness_m,
                                                     p.strain_optic_coefficient);
    r.strain_difference_perp.push_back(d_perp);
    r.strain_difference_par.push_back(d_par);
    const double q_perp = deviator_stress(d_perp, p.youngs_modulus_pa, p.poisson_ratio);
    const double q_par = deviator_stress(d_par, p.youngs_modulus_pa, p.poisson_ratio);
    r.deviator_stress_perp_pa.push_back(q_perp);
    r.deviator_stress_par_pa.push_back(q_par);
    // Dominant component: the component stress at each point is the deviator there.
    r.force_perp_n.push_back(
        mavko_grain_force(q_perp, r.grain_area_m2, p.coordination_number, p.porosity));
    r.force_par_n.push_back(
        mavko_grain_force(q_par, r.grain_area_m2, p.coordination_number, p.porosity));
  }
  auto all_equal = [](const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [&](double x) { return x == v.front(); });
  };
  if (all_equal(s.displacement_perp_m) || all_equal(s.displacement_par_m)) {
    throw std::invalid_argument(
        "photo-stress: the grain displacements at a point do not change between load steps; "
        "no slope can be fitted");
  }
  r.k1_fit = fit_line(r.displacement_perp_m, r.force_perp_n, p.fit_intercept);
  r.k2_fit = fit_line(r.displacement_par_m, r.force_par_n, p.fit_intercept);
  if (!(r.k1_fit.slope > 0.0) || !(r.k2_fit.slope > 0.0)) {
    throw std::invalid_argument(fmt::format(
        "photo-stress: fitted stiffness is not positive (k1 = {:.4g} N/m, k2 = {:.4g} N/m): "
        "force must grow with displacement; check the sign of the displacement columns",
        r.k1_fit.slope, r.k2_fit.slope));
  }
  r.k0 = ratio_with_uncertainty(r.k1_fit.slope, r.k1_fit.slope_se, r.k1_fit.dof, r.k2_fit.slope,
                                r.k2_fit.slope_se, r.k2_fit.dof);
  r.coating_relative_uncertainty = p.coating_thickness_sd_m / p.coating_thickness_m;
  return r;
}

AgreementTest agreement_test(double a, double ua, double b, double ub) {
  AgreementTest t;
  t.difference = a - b;
  t.combined_expanded_uncertainty = std::sqrt(ua * ua + ub * ub);
  if (t.combined_expanded_uncertainty > 0.0) {
    t.normalized_error = std::fabs(t.difference) / t.combined_expanded_uncertainty;
    t.agree = t.normalized_error <= 1.0;
  } else {
    t.normalized_error = t.difference == 0.0 ? 0.0 : INFINITY;
    t.agree = t.difference == 0.0;
  }
  t.conclusive = ua <= std::fabs(a) && ub <= std::fabs(b);
  if (!t.conclusive) t.agree = false;
  return t;
}

}  // namespace arenite::lab
