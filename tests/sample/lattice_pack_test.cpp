// tests/sample/lattice_pack_test.cpp — the benchmark's lattice block is a Specimen that
// becomes its engine state through Specimen::make_simulation like every other specimen.
#include "arenite/sample/lattice_pack.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace arenite::sample {
namespace {

TEST(LatticePack, BlockBecomesItsSimulationThroughMakeSimulation) {
  const model::Material mat;
  LatticePackOptions o;
  o.grains = 500;
  o.seed = 7;
  LatticePackInfo info;
  const Specimen spec = lattice_pack_specimen(mat, o, &info);
  ASSERT_EQ(spec.grains.size(), 500u);
  EXPECT_EQ(spec.bonds.size(), info.bonds);
  EXPECT_NEAR(info.coordination_number, o.coordination_number, 2.0 / 500.0);
  // shrunk where they would overlap: no two spheres overlap
  for (const auto& b : spec.bonds) {
    const auto& ga = spec.grains[b.sphere_a];
    const auto& gb = spec.grains[b.sphere_b];
    const double gap =
        (ga.position - gb.position).norm() - ga.spheres[0].radius - gb.spheres[0].radius;
    EXPECT_GE(gap, -1e-15);
  }
  const engine::Simulation sim = spec.make_simulation(mat, {});
  ASSERT_EQ(sim.grain_count(), 500u);
  ASSERT_EQ(sim.bond_count(), spec.bonds.size());
  for (std::size_t i = 0; i < sim.bond_count(); ++i) {
    const auto v = sim.bond(i);
    const auto& b = spec.bonds[sim.bond_id(i)];
    EXPECT_EQ(v.normal_strength_pa,
              std::max(mat.bond_normal_strength_mean_pa +
                           mat.bond_normal_strength_sd_pa * b.normal_strength_deviate,
                       0.01 * mat.bond_normal_strength_mean_pa));
    const double ra = sim.sphere_radii()[v.sphere_a], rb = sim.sphere_radii()[v.sphere_b];
    EXPECT_EQ(v.radius_m, mat.bond_radius_multiplier * std::min(ra, rb));
  }
  // the same seed gives the same block, another seed another one
  const Specimen again = lattice_pack_specimen(mat, o);
  EXPECT_EQ(again.bonds.back().shear_strength_deviate, spec.bonds.back().shear_strength_deviate);
  o.seed = 8;
  EXPECT_NE(lattice_pack_specimen(mat, o).bonds.back().shear_strength_deviate,
            spec.bonds.back().shear_strength_deviate);
}

}  // namespace
}  // namespace arenite::sample
