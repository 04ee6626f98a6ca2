// tests/lab/photo_stress_test.cpp — the PSA chain (strain-optic law, deviator stress, Mavko
// force) against hand calculations; k1, k2, K0 recovered from synthetic data built with the
// paper's k1 = 6 MN/m, k2 = 2.4 MN/m; the K0 interval checked for coverage.
#include "arenite/lab/photo_stress.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

namespace arenite::lab {
namespace {

TEST(PhotoStress, StrainOpticLawAndDeviatorByHand) {
  // δ = 100 nm, t = 300 µm, f = 0.06: ε1 − ε2 = 1e-7/(2·3e-4·0.06) = 1e-7/3.6e-5.
  const double de = principal_strain_difference(100e-9, 300e-6, 0.06);
  EXPECT_NEAR(de, 1.0e-7 / 3.6e-5, 1e-18);
  // σ1 − σ2 = 18.6e9·de/1.25
  EXPECT_NEAR(deviator_stress(de, 18.6e9, 0.25), 18.6e9 * de / 1.25, 1e-6);
  EXPECT_THROW(principal_strain_difference(1e-7, 0.0, 0.06), std::invalid_argument);
  EXPECT_THROW(deviator_stress(1e-3, 18.6e9, 0.5), std::invalid_argument);
}

TEST(PhotoStress, MavkoForceByHand) {
  // d = 80 µm: sphere surface πd² = 2.0106e-8 m², cross-section πd²/4.
  EXPECT_NEAR(grain_area(80e-6, GrainArea::SphereSurface), std::numbers::pi * 6.4e-9, 1e-22);
  EXPECT_NEAR(grain_area(80e-6, GrainArea::CrossSection), std::numbers::pi * 1.6e-9, 1e-22);
  // F = σA/[C(1−φ)] = 10 MPa · 2e-8 m² / (9 · 0.78)
  EXPECT_NEAR(mavko_grain_force(10e6, 2e-8, 9.0, 0.22), 0.2 / 7.02, 1e-15);
  EXPECT_THROW(mavko_grain_force(10e6, 2e-8, 9.0, 1.0), std::invalid_argument);
  EXPECT_THROW(mavko_grain_force(10e6, 2e-8, 0.0, 0.2), std::invalid_argument);
}

TEST(PhotoStress, RatioUncertaintyByHand) {
  // a = 6 ± 0.3 (dof 8), b = 2.4 ± 0.12 (dof 8): both 5 % → u = 2.5·√2·0.05,
  // ν_eff = u⁴/(2 (2.5·0.05)⁴/8) = 4·8/2 = 16.
  const RatioEstimate r = ratio_with_uncertainty(6.0, 0.3, 8, 2.4, 0.12, 8);
  EXPECT_NEAR(r.value, 2.5, 1e-15);
  EXPECT_NEAR(r.standard_uncertainty, 2.5 * std::sqrt(2.0) * 0.05, 1e-14);
  ASSERT_TRUE(r.effective_dof.has_value());
  EXPECT_NEAR(*r.effective_dof, 16.0, 1e-9);
  EXPECT_NEAR(r.ci95_high - r.value, 2.119905299 * r.standard_uncertainty, 1e-8);
  const RatioEstimate exact = ratio_with_uncertainty(6.0, 0.0, 8, 2.4, 0.0, 8);
  EXPECT_FALSE(exact.effective_dof.has_value());
  EXPECT_EQ(exact.ci95_low, exact.ci95_high);
}

// Synthetic PSA load steps: forces rising with the load fraction, displacements u = F/k
// (+ noise), retardations from the inverted chain δ = 2tf(1+ν)/E · C(1−φ)F/A (+ noise).
PhotoStressSteps synthetic_steps(const PhotoStressParameters& p, double k1, double k2, int n_steps,
                                 double force_noise_rel, double disp_noise_m,
                                 std::mt19937_64* rng) {
  PhotoStressSteps s;
  const double area = grain_area(p.grain_diameter_m, p.grain_area);
  const double per_force = 2.0 * p.coating_thickness_m * p.strain_optic_coefficient *
                           (1.0 + p.poisson_ratio) / p.youngs_modulus_pa * p.coordination_number *
                           (1.0 - p.porosity) / area;
  std::normal_distribution<double> unit(0.0, 1.0);
  for (int i = 1; i <= n_steps; ++i) {
    const double lf = 0.05 * i;
    const double f_perp = 0.12 * lf / 0.5;  // N: about 0.12 N at half the failure load
    const double f_par = 0.6 * f_perp;
    auto noisy = [&](double v, double rel) { return rng ? v * (1.0 + rel * unit(*rng)) : v; };
    s.load_fraction.push_back(lf);
    s.retardation_perp_m.push_back(noisy(f_perp, force_noise_rel) * per_force);
    s.retardation_par_m.push_back(noisy(f_par, force_noise_rel) * per_force);
    s.displacement_perp_m.push_back(f_perp / k1 + (rng ? disp_noise_m * unit(*rng) : 0.0));
    s.displacement_par_m.push_back(f_par / k2 + (rng ? disp_noise_m * unit(*rng) : 0.0));
  }
  return s;
}

TEST(PhotoStress, RecoversPaperStiffnessesFromNoiselessData) {
  PhotoStressParameters p;  // paper: t = 300 µm, f = 0.06, E = 18.6 GPa, ν = 0.25, C = 9, φ = 0.22
  for (bool intercept : {true, false}) {
    for (GrainArea area : {GrainArea::SphereSurface, GrainArea::CrossSection}) {
      p.fit_intercept = intercept;
      p.grain_area = area;
      const PhotoStressResult r =
          reduce_photo_stress(synthetic_steps(p, 6e6, 2.4e6, 10, 0, 0, nullptr), p);
      EXPECT_NEAR(r.k1_fit.slope / 6e6, 1.0, 1e-9);
      EXPECT_NEAR(r.k2_fit.slope / 2.4e6, 1.0, 1e-9);
      EXPECT_NEAR(r.k0.value, 2.5, 1e-9);
      EXPECT_NEAR(r.k1_fit.r_squared, 1.0, 1e-9);
      EXPECT_LT(r.k0.standard_uncertainty, 1e-8);
    }
  }
}

TEST(PhotoStress, NoisyDataRecoveredWithinOwnConfidenceInterval) {
  PhotoStressParameters p;
  std::mt19937_64 rng(20240611);
  const PhotoStressResult r =
      reduce_photo_stress(synthetic_steps(p, 6e6, 2.4e6, 10, 0.03, 0.3e-9, &rng), p);
  EXPECT_LE(std::fabs(r.k1_fit.slope - 6e6), r.k1_fit.slope_ci95_half);
  EXPECT_LE(std::fabs(r.k2_fit.slope - 2.4e6), r.k2_fit.slope_ci95_half);
  EXPECT_LE(r.k0.ci95_low, 2.5);
  EXPECT_GE(r.k0.ci95_high, 2.5);
  EXPECT_GT(r.k1_fit.r_squared, 0.95);
  EXPECT_GT(r.k0.standard_uncertainty, 0.0);
}

TEST(PhotoStress, K0IntervalCoverage) {
  // Over many noisy data sets the K0 interval (delta method + Welch–Satterthwaite) must
  // contain 2.5 close to 95 % of the time; the delta method is approximate, so allow 92–98 %.
  PhotoStressParameters p;
  std::mt19937_64 rng(7);
  const int trials = 1000;
  int covered = 0;
  for (int k = 0; k < trials; ++k) {
    const PhotoStressResult r =
        reduce_photo_stress(synthetic_steps(p, 6e6, 2.4e6, 10, 0.02, 0.2e-9, &rng), p);
    if (r.k0.ci95_low <= 2.5 && 2.5 <= r.k0.ci95_high) ++covered;
  }
  const double rate = static_cast<double>(covered) / trials;
  EXPECT_GT(rate, 0.92);
  EXPECT_LT(rate, 0.98);
}

TEST(PhotoStress, RefusesTooFewStepsAndBadData) {
  PhotoStressParameters p;
  PhotoStressSteps two = synthetic_steps(p, 6e6, 2.4e6, 2, 0, 0, nullptr);
  EXPECT_THROW(reduce_photo_stress(two, p), std::invalid_argument);
  PhotoStressSteps neg = synthetic_steps(p, 6e6, 2.4e6, 5, 0, 0, nullptr);
  neg.retardation_perp_m[2] = -1e-9;
  EXPECT_THROW(reduce_photo_stress(neg, p), std::invalid_argument);
  PhotoStressSteps reversed = synthetic_steps(p, 6e6, 2.4e6, 5, 0, 0, nullptr);
  for (double& u : reversed.displacement_par_m) u = -u;
  EXPECT_THROW(reduce_photo_stress(reversed, p), std::invalid_argument);
  PhotoStressSteps flat = synthetic_steps(p, 6e6, 2.4e6, 5, 0, 0, nullptr);
  for (double& u : flat.displacement_perp_m) u = 1e-9;
  EXPECT_THROW(reduce_photo_stress(flat, p), std::invalid_argument);
}

TEST(PhotoStress, AgreementByNormalisedError) {
  const AgreementTest a = agreement_test(2.5, 0.3, 2.45, 0.2);
  EXPECT_NEAR(a.normalized_error, 0.05 / std::sqrt(0.13), 1e-14);
  EXPECT_TRUE(a.agree);
  EXPECT_FALSE(agreement_test(3.5, 0.3, 2.45, 0.2).agree);
}

}  // namespace
}  // namespace arenite::lab
