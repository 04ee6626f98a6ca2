// tests/lab/petrophysics_test.cpp — saturation/calliper and buoyancy formulas by hand.
#include "arenite/lab/petrophysics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace arenite::lab {
namespace {

TEST(Petrophysics, HandCalculation) {
  // 38 × 90 mm cylinder: V = π·0.038²·0.09/4 m³; dry 200 g, saturated 222 g, water 1000.
  PetrophysicsSample s{"P1", 0.038, 0.090, 0.200, 0.222, 0.125};
  const double v = std::numbers::pi * 0.038 * 0.038 * 0.090 / 4.0;
  const double vv = 0.022 / 1000.0;
  const PetrophysicsSampleResult r = reduce_petrophysics_sample(s, 1000.0);
  EXPECT_NEAR(r.bulk_volume_m3, v, 1e-18);
  EXPECT_NEAR(r.pore_volume_m3, vv, 1e-18);
  EXPECT_NEAR(r.porosity, vv / v, 1e-14);
  EXPECT_NEAR(r.dry_density_kg_m3, 0.2 / v, 1e-9);
  EXPECT_NEAR(r.saturated_density_kg_m3, 0.222 / v, 1e-9);
  EXPECT_NEAR(r.grain_density_kg_m3, 0.2 / (v - vv), 1e-9);
  EXPECT_NEAR(r.grain_density_kg_m3, r.dry_density_kg_m3 / (1.0 - r.porosity), 1e-9);
  // Buoyancy: V_b = (222 − 125) g / 1000 kg/m³ = 9.7e-5 m³; ρs = 0.2·1000/0.075.
  ASSERT_TRUE(r.buoyancy_bulk_volume_m3 && r.buoyancy_porosity && r.buoyancy_grain_density_kg_m3);
  EXPECT_NEAR(*r.buoyancy_bulk_volume_m3, 0.097 / 1000.0, 1e-18);
  EXPECT_NEAR(*r.buoyancy_porosity, 0.022 / 0.097, 1e-14);
  EXPECT_NEAR(*r.buoyancy_grain_density_kg_m3, 200.0 / 0.075, 1e-9);
}

TEST(Petrophysics, MeanAndSd) {
  const PetrophysicsSummary s =
      reduce_petrophysics({{"a", 0.038, 0.09, 0.200, 0.222, std::nullopt},
                           {"b", 0.038, 0.09, 0.202, 0.224, std::nullopt}},
                          1000.0);
  EXPECT_EQ(s.porosity.n, 2u);
  EXPECT_NEAR(s.porosity.sd, 0.0, 1e-15);  // same water uptake, same volume
  EXPECT_NEAR(s.dry_density_kg_m3.mean, 0.201 / s.samples[0].bulk_volume_m3, 1e-9);
  EXPECT_FALSE(s.buoyancy_porosity.has_value());
}

TEST(Petrophysics, RefusesImpossibleMasses) {
  EXPECT_THROW(reduce_petrophysics_sample({"x", 0.038, 0.09, 0.2, 0.19, std::nullopt}),
               std::invalid_argument);  // saturated < dry
  EXPECT_THROW(reduce_petrophysics_sample({"x", 0.038, 0.09, 0.2, 0.22, 0.21}),
               std::invalid_argument);  // submerged >= dry
  EXPECT_THROW(reduce_petrophysics_sample({"x", 0.038, 0.09, 0.2, 0.4, std::nullopt}),
               std::invalid_argument);  // more water than volume
  EXPECT_THROW(reduce_petrophysics_sample({"x", -0.038, 0.09, 0.2, 0.22, std::nullopt}),
               std::invalid_argument);
}

}  // namespace
}  // namespace arenite::lab
