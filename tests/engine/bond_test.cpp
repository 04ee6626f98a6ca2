// tests/engine/bond_test.cpp — the parallel bond against hand calculations: breakage at
// exactly the tensile and the shear strength, moment stiffnesses I·k̄n and J·k̄s.
#include <gtest/gtest.h>

#include <cmath>

#include "engine_test_util.hpp"

namespace arenite {
namespace {

struct KinematicPair {
  engine::Simulation sim;
  double r = 1e-3;
  physics::BondSection section;
  double kn_area = 0, ks_area = 0;
  explicit KinematicPair(double sigma_c, double tau_c, double dt = 1e-8)
      : sim(test::elastic_material(), [&] {
          engine::EngineOptions o;
          o.fixed_timestep_s = dt;
          return o;
        }()) {
    auto a = engine::sphere_grain(Vec3(0, 0, 0), r, 2120);
    auto b = engine::sphere_grain(Vec3(2 * r, 0, 0), r, 2120);
    a.fixed = b.fixed = true;  // both move only as prescribed
    sim.add_grain(a);
    sim.add_grain(b);
    sim.add_bond(0, 1, sigma_c, tau_c);
    section = physics::BondSection::of_radius(r);
    kn_area = sim.material().bond_modulus_pa / (2 * r);
    ks_area = kn_area / sim.material().stiffness_ratio;
  }
};

TEST(ParallelBond, BreaksInTensionWhenNormalStressReachesStrength) {
  const double sigma_c = 120e6;
  KinematicPair p(sigma_c, 1e12);
  p.sim.set_grain_velocity(1, Vec3(1e-2, 0, 0));
  double last_force = 0.0;
  for (int i = 0; i < 2000000 && p.sim.intact_bond_count() == 1; ++i) {
    p.sim.step();
    if (p.sim.intact_bond_count() == 1) last_force = p.sim.bond(0).state.normal_force;
  }
  ASSERT_EQ(p.sim.intact_bond_count(), 0u);
  ASSERT_EQ(p.sim.cracks().size(), 1u);
  const auto& crack = p.sim.cracks()[0];
  EXPECT_EQ(crack.mode, engine::CrackMode::Tensile);
  EXPECT_NEAR(last_force / (sigma_c * p.section.area), 1.0, 1e-3);
  EXPECT_NEAR(crack.tensile_stress_pa / sigma_c, 1.0, 1e-3);
  // force = k̄n A Δun before the break; the crack sits at the bond centre
  const double stretch = p.sim.grain_positions()[1].x() - 2 * p.r;
  EXPECT_NEAR(crack.position.x(), p.r + 0.5 * stretch, 1e-3 * p.r);
  EXPECT_NEAR(std::fabs(crack.normal.x()), 1.0, 1e-9);
  EXPECT_NEAR(last_force, p.kn_area * p.section.area * stretch, 1e-3 * last_force);
}

TEST(ParallelBond, BreaksInShearWhenShearStressReachesStrength) {
  const double tau_c = 80e6;
  KinematicPair p(1e12, tau_c);
  p.sim.set_grain_velocity(1, Vec3(0, 1e-2, 0));
  double last_shear = 0.0;
  for (int i = 0; i < 4000000 && p.sim.intact_bond_count() == 1; ++i) {
    p.sim.step();
    if (p.sim.intact_bond_count() == 1) last_shear = p.sim.bond(0).state.shear_force.norm();
  }
  ASSERT_EQ(p.sim.cracks().size(), 1u);
  EXPECT_EQ(p.sim.cracks()[0].mode, engine::CrackMode::Shear);
  EXPECT_NEAR(last_shear / (tau_c * p.section.area), 1.0, 1e-3);
  EXPECT_EQ(p.sim.cracks_of_mode(engine::CrackMode::Shear), 1u);
}

TEST(ParallelBond, TwistingMomentFollowsJTimesShearStiffness) {
  KinematicPair p(1e12, 1e12);
  const double w = 2.0;  // rad/s about the bond axis
  p.sim.set_grain_angular_velocity(1, Vec3(w, 0, 0));
  p.sim.run(1000);
  const double theta = w * p.sim.time();
  const auto b = p.sim.bond(0);
  EXPECT_NEAR(b.state.twist_moment / (p.ks_area * p.section.polar * theta), 1.0, 1e-3);
  EXPECT_NEAR(b.state.bending_moment.norm(), 0.0, 1e-12);
  EXPECT_NEAR(b.shear_stress_pa, std::fabs(b.state.twist_moment) * p.r / p.section.polar,
              1e-6 * b.shear_stress_pa);
}

TEST(ParallelBond, BendingMomentFollowsITimesNormalStiffness) {
  KinematicPair p(1e12, 1e12);
  const double w = 2.0;  // rad/s about an axis normal to the bond
  p.sim.set_grain_angular_velocity(1, Vec3(0, 0, w));
  p.sim.run(1000);
  const double theta = w * p.sim.time();
  const auto b = p.sim.bond(0);
  EXPECT_NEAR(b.state.bending_moment.z() / (p.kn_area * p.section.inertia * theta), 1.0, 1e-3);
  // tensile peak stress = F/A + |M| R / I includes the bending part
  EXPECT_NEAR(b.tensile_stress_pa,
              b.state.normal_force / p.section.area +
                  b.state.bending_moment.norm() * p.r / p.section.inertia,
              1e-6 * std::fabs(b.tensile_stress_pa));
}

TEST(ParallelBond, StrengthsAndSpheresAreValidated) {
  engine::Simulation sim(test::elastic_material());
  sim.add_grain(engine::sphere_grain(Vec3(0, 0, 0), 1e-3, 2120));
  sim.add_grain(engine::sphere_grain(Vec3(2e-3, 0, 0), 1e-3, 2120));
  EXPECT_THROW(sim.add_bond(0, 1, -1.0, 1e6), std::invalid_argument);
  EXPECT_THROW(sim.add_bond(0, 1, 1e6, 0.0), std::invalid_argument);
  EXPECT_THROW(sim.add_bond(0, 7, 1e6, 1e6), std::invalid_argument);
  EXPECT_THROW(sim.add_bond(0, 0, 1e6, 1e6), std::invalid_argument);
  EXPECT_NO_THROW(sim.add_bond(0, 1, 1e6, 1e6));
}

}  // namespace
}  // namespace arenite
