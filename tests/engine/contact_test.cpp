// tests/engine/contact_test.cpp — the contact law against analytic results: collision
// duration (half period), friction threshold.
#include <gtest/gtest.h>

#include <cmath>

#include "arenite/physics/contact_law.hpp"
#include "engine_test_util.hpp"

namespace arenite {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(ContactLaw, TwoSphereCollisionLastsHalfTheNormalPeriod) {
  auto mat = test::elastic_material();
  engine::EngineOptions opt;
  opt.timestep_safety = 0.02;  // resolve the contact finely
  engine::Simulation sim(mat, opt);
  const double r = 1e-3, ra = 1.3e-3;
  auto a = engine::sphere_grain(Vec3(0, 0, 0), ra, mat.grain_density_kg_m3);
  auto b = engine::sphere_grain(Vec3(ra + r + 1e-6, 0, 0), r, mat.grain_density_kg_m3);
  a.velocity = Vec3(0.05, 0, 0);
  b.velocity = Vec3(-0.05, 0, 0);
  sim.add_grain(a);
  sim.add_grain(b);
  const double meff = a.mass * b.mass / (a.mass + b.mass);
  const double kn = physics::contact_normal_stiffness(ra, r, mat.contact_modulus_pa);
  const double expected = kPi * std::sqrt(meff / kn);  // half of 2π√(m_eff/kn)
  double t_start = -1, t_end = -1;
  for (int i = 0; i < 200000 && t_end < 0; ++i) {
    sim.step();
    const bool touching = sim.contact_count() > 0;
    if (touching && t_start < 0) t_start = sim.time() - sim.timestep();
    if (!touching && t_start >= 0) t_end = sim.time() - sim.timestep();
  }
  ASSERT_GT(t_end, 0.0) << "the spheres never separated";
  EXPECT_NEAR((t_end - t_start) / expected, 1.0, 0.01);
  // elastic: the relative velocity is reversed, momentum conserved
  const double va = sim.grain_velocities()[0].x(), vb = sim.grain_velocities()[1].x();
  EXPECT_NEAR(vb - va, 0.1, 0.1 * 0.01);
  EXPECT_NEAR(a.mass * va + b.mass * vb, a.mass * 0.05 - b.mass * 0.05, 1e-12 * a.mass);
}

TEST(ContactLaw, BondedPairOscillatesWithTheBondStiffness) {
  auto mat = test::elastic_material();
  engine::EngineOptions opt;
  opt.timestep_safety = 0.02;
  engine::Simulation sim(mat, opt);
  const double r = 1e-3, gap = 2e-5;
  auto a = engine::sphere_grain(Vec3(0, 0, 0), r, mat.grain_density_kg_m3);
  auto b = engine::sphere_grain(Vec3(2 * r + gap, 0, 0), r, mat.grain_density_kg_m3);
  b.velocity = Vec3(1e-4, 0, 0);  // small amplitude: the spheres never touch
  sim.add_grain(a);
  sim.add_grain(b);
  sim.add_bond(0, 1, 1e12, 1e12);
  const double meff = 0.5 * a.mass;
  const auto sec = physics::BondSection::of_radius(r);
  const double k = mat.bond_modulus_pa / (2 * r) * sec.area;
  const double period = 2 * kPi * std::sqrt(meff / k);
  // time between successive upward zero crossings of the relative velocity
  double prev = 1e-4, first = -1, second = -1;
  for (int i = 0; i < 400000 && second < 0; ++i) {
    sim.step();
    const double rel = sim.grain_velocities()[1].x() - sim.grain_velocities()[0].x();
    if (prev < 0 && rel >= 0) {
      if (first < 0)
        first = sim.time();
      else
        second = sim.time();
    }
    prev = rel;
    ASSERT_EQ(sim.contact_count(), 0u);
  }
  ASSERT_GT(second, 0);
  EXPECT_NEAR((second - first) / period, 1.0, 0.01);
}

// A sphere pressed on a plane by a normal load N, pulled sideways by T. With its rotation
// suppressed (huge rotational inertia) it must stick for T < μN and slide for T > μN.
double slide_distance(double t_over_mu_n) {
  model::Material mat;
  mat.friction_coefficient = 0.5;
  mat.local_damping = 0.7;
  engine::EngineOptions opt;
  opt.timestep_safety = 0.2;
  engine::Simulation sim(mat, opt);
  const double r = 1e-3;
  auto g = engine::sphere_grain(Vec3(0, 0, r * 0.999), r, mat.grain_density_kg_m3);
  g.principal_inertia *= 1e12;
  sim.add_grain(g);
  model::PlaneWall floor;
  floor.name = "floor";
  floor.normal = Vec3::UnitZ();
  floor.friction_coefficient = 0.5;
  sim.add_plane_wall(floor);
  const double N = 10.0;
  sim.external_forces()[0] = Vec3(0, 0, -N);
  sim.run(20000);  // settle under the normal load
  const double x0 = sim.grain_positions()[0].x();
  // ramp the tangential load slowly (no dynamic overshoot), then hold it
  const int ramp = 40000;
  for (int i = 1; i <= ramp; ++i) {
    sim.external_forces()[0] = Vec3(t_over_mu_n * 0.5 * N * i / ramp, 0, -N);
    sim.step();
  }
  sim.run(40000);
  return sim.grain_positions()[0].x() - x0;
}

TEST(ContactLaw, SphereOnPlaneSlidesExactlyAboveMuTimesNormalForce) {
  const double r = 1e-3;
  model::Material mat;
  const double ks = physics::wall_normal_stiffness(r, mat.contact_modulus_pa) / mat.stiffness_ratio;
  const double elastic = 0.5 * 10.0 / ks;  // shear spring stretch at T = μN
  const double stick = slide_distance(0.99);
  const double slip = slide_distance(1.01);
  EXPECT_LT(std::fabs(stick), 1.01 * elastic) << "stuck sphere moved more than its spring allows";
  EXPECT_GT(slip, 100.0 * elastic) << "sphere above the friction limit did not slide";
}

TEST(ContactLaw, ShearForceIsCappedAtMuFn) {
  physics::LinearContact law{1e6, 4e5, 0.6, 0.0};
  Vec3 fs = Vec3::Zero();
  const Vec3 n = Vec3::UnitX();
  for (int i = 0; i < 100; ++i) {
    const auto r = physics::linear_contact_step(law, n, 1e-6, Vec3(0, 1.0, 0), 0.0, 1e-6, fs);
    EXPECT_LE(fs.norm(), 0.6 * 1e6 * 1e-6 * (1 + 1e-12));
    if (i == 99) {
      EXPECT_TRUE(r.sliding);
    }
  }
}

}  // namespace
}  // namespace arenite
