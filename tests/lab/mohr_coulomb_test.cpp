// tests/lab/mohr_coulomb_test.cpp — friction angle and cohesion from σ1–σ3 peaks by hand.
#include "arenite/lab/mohr_coulomb.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace arenite::lab {
namespace {

TEST(MohrCoulomb, ExactThirtyDegreeEnvelope) {
  // φ = 30° → q = (1 + ½)/(1 − ½) = 3; σc = 100 MPa → c = σc/(2√3) = 28.8675 MPa.
  const MohrCoulombFit m = fit_mohr_coulomb({0, 5e6, 10e6, 20e6}, {100e6, 115e6, 130e6, 160e6});
  ASSERT_TRUE(m.valid);
  EXPECT_NEAR(m.slope, 3.0, 1e-12);
  EXPECT_NEAR(m.uniaxial_strength_pa, 100e6, 1e-4);
  EXPECT_NEAR(m.friction_angle_deg, 30.0, 1e-10);
  EXPECT_NEAR(m.friction_coefficient, 1.0 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(m.cohesion_pa, 100e6 / (2.0 * std::sqrt(3.0)), 1e-4);
  EXPECT_NEAR(m.r_squared, 1.0, 1e-12);
  ASSERT_TRUE(m.friction_angle_se_deg.has_value());
  EXPECT_NEAR(*m.friction_angle_se_deg, 0.0, 1e-9);
}

TEST(MohrCoulomb, TwoPointsGiveTheLineWithoutUncertainty) {
  const MohrCoulombFit m = fit_mohr_coulomb({5e6, 15e6}, {140e6, 170e6});
  ASSERT_TRUE(m.valid);
  EXPECT_NEAR(m.slope, 3.0, 1e-12);
  EXPECT_NEAR(m.uniaxial_strength_pa, 125e6, 1e-4);
  EXPECT_FALSE(m.friction_angle_se_deg.has_value());
}

TEST(MohrCoulomb, UncertaintyPropagation) {
  // Noisy points: the analytic derivative dφ/dq = 1/((q+1)√q) is checked numerically.
  const MohrCoulombFit m =
      fit_mohr_coulomb({0, 5e6, 10e6, 15e6, 20e6}, {125e6, 141e6, 155e6, 173e6, 186e6});
  ASSERT_TRUE(m.valid && m.slope_se && m.friction_angle_se_deg && m.cohesion_se_pa);
  const double q = m.slope, h = 1e-6;
  auto phi = [](double qq) { return std::asin((qq - 1) / (qq + 1)) * 180 / std::numbers::pi; };
  const double dphi = (phi(q + h) - phi(q - h)) / (2 * h);
  EXPECT_NEAR(*m.friction_angle_se_deg, dphi * *m.slope_se, 1e-6);
  EXPECT_GT(*m.cohesion_se_pa, 0.0);
  EXPECT_GT(m.r_squared, 0.99);
  EXPECT_LT(m.r_squared, 1.0);
}

TEST(MohrCoulomb, NoFrictionWhenStrengthDoesNotGrow) {
  const MohrCoulombFit m = fit_mohr_coulomb({0, 10e6, 20e6}, {100e6, 105e6, 110e6});
  EXPECT_FALSE(m.valid);
  EXPECT_FALSE(m.note.empty());
  EXPECT_THROW(fit_mohr_coulomb({10e6}, {100e6}), std::invalid_argument);
  EXPECT_THROW(fit_mohr_coulomb({10e6, 10e6}, {100e6, 120e6}), std::invalid_argument);
}

}  // namespace
}  // namespace arenite::lab
