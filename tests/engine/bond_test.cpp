// tests/engine/bond_test.cpp — the parallel bond against hand calculations: breakage at
// exactly the tensile and the shear strength, moment stiffnesses I·k̄n and J·k̄s, the
// friction term of the shear strength (τ̄c = c̄ − σ̄ tan φ̄) and the moment contribution
// factor β̄.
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
  explicit KinematicPair(double sigma_c, double tau_c, double dt = 1e-8,
                         model::Material material = test::elastic_material())
      : sim(material, [&] {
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

model::Material bond_options(double friction_deg, double moment_factor) {
  model::Material m = test::elastic_material();
  m.bond_friction_angle_rad = friction_deg * 3.14159265358979323846 / 180.0;
  m.bond_moment_contribution = moment_factor;
  return m;
}

// Steps until the bond breaks; returns the last intact state.
physics::BondState pull_until_broken(KinematicPair& p, int max_steps) {
  physics::BondState last = p.sim.bond(0).state;
  for (int i = 0; i < max_steps && p.sim.intact_bond_count() == 1; ++i) {
    p.sim.step();
    if (p.sim.intact_bond_count() == 1) last = p.sim.bond(0).state;
  }
  return last;
}

// φ̄ = 45°, pure pull: the shear strength c̄ − (F̄n/A) tan φ̄ falls to zero at
// F̄n/A = c̄ / tan φ̄ = c̄, below σ̄c: the bond breaks in shear at F̄n = c̄ A.
TEST(ParallelBondFriction, APullBreaksInShearWhenTensionCancelsTheCohesion) {
  const double c = 50e6;
  KinematicPair p(120e6, c, 1e-8, bond_options(45.0, 1.0));
  p.sim.set_grain_velocity(1, Vec3(0.25, 0, 0));  // about 2 000 steps to the break
  const auto last = pull_until_broken(p, 100000);
  ASSERT_EQ(p.sim.cracks().size(), 1u);
  EXPECT_EQ(p.sim.cracks()[0].mode, engine::CrackMode::Shear);
  EXPECT_NEAR(last.normal_force / (c * p.section.area), 1.0, 1e-3);
}

// φ̄ = 30°: compressed by Δun (F̄n = −k̄n A Δun, by hand: σ̄ = −93 MPa), then sheared:
// the bond holds until |F̄s|/A = c̄ − (F̄n/A) tan 30° (about 2.3 c̄; F̄n drifts by about 2 %
// as the shear turns the bond axis), then breaks in shear.
TEST(ParallelBondFriction, CompressionRaisesTheShearStrengthByTanPhi) {
  const double c = 40e6, dt = 1e-8, speed = 0.5;  // about 2 000 steps each way
  const double tan_phi = std::tan(30.0 * 3.14159265358979323846 / 180);
  KinematicPair p(1e12, c, dt, bond_options(30.0, 1.0));
  p.sim.set_grain_velocity(1, Vec3(-speed, 0, 0));
  const int n_press = 2000;
  p.sim.run(n_press);
  const double fn_hand = -p.kn_area * p.section.area * speed * n_press * dt;
  EXPECT_NEAR(p.sim.bond(0).state.normal_force / fn_hand, 1.0, 1e-3);
  EXPECT_GT(c - fn_hand / p.section.area * tan_phi, 2.2 * c);
  p.sim.set_grain_velocity(1, Vec3(0, 2 * speed, 0));
  const auto last = pull_until_broken(p, 100000);
  ASSERT_EQ(p.sim.cracks().size(), 1u);
  EXPECT_EQ(p.sim.cracks()[0].mode, engine::CrackMode::Shear);
  EXPECT_NEAR(last.normal_force / fn_hand, 1.0, 0.03);
  const double tau_c = c - last.normal_force / p.section.area * tan_phi;
  EXPECT_NEAR(last.shear_force.norm() / (tau_c * p.section.area), 1.0, 2e-3);
  // the same pair without friction breaks at c̄
  KinematicPair q(1e12, c, dt, bond_options(0.0, 1.0));
  q.sim.set_grain_velocity(1, Vec3(-speed, 0, 0));
  q.sim.run(n_press);
  q.sim.set_grain_velocity(1, Vec3(0, 2 * speed, 0));
  const auto last_q = pull_until_broken(q, 100000);
  EXPECT_NEAR(last_q.shear_force.norm() / (c * q.section.area), 1.0, 2e-3);
}

// β̄ = 0.5 on bending: σ̄ = β̄ |M̄b| R̄/I reaches σ̄c at |M̄b| = σ̄c I/(β̄ R̄), twice the
// moment of the full contribution; the reported stress is β̄'s.
TEST(ParallelBondMomentFactor, HalfTheBendingContributionDoublesTheBreakingMoment) {
  const double sigma_c = 60e6;
  KinematicPair p(sigma_c, 1e12, 1e-8, bond_options(0.0, 0.5));
  p.sim.set_grain_angular_velocity(1, Vec3(0, 0, 500.0));  // about 2 600 steps
  const auto last = pull_until_broken(p, 100000);
  ASSERT_EQ(p.sim.cracks().size(), 1u);
  EXPECT_EQ(p.sim.cracks()[0].mode, engine::CrackMode::Tensile);
  const double m_hand = sigma_c * p.section.inertia / (0.5 * p.r);
  EXPECT_NEAR(last.bending_moment.norm() / m_hand, 1.0, 2e-3);
  EXPECT_NEAR(p.sim.cracks()[0].tensile_stress_pa / sigma_c, 1.0, 2e-3);
}

// β̄ = 0.25 on twisting: τ̄ = β̄ |M̄t| R̄/J reaches c̄ at |M̄t| = c̄ J/(β̄ R̄).
TEST(ParallelBondMomentFactor, TwistingBreaksAtTheFactoredMoment) {
  const double c = 30e6;
  KinematicPair p(1e12, c, 1e-8, bond_options(0.0, 0.25));
  p.sim.set_grain_angular_velocity(1, Vec3(1000.0, 0, 0));  // about 3 200 steps
  const auto last = pull_until_broken(p, 100000);
  ASSERT_EQ(p.sim.cracks().size(), 1u);
  EXPECT_EQ(p.sim.cracks()[0].mode, engine::CrackMode::Shear);
  const double m_hand = c * p.section.polar / (0.25 * p.r);
  EXPECT_NEAR(std::fabs(last.twist_moment) / m_hand, 1.0, 2e-3);
}

// The defaults are the law without the options: the same failure for any state.
TEST(ParallelBondOptions, DefaultsAreTheLawWithoutThem) {
  const physics::ParallelBondLaw with(model::Material{}), without;
  EXPECT_EQ(with.tan_friction(), 0.0);
  EXPECT_EQ(with.moment_factor(), 1.0);
  const auto sec = physics::BondSection::of_radius(1e-4);
  physics::BondState st;
  st.normal_force = -2.0;
  st.shear_force = Vec3(0.3, -0.1, 0.0);
  st.twist_moment = 1e-5;
  st.bending_moment = Vec3(0, 2e-5, 1e-5);
  for (double c : {1e5, 1e6, 1e7, 1e8}) {
    EXPECT_EQ(physics::bond_failure(sec, st, c, c, with), physics::bond_failure(sec, st, c, c));
  }
  EXPECT_EQ(with.tensile_stress(sec, st), physics::bond_tensile_stress(sec, st));
  EXPECT_EQ(with.shear_stress(sec, st), physics::bond_shear_stress(sec, st));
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
