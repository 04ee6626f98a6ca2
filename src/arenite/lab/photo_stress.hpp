// lab/photo_stress.hpp — reflective photo-stress analysis (PSA) of the V-notch test:
// retardation → strain difference → deviator stress → grain force → contact stiffnesses
// k1, k2 and the optical anisotropy index K0 = k1/k2 (Antony et al., §2.1.1.1, Fig. 5).
//
// Promise (SI units; every assumption is spelled out in docs/lab.md):
//   1. principal strain difference in the coating (Dally & Riley, reflection polariscope):
//        ε1 − ε2 = δ/(2 t f)   (δ retardation, t coating thickness, f strain-optic
//        coefficient; the factor 2 is the double pass of the light through the coating);
//   2. deviator stress in the rock under the coating (perfect bonding, plane stress):
//        σ1 − σ2 = E(ε1 − ε2)/(1 + ν);
//   3. dominant-component assumption: at the ⊥ point σ11 ≫ σ22 and at the ∥ point
//      σ22 ≫ σ11, so the component stress there equals the deviator stress magnitude;
//   4. grain force from Mavko's stress–force relation F = σ·A/[C(1 − φ)], with A the grain
//      area chosen by GrainArea (default the sphere surface 4πR², Mavko et al. 2009);
//   5. k1 = slope of F⊥ vs u⊥, k2 = slope of F∥ vs u∥ (least squares, R², 95 % CI);
//   6. K0 = k1/k2 with standard uncertainty by first-order propagation of the two slope
//      standard errors (independent fits), Welch–Satterthwaite effective degrees of freedom
//      and K0 ± t(0.975, ν_eff)·u(K0) as the 95 % interval.
// t, f, E, ν, A, C and φ scale both forces alike, so K0 depends only on the retardations
// and displacements; they do set k1 and k2 themselves (the coating-thickness uncertainty is
// reported as a relative systematic uncertainty of k1 and k2).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "arenite/lab/statistics.hpp"

namespace arenite::lab {

enum class GrainArea {
  SphereSurface,  ///< A = 4πR² = πd²  (Mavko et al. 2009: F = 4πR²σ/[C(1−φ)])
  CrossSection,   ///< A = πR² = πd²/4 (a grain's projected area)
};

struct PhotoStressParameters {
  double coating_thickness_m = 300e-6;
  double coating_thickness_sd_m = 0.0;  ///< for the systematic uncertainty of k1, k2
  double strain_optic_coefficient = 0.06;
  double youngs_modulus_pa = 18.6e9;
  double poisson_ratio = 0.25;
  double porosity = 0.22;
  double coordination_number = 9.0;
  double grain_diameter_m = 80e-6;
  GrainArea grain_area = GrainArea::SphereSurface;
  bool fit_intercept = true;
};

/// The load steps (one entry per step): P/Pu, retardations and grain displacements (SI).
struct PhotoStressSteps {
  std::vector<double> load_fraction;
  std::vector<double> retardation_perp_m;
  std::vector<double> retardation_par_m;
  std::vector<double> displacement_perp_m;
  std::vector<double> displacement_par_m;
};

/// ε1 − ε2 = δ/(2tf).
double principal_strain_difference(double retardation_m, double coating_thickness_m,
                                   double strain_optic_coefficient);
/// σ1 − σ2 = E(ε1 − ε2)/(1 + ν), Pa.
double deviator_stress(double strain_difference, double youngs_modulus_pa, double poisson_ratio);
/// A for grain diameter d.
double grain_area(double grain_diameter_m, GrainArea kind);
/// F = σA/[C(1 − φ)], N.
double mavko_grain_force(double stress_pa, double area_m2, double coordination_number,
                         double porosity);

struct RatioEstimate {
  double value = 0.0;
  double standard_uncertainty = 0.0;
  std::optional<double> effective_dof;  ///< empty when the uncertainty is exactly 0
  double ci95_low = 0.0;
  double ci95_high = 0.0;
};

/// a/b with independent standard uncertainties ua, ub and degrees of freedom (GUM:
/// first-order propagation and Welch–Satterthwaite).
RatioEstimate ratio_with_uncertainty(double a, double ua, double dof_a, double b, double ub,
                                     double dof_b);

struct PhotoStressResult {
  PhotoStressParameters parameters;
  std::vector<double> load_fraction;
  std::vector<double> strain_difference_perp, strain_difference_par;
  std::vector<double> deviator_stress_perp_pa, deviator_stress_par_pa;
  std::vector<double> force_perp_n, force_par_n;
  std::vector<double> displacement_perp_m, displacement_par_m;
  double grain_area_m2 = 0.0;
  LineFit k1_fit;  ///< F⊥ [N] vs u⊥ [m]: slope in N/m
  LineFit k2_fit;  ///< F∥ [N] vs u∥ [m]
  RatioEstimate k0;
  double coating_relative_uncertainty = 0.0;  ///< t_sd/t, applies to k1 and k2 alike
};

/// Runs steps 1–6. Needs ≥ 3 load steps, equal-length columns, non-negative retardations,
/// displacements not all equal at each point, and positive fitted slopes; otherwise throws
/// std::invalid_argument with the reason.
PhotoStressResult reduce_photo_stress(const PhotoStressSteps& steps,
                                      const PhotoStressParameters& parameters);

/// Agreement of two estimates of the same stiffness ratio by the normalised error
/// E_n = |a − b|/√(U_a² + U_b²) with U the 95 % expanded uncertainties (ISO 13528): they
/// agree when E_n ≤ 1. The test is inconclusive (conclusive = false, agree = false) when
/// either estimate's 95 % half-width exceeds the estimate itself: such an interval (a
/// 3-step fit giving K0 in [−8.5, 13.2]) includes zero and agrees with anything.
struct AgreementTest {
  double difference = 0.0;
  double combined_expanded_uncertainty = 0.0;
  double normalized_error = 0.0;
  bool conclusive = true;
  bool agree = false;
};
AgreementTest agreement_test(double a, double expanded_a, double b, double expanded_b);

}  // namespace arenite::lab
