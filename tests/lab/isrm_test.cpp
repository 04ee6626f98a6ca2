// tests/lab/isrm_test.cpp — ISRM curve reduction on curves whose answers are known by hand.
#include "arenite/lab/isrm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace arenite::lab {
namespace {

TEST(Isrm, LinearCurveGivesItsModulusAndPoissonRatio) {
  // σ = E ε_a up to ε_a = 5e-3 (E = 20 GPa, peak 100 MPa), ε_l = −0.2 ε_a, then softening.
  std::vector<double> s, ea, el;
  for (int i = 0; i <= 50; ++i) {
    ea.push_back(1e-4 * i);
    s.push_back(20e9 * ea.back());
    el.push_back(-0.2 * ea.back());
  }
  for (int i = 1; i <= 5; ++i) {
    ea.push_back(5e-3 + 1e-4 * i);
    s.push_back(100e6 - 10e6 * i);
    el.push_back(-0.2 * ea.back() - 1e-3 * i);
  }
  const IsrmResult r = reduce_compression_curve(s, ea, el);
  EXPECT_EQ(r.peak_index, 50u);
  EXPECT_NEAR(r.peak_axial_stress_pa, 100e6, 1e-6);
  EXPECT_NEAR(r.axial_strain_at_peak, 5e-3, 1e-15);
  EXPECT_NEAR(r.level_stress_pa, 50e6, 1e-6);
  EXPECT_NEAR(r.tangent_youngs_modulus_pa, 20e9, 1e-3);
  EXPECT_NEAR(r.secant_youngs_modulus_pa, 20e9, 1e-3);
  EXPECT_NEAR(r.poisson_ratio, 0.2, 1e-12);
  EXPECT_NEAR(r.axial_strain_at_level, 2.5e-3, 1e-15);
  // Window 40–60 MPa: points 20..30 (11 points).
  EXPECT_EQ(r.fit_indices.size(), 11u);
  ASSERT_TRUE(r.post_peak_drop_fraction.has_value());
  EXPECT_NEAR(*r.post_peak_drop_fraction, 0.5, 1e-12);
  // ε_v = 0.6 ε_a grows to the peak, then falls: reversal at the peak.
  EXPECT_NEAR(r.volumetric_strain[10], 0.6e-3, 1e-15);
  ASSERT_TRUE(r.volumetric_reversal_index.has_value());
  EXPECT_EQ(*r.volumetric_reversal_index, 50u);
}

TEST(Isrm, CrackClosureMakesSecantSofterThanTangent) {
  // σ = E(ε − ε0²/(ε + ε0))-like closure: stiffening start, then linear with E = 20 GPa.
  // Use σ(ε) = E·(ε − c(1 − exp(−ε/c))) with c = 5e-4: tangent → E for ε ≫ c.
  const double e = 20e9, c = 5e-4;
  std::vector<double> s, ea, el;
  for (int i = 0; i <= 400; ++i) {
    const double x = 2e-5 * i;
    ea.push_back(x);
    s.push_back(e * (x - c * (1.0 - std::exp(-x / c))));
    el.push_back(-0.25 * x);
  }
  const IsrmResult r = reduce_compression_curve(s, ea, el);
  EXPECT_NEAR(r.tangent_youngs_modulus_pa, e, 0.01 * e);  // exp(−ε/c) negligible near 50 %
  EXPECT_LT(r.secant_youngs_modulus_pa, r.tangent_youngs_modulus_pa);
  // Hand: secant = σ_L/ε_L with σ_L = peak/2.
  EXPECT_NEAR(r.secant_youngs_modulus_pa, r.level_stress_pa / r.axial_strain_at_level, 1.0);
  EXPECT_NEAR(r.poisson_ratio, 0.25, 1e-12);
  EXPECT_FALSE(r.volumetric_reversal_index.has_value());  // ε_v = 0.5 ε_a, no dilation
  EXPECT_FALSE(r.post_peak_drop_fraction.has_value());
}

TEST(Isrm, VolumetricReversalWhereDilationOvertakesCompaction) {
  // ε_l = −ν ε_a − d (ε_a − ε_d)² for ε_a > ε_d: dε_v/dε_a = 1 − 2ν − 4d(ε_a − ε_d) = 0 at
  // ε_a* = ε_d + (1 − 2ν)/(4d). ν = 0.2, ε_d = 2e-3, d = 100 → ε_a* = 3.5e-3 (before the peak).
  std::vector<double> s, ea, el;
  for (int i = 0; i <= 500; ++i) {
    const double x = 1e-5 * i;
    ea.push_back(x);
    s.push_back(25e9 * x);
    const double over = x > 2e-3 ? x - 2e-3 : 0.0;
    el.push_back(-0.2 * x - 100.0 * over * over);
  }
  const IsrmResult r = reduce_compression_curve(s, ea, el);
  ASSERT_TRUE(r.volumetric_reversal_axial_strain.has_value());
  EXPECT_NEAR(*r.volumetric_reversal_axial_strain, 3.5e-3, 1e-5);
  EXPECT_NEAR(*r.volumetric_reversal_stress_pa, 25e9 * 3.5e-3, 25e9 * 1e-5);
}

TEST(Isrm, ConfinedCurveUsesTheDeviatorForTheLevel) {
  // σ1 = σ3 + E ε_a with σ3 = 15 MPa; peak σ1 = 215 MPa → level 115 MPa.
  std::vector<double> s, ea, el;
  for (int i = 0; i <= 40; ++i) {
    ea.push_back(2.5e-4 * i);
    s.push_back(15e6 + 20e9 * ea.back());
    el.push_back(-0.3 * ea.back());
  }
  IsrmOptions o;
  o.confining_pressure_pa = 15e6;
  const IsrmResult r = reduce_compression_curve(s, ea, el, o);
  EXPECT_NEAR(r.peak_deviator_stress_pa, 200e6, 1e-6);
  EXPECT_NEAR(r.level_stress_pa, 115e6, 1e-6);
  EXPECT_NEAR(r.secant_youngs_modulus_pa, 20e9, 1e-2);
  EXPECT_NEAR(r.tangent_youngs_modulus_pa, 20e9, 1e-2);
}

TEST(Isrm, SparseCurveFallsBackToThreeNearestPoints) {
  const IsrmResult r = reduce_compression_curve({0, 30e6, 70e6, 100e6}, {0, 1e-3, 2e-3, 3e-3},
                                                {0, -2e-4, -4e-4, -6e-4});
  EXPECT_EQ(r.fit_indices.size(), 3u);
  EXPECT_NEAR(r.poisson_ratio, 0.2, 1e-12);
}

TEST(Isrm, RefusesImpossibleCurves) {
  EXPECT_THROW(reduce_compression_curve({0, 1, 2}, {0, 1}, {0, 1, 2}), std::invalid_argument);
  EXPECT_THROW(reduce_compression_curve({0, 1}, {0, 1}, {0, 1}), std::invalid_argument);
  // Peak at the second point: fewer than 3 points up to the peak.
  EXPECT_THROW(reduce_compression_curve({0, 5e6, 1e6, 0.5e6}, {0, 1e-3, 2e-3, 3e-3}, {0, 0, 0, 0}),
               std::invalid_argument);
  EXPECT_THROW(reduce_compression_curve({0, 1e6, NAN}, {0, 1e-3, 2e-3}, {0, 0, 0}),
               std::invalid_argument);
  IsrmOptions o;
  o.confining_pressure_pa = 50e6;
  EXPECT_THROW(reduce_compression_curve({0, 10e6, 20e6}, {0, 1e-3, 2e-3}, {0, 0, 0}, o),
               std::invalid_argument);
}

}  // namespace
}  // namespace arenite::lab
