// tests/engine/reference_overlap_test.cpp — contacts that start from a reference overlap δ⁰
// (docs/physics.md §2.1): no force at rest, kn (δ − δ⁰) when pushed, δ⁰ forgotten after
// the spheres separate, the Coulomb cap on the excess overlap, checkpoints bitwise.
#include <gtest/gtest.h>

#include <cmath>

#include "arenite/physics/contact_law.hpp"
#include "engine_test_util.hpp"

namespace arenite {
namespace {

/// Two single-sphere grains on the x axis overlapping by `overlap`, both held (fixed) so
/// that only the prescribed motion changes the overlap.
struct Pair {
  engine::Simulation sim;
  double ra, rb, d0;
};
Pair overlapping_pair(double overlap, bool adopt) {
  model::Material mat = test::elastic_material();
  mat.friction_coefficient = 0.5;
  engine::EngineOptions opt;
  opt.fixed_timestep_s = 1e-9;
  opt.threads = 1;
  engine::Simulation sim(mat, opt);
  const double ra = 1.0e-3, rb = 0.8e-3;
  auto a = engine::sphere_grain(Vec3(0, 0, 0), ra, mat.grain_density_kg_m3);
  auto b = engine::sphere_grain(Vec3(ra + rb - overlap, 0, 0), rb, mat.grain_density_kg_m3);
  a.fixed = b.fixed = true;
  sim.add_grain(a);
  sim.add_grain(b);
  if (adopt) {
    EXPECT_EQ(sim.adopt_overlaps_as_reference(), 1u);
  }
  return {std::move(sim), ra, rb, overlap};
}

double kn_of(const Pair& p) {
  return physics::contact_normal_stiffness(p.ra, p.rb, p.sim.material().contact_modulus_pa);
}

/// Moves grain 1 (stable id 1) by `dx` along x over `steps` steps.
void move_b(engine::Simulation& sim, double dx, int steps = 100) {
  std::size_t b = sim.grain_ids()[0] == 1 ? 0 : 1;
  sim.set_grain_velocity(b, Vec3(dx / (steps * sim.timestep()), 0, 0));
  sim.run(static_cast<std::uint64_t>(steps));
  sim.set_grain_velocity(b, Vec3::Zero());
  sim.step();  // forces at the new position
}

double force_on_a_x(const engine::Simulation& sim) {
  std::size_t a = sim.grain_ids()[0] == 0 ? 0 : 1;
  return sim.grain_forces()[a].x();
}

TEST(ReferenceOverlap, AdoptedPairCarriesNoForceAtRest) {
  Pair p = overlapping_pair(0.1e-3, true);
  p.sim.run(1000);
  EXPECT_EQ(force_on_a_x(p.sim), 0.0);
  EXPECT_EQ(p.sim.contact_count(), 0u);
  EXPECT_EQ(p.sim.kinetic_energy(), 0.0);
  EXPECT_EQ(p.sim.energy().contact_strain, 0.0);
}

TEST(ReferenceOverlap, WithoutAdoptionTheSameOverlapPushes) {
  Pair p = overlapping_pair(0.1e-3, false);
  p.sim.step();
  // force on a points away from b (−x), magnitude kn δ
  EXPECT_NEAR(force_on_a_x(p.sim), -kn_of(p) * 0.1e-3, 1e-9 * kn_of(p) * 0.1e-3);
}

TEST(ReferenceOverlap, PushedPairFeelsTheExcessOverlapOnly) {
  Pair p = overlapping_pair(0.1e-3, true);
  const double push = 2e-6;
  move_b(p.sim, -push);  // b moves towards a: δ = δ⁰ + push
  const double expected = -kn_of(p) * push;
  EXPECT_NEAR(force_on_a_x(p.sim), expected, 1e-6 * std::fabs(expected));
  EXPECT_EQ(p.sim.contact_count(), 1u);
  const auto cs = p.sim.contacts();
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_NEAR(cs[0].reference_overlap_m, 0.1e-3, 1e-15);
  EXPECT_NEAR(cs[0].overlap_m, push, 1e-6 * push);
  // stored energy ½ kn (δ − δ⁰)²
  EXPECT_NEAR(p.sim.energy().contact_strain, 0.5 * kn_of(p) * push * push,
              1e-5 * 0.5 * kn_of(p) * push * push);
}

TEST(ReferenceOverlap, OpenedPairKeepsItsReferenceUntilTheSpheresPart) {
  Pair p = overlapping_pair(0.1e-3, true);
  move_b(p.sim, 0.05e-3);  // opens to δ = 0.05 mm: no force, δ⁰ kept
  EXPECT_EQ(force_on_a_x(p.sim), 0.0);
  move_b(p.sim, -0.05e-3 - 1e-6);  // back past δ⁰ by 1 µm
  EXPECT_NEAR(force_on_a_x(p.sim), -kn_of(p) * 1e-6, 1e-5 * kn_of(p) * 1e-6);
}

TEST(ReferenceOverlap, SeparatedPairForgetsItsReference) {
  Pair p = overlapping_pair(0.1e-3, true);
  move_b(p.sim, 0.12e-3);  // apart by 0.02 mm: δ < 0, δ⁰ forgotten
  EXPECT_EQ(force_on_a_x(p.sim), 0.0);
  move_b(p.sim, -0.12e-3);  // back to the built position: now a fresh contact, δ⁰ = 0
  const double expected = -kn_of(p) * 0.1e-3;
  EXPECT_NEAR(force_on_a_x(p.sim), expected, 1e-5 * std::fabs(expected));
  EXPECT_NEAR(p.sim.contacts().at(0).reference_overlap_m, 0.0, 0.0);
}

TEST(ReferenceOverlap, CoulombCapActsOnTheExcessOverlap) {
  Pair p = overlapping_pair(0.1e-3, true);
  move_b(p.sim, -1e-6);  // δ − δ⁰ = 1 µm
  // slide b along y far beyond the elastic limit (ks × 10 µm ≫ μ kn × 1 µm):
  // |Fs| = μ kn (δ − δ⁰)
  std::size_t b = p.sim.grain_ids()[0] == 1 ? 0 : 1;
  p.sim.set_grain_velocity(b, Vec3(0, 1e-5 / (50 * p.sim.timestep()), 0));
  p.sim.run(50);
  p.sim.set_grain_velocity(b, Vec3::Zero());
  p.sim.step();
  const auto cs = p.sim.contacts();
  ASSERT_EQ(cs.size(), 1u);
  const Vec3 f = cs[0].force_on_a;
  const Vec3 ft = f - f.dot(cs[0].normal) * cs[0].normal;
  const double cap = 0.5 * kn_of(p) * cs[0].overlap_m;
  EXPECT_NEAR(ft.norm(), cap, 1e-6 * cap);
}

TEST(ReferenceOverlap, CheckpointRestoresTheReferenceBitwise) {
  Pair p = overlapping_pair(0.1e-3, true);
  move_b(p.sim, -1e-6);
  const auto bytes = p.sim.serialize();
  Pair q = overlapping_pair(0.3e-3, false);  // another state, overwritten
  q.sim.deserialize(bytes.data(), bytes.size());
  move_b(p.sim, -1e-6);
  move_b(q.sim, -1e-6);
  EXPECT_EQ(p.sim.serialize(), q.sim.serialize());
  EXPECT_EQ(force_on_a_x(p.sim), force_on_a_x(q.sim));
  EXPECT_NEAR(q.sim.contacts().at(0).reference_overlap_m, 0.1e-3, 1e-15);
}

TEST(ReferenceOverlap, ClumpPathAgreesWithTheSpherePath) {
  // the same two spheres, once as one-sphere grains and once as members of two doublets
  // whose other members are far apart: the same force (the clump path has its own loop)
  Pair p = overlapping_pair(0.1e-3, true);
  move_b(p.sim, -2e-6);
  model::Material mat = p.sim.material();
  engine::EngineOptions opt = p.sim.options();
  engine::Simulation sim(mat, opt);
  auto clump = [&](const Vec3& c, double r, const Vec3& far) {
    engine::GrainSpec g = engine::sphere_grain(c, r, mat.grain_density_kg_m3);
    g.spheres.push_back({far, 0.1 * r});  // a small member on the far side
    g.fixed = true;
    return g;
  };
  sim.add_grain(clump(Vec3(0, 0, 0), p.ra, Vec3(-0.9e-3, 0, 0)));
  sim.add_grain(clump(Vec3(p.ra + p.rb - p.d0, 0, 0), p.rb, Vec3(0.7e-3, 0, 0)));
  EXPECT_EQ(sim.adopt_overlaps_as_reference(), 1u);
  move_b(sim, -2e-6);
  EXPECT_NEAR(force_on_a_x(sim), force_on_a_x(p.sim), 1e-9 * std::fabs(force_on_a_x(p.sim)));
}

}  // namespace
}  // namespace arenite
