// lab/mohr_coulomb.cpp — σ1 = σc + q σ3 regression, friction angle and cohesion.
#include "arenite/lab/mohr_coulomb.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>

#include "arenite/lab/statistics.hpp"

namespace arenite::lab {

MohrCoulombFit fit_mohr_coulomb(const std::vector<double>& s3, const std::vector<double>& s1) {
  if (s3.size() != s1.size()) {
    throw std::invalid_argument(fmt::format(
        "Mohr-Coulomb: {} confining pressures but {} peak stresses", s3.size(), s1.size()));
  }
  if (s3.size() < 2) {
    throw std::invalid_argument(
        fmt::format("Mohr-Coulomb: {} test(s), at least 2 are needed", s3.size()));
  }
  std::set<double> distinct;
  for (std::size_t i = 0; i < s3.size(); ++i) {
    if (!std::isfinite(s3[i]) || !std::isfinite(s1[i])) {
      throw std::invalid_argument(fmt::format("Mohr-Coulomb: test {} is not finite", i + 1));
    }
    distinct.insert(s3[i]);
  }
  if (distinct.size() < 2) {
    throw std::invalid_argument(
        "Mohr-Coulomb: at least 2 different confining pressures are needed");
  }
  MohrCoulombFit m;
  m.n = s3.size();
  double q_var = 0.0, sc_var = 0.0, cov = 0.0;
  bool with_errors = false;
  if (m.n >= 3) {
    const LineFit f = fit_line(s3, s1, true);
    m.uniaxial_strength_pa = f.intercept;
    m.slope = f.slope;
    m.r_squared = f.r_squared;
    m.uniaxial_strength_se_pa = f.intercept_se;
    m.slope_se = f.slope_se;
    m.dof = f.dof;
    q_var = f.slope_se * f.slope_se;
    sc_var = f.intercept_se * f.intercept_se;
    cov = f.slope_intercept_cov;
    with_errors = true;
  } else {
    m.slope = (s1[1] - s1[0]) / (s3[1] - s3[0]);
    m.uniaxial_strength_pa = s1[0] - m.slope * s3[0];
    m.r_squared = 1.0;
  }
  const double q = m.slope;
  if (!(q > 1.0)) {
    m.valid = false;
    m.note = fmt::format(
        "slope q = {:.4g} <= 1: peak strength does not grow with confinement, no friction "
        "angle",
        q);
    return m;
  }
  if (!(m.uniaxial_strength_pa > 0.0)) {
    m.valid = false;
    m.note = fmt::format("intercept sigma_c = {:.4g} MPa <= 0: no positive cohesion",
                         m.uniaxial_strength_pa / 1e6);
    return m;
  }
  m.valid = true;
  const double sin_phi = (q - 1.0) / (q + 1.0);
  const double phi = std::asin(sin_phi);
  m.friction_angle_deg = phi * 180.0 / std::numbers::pi;
  m.friction_coefficient = std::tan(phi);
  m.cohesion_pa = m.uniaxial_strength_pa * (1.0 - sin_phi) / (2.0 * std::cos(phi));
  if (with_errors) {
    // dφ/dq = 1/((q+1)√q); dc/dσc = 1/(2√q); dc/dq = −σc/(4 q^{3/2}); dμ/dφ = sec²φ.
    const double dphi_dq = 1.0 / ((q + 1.0) * std::sqrt(q));
    const double phi_se = dphi_dq * std::sqrt(q_var);
    m.friction_angle_se_deg = phi_se * 180.0 / std::numbers::pi;
    m.friction_coefficient_se = phi_se / (std::cos(phi) * std::cos(phi));
    const double dc_dsc = 1.0 / (2.0 * std::sqrt(q));
    const double dc_dq = -m.uniaxial_strength_pa / (4.0 * std::pow(q, 1.5));
    const double c_var =
        dc_dsc * dc_dsc * sc_var + dc_dq * dc_dq * q_var + 2.0 * dc_dsc * dc_dq * cov;
    m.cohesion_se_pa = std::sqrt(std::max(0.0, c_var));
  }
  return m;
}

}  // namespace arenite::lab
