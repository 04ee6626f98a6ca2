// tests/sample/specimen_arrays_test.cpp — a specimen from arrays: grains from grain ids with
// the union's mass properties, bonds on the closest sphere pair, every bad value refused
// with an InputError naming the array and the index, nothing built.
#include "arenite/sample/specimen_arrays.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "arenite/io/errors.hpp"

namespace arenite::sample {
namespace {

// Four spheres of radius r in a row along x, touching: grains {0, 1} (a doublet), 2, 3.
SpecimenArrays row_of_four(double r = 1e-3) {
  SpecimenArrays a;
  for (int i = 0; i < 4; ++i) {
    a.positions.emplace_back(2 * r * i, 0.0, 0.0);
    a.radii.push_back(r);
  }
  a.grain_ids = {7, 7, 8, 9};
  a.bonds = {{7, 8}, {8, 9}};
  return a;
}

std::string refusal(const SpecimenArrays& a) {
  try {
    specimen_from_arrays(a, model::Material::niger_delta_sandstone());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SpecimenArrays, GrainsBondsAndMassesFollowTheArrays) {
  const auto m = model::Material::niger_delta_sandstone();
  const Specimen s = specimen_from_arrays(row_of_four(), m);
  ASSERT_EQ(s.grains.size(), 3u);
  ASSERT_EQ(s.bonds.size(), 2u);
  const double sphere_mass = m.grain_density_kg_m3 * 4.0 / 3.0 * M_PI * 1e-9;
  EXPECT_NEAR(s.grains[0].mass, 2 * sphere_mass, 1e-12 * sphere_mass);  // touching: no overlap
  EXPECT_NEAR(s.grains[1].mass, sphere_mass, 1e-12 * sphere_mass);
  EXPECT_NEAR(s.grains[0].position.x(), 1e-3, 1e-12);  // the doublet's centre of mass
  // the doublet's closest sphere to grain 8 is its second (global sphere 1)
  EXPECT_EQ(s.bonds[0].sphere_a, 1u);
  EXPECT_EQ(s.bonds[0].sphere_b, 2u);
  EXPECT_EQ(s.bonds[1].sphere_a, 2u);
  EXPECT_EQ(s.bonds[1].sphere_b, 3u);
  EXPECT_EQ(s.stats.cementation.method, "arrays");
  EXPECT_DOUBLE_EQ(s.stats.coordination_number, 4.0 / 3.0);
  // the simulation sees the spheres where the arrays put them
  const auto sim = s.make_simulation(m, {});
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(sim.sphere_positions()[i].x(), 2e-3 * static_cast<double>(i), 1e-15) << i;
  }
}

TEST(SpecimenArrays, BadValuesAreRefusedNamingTheArrayAndIndex) {
  auto a = row_of_four();
  a.positions[2].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(refusal(a).find("positions[2, 1] is nan"), std::string::npos) << refusal(a);
  a = row_of_four();
  a.radii[3] = -1e-3;
  EXPECT_NE(refusal(a).find("radii[3] is -0.001"), std::string::npos) << refusal(a);
  a = row_of_four();
  a.radii.pop_back();
  EXPECT_NE(refusal(a).find("radii has 3 values for 4 spheres"), std::string::npos);
  a = row_of_four();
  a.grain_ids.pop_back();
  EXPECT_NE(refusal(a).find("grain_ids has 3 values"), std::string::npos);
  a = row_of_four();
  a.bonds.push_back({9, 42});
  EXPECT_NE(refusal(a).find("bonds[2] = (9, 42): there is no grain 42"), std::string::npos);
  a = row_of_four();
  a.bonds.push_back({8, 8});
  EXPECT_NE(refusal(a).find("bonded to itself"), std::string::npos);
  a = row_of_four();
  a.bonds.push_back({8, 7});
  EXPECT_NE(refusal(a).find("the same pair is bonded twice"), std::string::npos);
  a = row_of_four();
  a.positions[1].x() = 0.01;  // the doublet's spheres apart
  EXPECT_NE(refusal(a).find("grain 7:"), std::string::npos) << refusal(a);
  EXPECT_NE(refusal(SpecimenArrays{}).find("positions is empty"), std::string::npos);
}

}  // namespace
}  // namespace arenite::sample
