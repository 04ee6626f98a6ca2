// tests/measure/contact_stiffness_test.cpp — the contact-level truth (issue 21): force
// increments over relative displacement increments recover the built K = kn/ks.
#include "arenite/measure/contact_stiffness.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace arenite::measure {
namespace {

model::Material material_with_ratio(double k) {
  model::Material m;
  m.stiffness_ratio = k;
  m.bond_normal_strength_mean_pa = 1e10;  // nothing breaks (10 000 MPa)
  m.bond_shear_strength_mean_pa = 1e10;
  return m;
}

// Two bonded spheres, both moved kinematically: b approaches (or leaves) a and slides.
StiffnessSummary pair_test(double k, double normal_speed) {
  engine::Simulation sim(material_with_ratio(k));
  const double r = 1e-3;
  sim.add_grain(engine::sphere_grain(Vec3(0, 0, 0), r, 2650));
  sim.add_grain(engine::sphere_grain(Vec3(2 * r, 0, 0), r, 2650));
  sim.add_bond(0, 1, 1e10, 1e10);
  sim.set_grain_fixed(0, true);
  sim.set_grain_fixed(1, true);
  sim.step();
  const auto s0 = capture_pairs(sim);
  sim.set_grain_velocity(1, Vec3(normal_speed, 0.2 * std::fabs(normal_speed), 0.1 * normal_speed));
  sim.run(200);
  sim.set_grain_velocity(1, Vec3::Zero());
  sim.run(2);
  const auto s1 = capture_pairs(sim);
  const auto p = pair_stiffnesses(s0, s1);
  EXPECT_EQ(p.size(), 1u);
  return summarize_stiffnesses(p);
}

TEST(ContactStiffness, BondedPairRecoversTheBuiltRatio) {
  for (const double k : {1.0, 1.5, 2.5, 4.0}) {
    const auto compression = pair_test(k, -1e-3);  // contact and bond in parallel
    EXPECT_NEAR(compression.median_ratio / k, 1.0, 5e-3) << "K = " << k;
    const auto tension = pair_test(k, 1e-3);  // the bond alone
    EXPECT_NEAR(tension.median_ratio / k, 1.0, 1e-4) << "K = " << k;
    EXPECT_GT(compression.kn_mean, tension.kn_mean);  // the contact adds its stiffness
  }
}

// A tiny bonded cubic block, free inner grains (they translate and rotate), sheared and
// compressed between its kinematic bottom and top layers, then relaxed at fixed boundaries.
TEST(ContactStiffness, TinyBondedBlockRecoversTheBuiltRatio) {
  for (const double k : {1.0, 4.0}) {
    engine::Simulation sim(material_with_ratio(k));
    const double r = 1e-3;
    const int n = 4;
    auto at = [&](int i, int j, int l) { return static_cast<std::uint32_t>((l * n + j) * n + i); };
    for (int l = 0; l < n; ++l)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
          sim.add_grain(engine::sphere_grain(Vec3(2 * r * i, 2 * r * j, 2 * r * l), r, 2650));
    for (int l = 0; l < n; ++l)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          if (i + 1 < n) sim.add_bond(at(i, j, l), at(i + 1, j, l), 1e10, 1e10);
          if (j + 1 < n) sim.add_bond(at(i, j, l), at(i, j + 1, l), 1e10, 1e10);
          if (l + 1 < n) sim.add_bond(at(i, j, l), at(i, j, l + 1), 1e10, 1e10);
        }
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        sim.set_grain_fixed(at(i, j, 0), true);
        sim.set_grain_fixed(at(i, j, n - 1), true);
      }
    sim.step();
    std::vector<Quat> q;  // single-sphere grains: orientations integrated by the test
    const auto s0 = capture_pairs(sim, {}, q);
    auto run = [&](int steps) {
      for (int i = 0; i < steps; ++i) {
        sim.step();
        advance_orientations(sim, q);
      }
    };
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) sim.set_grain_velocity(at(i, j, n - 1), Vec3(2e-4, 0, -5e-4));
    run(300);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) sim.set_grain_velocity(at(i, j, n - 1), Vec3::Zero());
    run(1000);
    const auto s1 = capture_pairs(sim, {}, q);
    // without the spins the shear increments miss the rotations: the ratio is off
    const auto without = summarize_stiffnesses(pair_stiffnesses(s0, capture_pairs(sim)));
    if (k > 1.0) {
      EXPECT_GT(std::fabs(without.median_ratio / k - 1.0), 0.05);
    }
    const auto p = pair_stiffnesses(s0, s1);
    ASSERT_GT(p.size(), 20u);
    const auto s = summarize_stiffnesses(p);
    // per pair kn/ks = K; the ratio of the means is not K when pairs mix bond-only and
    // bond + contact increments with different shares of normal and shear motion
    EXPECT_NEAR(s.median_ratio / k, 1.0, 1e-2) << "K = " << k;
  }
}

