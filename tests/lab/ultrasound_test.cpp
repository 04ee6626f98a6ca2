// tests/lab/ultrasound_test.cpp — velocities, dynamic E and ν, both stiffness-ratio routes
// and the contact stiffnesses against hand calculations.
#include "arenite/lab/ultrasound.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace arenite::lab {
namespace {

TEST(Ultrasound, VelocityFromTransitTime) {
  EXPECT_DOUBLE_EQ(wave_velocity(0.09, 30e-6), 3000.0);
  EXPECT_THROW(wave_velocity(0.09, -30e-6), std::invalid_argument);
  EXPECT_THROW(wave_velocity(0.09, 0.0), std::invalid_argument);
  EXPECT_THROW(wave_velocity(0.0, 30e-6), std::invalid_argument);
}

TEST(Ultrasound, HandCalculation) {
  // Vp = 3000, Vs = 2000, ρ = 2000: Vp² = 9e6, Vs² = 4e6.
  //   ν = (9 − 8)/(2·5) = 0.1;  E = 2000·4e6·(27 − 16)/5 = 17.6 GPa (= 2G(1 + ν), G = 8 GPa)
  //   (Vp/Vs)² = 2.25;  K_m = (1 + 0.1)/(1 − 0.4) = 11/6;  K_bulk = 2000(9e6 − 16e6/3).
  const UltrasoundSampleResult r =
      reduce_ultrasound_sample({"A", 3000.0, 2000.0, 2000.0}, PackStructure{9.0, 0.22, 40e-6});
  EXPECT_NEAR(r.dynamic_poisson_ratio, 0.1, 1e-15);
  EXPECT_NEAR(r.dynamic_youngs_modulus_pa, 17.6e9, 1e-3);
  EXPECT_NEAR(r.dynamic_shear_modulus_pa, 8e9, 1e-3);
  EXPECT_NEAR(r.velocity_ratio_stiffness, 2.25, 1e-15);
  ASSERT_TRUE(r.micromechanical_stiffness_ratio.has_value());
  EXPECT_NEAR(*r.micromechanical_stiffness_ratio, 11.0 / 6.0, 1e-14);
  const double k_bulk = 2000.0 * (9e6 - 16e6 / 3.0);
  EXPECT_NEAR(r.dynamic_bulk_modulus_pa, k_bulk, 1e-3);
  // Sn = 12πR K_bulk/(C(1−φ)); Sn/St must equal the inverted K.
  const double sn = 12.0 * std::numbers::pi * 40e-6 * k_bulk / (9.0 * 0.78);
  ASSERT_TRUE(r.normal_contact_stiffness_n_per_m && r.shear_contact_stiffness_n_per_m);
  EXPECT_NEAR(*r.normal_contact_stiffness_n_per_m, sn, 1e-6 * sn);
  EXPECT_NEAR(*r.normal_contact_stiffness_n_per_m / *r.shear_contact_stiffness_n_per_m, 11.0 / 6.0,
              1e-12);
  // And G from the Digby/Walton form reproduces ρVs².
  const double g = 9.0 * 0.78 * (sn + 1.5 * *r.shear_contact_stiffness_n_per_m) /
                   (20.0 * std::numbers::pi * 40e-6);
  EXPECT_NEAR(g, 8e9, 1e-3);
}

TEST(Ultrasound, InversionRoundTripAndValidity) {
  for (double k : {0.5, 1.0, 1.8, 2.5, 2.9, 10.0}) {
    const double nu = pack_poisson_ratio(k);
    EXPECT_LT(nu, 0.25);
    ASSERT_TRUE(micromechanical_stiffness_ratio(nu).has_value());
    EXPECT_NEAR(*micromechanical_stiffness_ratio(nu), k, 1e-12 * k);
  }
  EXPECT_NEAR(pack_poisson_ratio(2.5), 1.5 / 11.0, 1e-15);
  EXPECT_FALSE(micromechanical_stiffness_ratio(0.25).has_value());
  EXPECT_FALSE(micromechanical_stiffness_ratio(0.3).has_value());
  EXPECT_FALSE(micromechanical_stiffness_ratio(-1.0).has_value());
}

TEST(Ultrasound, HighPoissonRatioIsReportedNotInvertible) {
  // Vp = 4000, Vs = 2000: ν = (16 − 8)/(2·12) = 1/3 ≥ 0.25.
  const UltrasoundSummary s = reduce_ultrasound(
      {{"ok", 3000.0, 2000.0, 2000.0}, {"stiff", 4000.0, 2000.0, 2000.0}}, PackStructure{});
  EXPECT_NEAR(s.samples[1].dynamic_poisson_ratio, 1.0 / 3.0, 1e-15);
  EXPECT_FALSE(s.samples[1].micromechanical_stiffness_ratio.has_value());
  EXPECT_FALSE(s.samples[1].shear_contact_stiffness_n_per_m.has_value());
  ASSERT_EQ(s.not_invertible.size(), 1u);
  EXPECT_EQ(s.not_invertible[0], "stiff");
  ASSERT_TRUE(s.micromechanical_stiffness_ratio.has_value());
  EXPECT_EQ(s.micromechanical_stiffness_ratio->n, 1u);
  EXPECT_EQ(s.velocity_ratio_stiffness.n, 2u);
  EXPECT_NEAR(s.velocity_ratio_stiffness.mean, (2.25 + 4.0) / 2.0, 1e-14);
}

TEST(Ultrasound, RefusesImpossibleVelocities) {
  EXPECT_THROW(reduce_ultrasound_sample({"swapped", 2000.0, 3000.0, 2000.0}),
               std::invalid_argument);
  EXPECT_THROW(reduce_ultrasound_sample({"neg", -3000.0, 2000.0, 2000.0}), std::invalid_argument);
  EXPECT_THROW(reduce_ultrasound_sample({"rho", 3000.0, 2000.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(reduce_ultrasound({}), std::invalid_argument);
}

TEST(Ultrasound, MeanAndSdOverSamples) {
  const UltrasoundSummary s = reduce_ultrasound({{"a", 3000.0, 2000.0, 2000.0},
                                                 {"b", 3100.0, 2000.0, 2000.0},
                                                 {"c", 2900.0, 2000.0, 2000.0}});
  EXPECT_NEAR(s.p_velocity_m_s.mean, 3000.0, 1e-9);
  EXPECT_NEAR(s.p_velocity_m_s.sd, 100.0, 1e-9);
  EXPECT_EQ(s.dynamic_youngs_modulus_pa.n, 3u);
}

}  // namespace
}  // namespace arenite::lab
