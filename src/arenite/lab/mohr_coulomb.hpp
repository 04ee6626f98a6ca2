// lab/mohr_coulomb.hpp — Mohr–Coulomb strength envelope from peak axial stresses at several
// confining pressures (compression positive; Jaeger, Cook & Zimmerman 2007, Fundamentals of Rock
// Mechanics).
//
// Promise: least-squares line σ1 = σc + q·σ3 through the (σ3, σ1,peak) points; then
//   friction angle  φ = asin((q − 1)/(q + 1)),   friction coefficient μ = tan φ,
//   cohesion        c = σc(1 − sin φ)/(2 cos φ) = σc/(2√q),
// with R². Needs ≥ 2 distinct confining pressures; with ≥ 3 points the standard errors of
// σc and q (and their covariance) are propagated to first order into φ, μ and c. A slope
// q ≤ 1 (strength not growing with confinement) has no friction angle: `valid` is false and
// `note` says why; the angle, coefficient and cohesion are then left at 0.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace arenite::lab {

struct MohrCoulombFit {
  std::size_t n = 0;
  double uniaxial_strength_pa = 0.0;  ///< σc, intercept of the σ1–σ3 line
  double slope = 0.0;                 ///< q = (1 + sin φ)/(1 − sin φ)
  double r_squared = 1.0;
  bool valid = false;
  std::string note;
  double friction_angle_deg = 0.0;
  double friction_coefficient = 0.0;  ///< tan φ
  double cohesion_pa = 0.0;
  // Standard errors (n ≥ 3 only).
  std::optional<double> uniaxial_strength_se_pa;
  std::optional<double> slope_se;
  std::optional<double> friction_angle_se_deg;
  std::optional<double> friction_coefficient_se;
  std::optional<double> cohesion_se_pa;
  std::optional<double> dof;
};

/// Throws std::invalid_argument for different lengths, fewer than 2 points, fewer than 2
/// distinct confining pressures, or non-finite values.
MohrCoulombFit fit_mohr_coulomb(const std::vector<double>& confining_pressures_pa,
                                const std::vector<double>& peak_axial_stresses_pa);

}  // namespace arenite::lab