// An unbonded contact pressed and then slid past its Coulomb cap has no shear stiffness to
// measure: the pair is left out; slid a little, it gives K.
TEST(ContactStiffness, SlidingContactsAreLeftOut) {
  for (const double tangential : {0.02, 20.0}) {  // shear over normal displacement increment
    engine::Simulation sim(material_with_ratio(2.5));
    const double r = 1e-3;
    sim.add_grain(engine::sphere_grain(Vec3(0, 0, 0), r, 2650));
    sim.add_grain(engine::sphere_grain(Vec3(2 * r - 1e-7, 0, 0), r, 2650));
    sim.set_grain_fixed(0, true);
    sim.set_grain_fixed(1, true);
    sim.step();
    const auto s0 = capture_pairs(sim);
    ASSERT_EQ(s0.pairs.size(), 1u);
    EXPECT_EQ(s0.pairs[0].sliding, 0);
    // 1e-8 m closer and tangential x 1e-8 m further, over 100 steps
    const double v = 1e-8 / (100 * sim.timestep());
    sim.set_grain_velocity(1, Vec3(-v, tangential * v, 0));
    sim.run(100);
    sim.set_grain_velocity(1, Vec3::Zero());
    sim.run(2);
    const auto s1 = capture_pairs(sim);
    const auto p = pair_stiffnesses(s0, s1);
    if (tangential > 1.0) {
      EXPECT_EQ(s1.pairs[0].sliding, 1);
      EXPECT_TRUE(p.empty());
    } else {
      EXPECT_EQ(s1.pairs[0].sliding, 0);
      ASSERT_EQ(p.size(), 1u);
      EXPECT_NEAR(p[0].kn / p[0].ks / 2.5, 1.0, 5e-3);
    }
  }
}

TEST(ContactStiffness, OnlyFlaggedGrainsPairsAreCaptured) {
  engine::Simulation sim(material_with_ratio(2.5));
  for (int i = 0; i < 3; ++i) sim.add_grain(engine::sphere_grain(Vec3(2e-3 * i, 0, 0), 1e-3, 2650));
  sim.add_bond(0, 1, 1e10, 1e10);
  sim.add_bond(1, 2, 1e10, 1e10);
  EXPECT_EQ(capture_pairs(sim).pairs.size(), 2u);
  EXPECT_EQ(capture_pairs(sim, {1, 0, 0}).pairs.size(), 1u);
  EXPECT_EQ(capture_pairs(sim, {0, 1, 0}).pairs.size(), 2u);
}

TEST(LocalStrain, RecoversALinearDisplacementField) {
  std::vector<double> x, z, ux, uz;
  for (int i = -5; i <= 5; ++i)
    for (int j = -5; j <= 5; ++j) {
      const double xi = 1e-3 * i + 1e-4 * (j % 3), zj = 1e-3 * j;
      x.push_back(xi);
      z.push_back(zj);
      ux.push_back(1e-6 + 2e-4 * xi + 3e-4 * zj);
      uz.push_back(-4e-6 - 1e-4 * xi - 5e-4 * zj);
    }
  const auto s = local_strain(x, z, ux, uz, 0.5e-3, -0.5e-3, 1.5e-3);
  ASSERT_TRUE(s.valid);
  EXPECT_NEAR(s.exx, 2e-4, 1e-12);
  EXPECT_NEAR(s.ezz, -5e-4, 1e-12);
  EXPECT_NEAR(s.exz, 1e-4, 1e-12);
  EXPECT_FALSE(local_strain({0.0}, {0.0}, {0.0}, {0.0}, 0, 0, 1e-3).valid);
}

}  // namespace
}  // namespace arenite::measure
