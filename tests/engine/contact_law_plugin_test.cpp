// tests/engine/contact_law_plugin_test.cpp — docs/extending.md's "Adding a contact law",
// exercised: a law defined only here (a frictionless Hertz normal spring) is plugged into
// the engine through physics::ContactLawInterface and reproduces its own analytic
// results in a two-grain collision and a sphere–wall impact: the maximum overlap and the
// contact duration of Hertz impact theory, the rebound speed, the energy budget closing
// with the law's strain energy, and the time step from the law's stiffness.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "arenite/physics/contact_law.hpp"
#include "engine_test_util.hpp"

namespace arenite {
namespace {

/// Hertz (Johnson 1985, §4.2): F = (4/3) E* √R* δ^{3/2}, strain energy (8/15) E* √R*
/// δ^{5/2}, R* = Ra Rb/(Ra+Rb) (a wall: R* = Ra); no shear, no dashpot. For the time
/// step it reports the tangent stiffness 2 E* √(R* δ) at δ = 10⁻³ R*.
class HertzNormalLaw final : public physics::ContactLawInterface {
 public:
  explicit HertzNormalLaw(double contact_modulus_pa) : e_star_(contact_modulus_pa) {}
  bool needs_effective_mass() const override { return false; }
  physics::ContactStiffness pair_stiffness(double ra, double rb) const override {
    return stiffness(reduced(ra, rb));
  }
  physics::ContactStiffness wall_stiffness(double r) const override { return stiffness(r); }
  physics::ContactResult pair_step(const physics::ContactPair& p, const Vec3& n, double overlap,
                                   const Vec3&, double, double, Vec3& shear) const override {
    return step(reduced(p.ra, p.rb), n, overlap, shear);
  }
  physics::ContactResult wall_step(const physics::ContactPair& p, const Vec3& n, double overlap,
                                   const Vec3&, double, double, Vec3& shear) const override {
    return step(p.ra, n, overlap, shear);
  }
  double pair_strain_energy(const physics::ContactPair& p, double overlap,
                            const Vec3&) const override {
    return energy(reduced(p.ra, p.rb), overlap);
  }
  double wall_strain_energy(const physics::ContactPair& p, double overlap,
                            const Vec3&) const override {
    return energy(p.ra, overlap);
  }

 private:
  static double reduced(double ra, double rb) { return ra * rb / (ra + rb); }
  physics::ContactStiffness stiffness(double r_star) const {
    return {2.0 * e_star_ * std::sqrt(r_star * 1e-3 * r_star), 0.0};
  }
  physics::ContactResult step(double r_star, const Vec3& n, double overlap, Vec3& shear) const {
    shear.setZero();
    physics::ContactResult r;
    r.normal_force = 4.0 / 3.0 * e_star_ * std::sqrt(r_star) * std::pow(overlap, 1.5);
    r.force_on_a = -r.normal_force * n;
    r.strain_energy = energy(r_star, overlap);
    return r;
  }
  double energy(double r_star, double overlap) const {
    return 8.0 / 15.0 * e_star_ * std::sqrt(r_star) * std::pow(overlap, 2.5);
  }
  double e_star_;
};

/// Hertz impact at relative speed v: δmax = (15 m* v² / (16 E* √R*))^{2/5}, duration
/// 2 (δmax/v) ∫₀¹ dx/√(1 − x^{5/2}) (the integral by the midpoint rule after x = 1 − u²,
/// which removes the end singularity).
struct HertzImpact {
  double max_overlap, duration;
};
HertzImpact hertz_impact(double m_star, double r_star, double e_star, double v) {
  const double dmax = std::pow(15.0 * m_star * v * v / (16.0 * e_star * std::sqrt(r_star)), 0.4);
  double integral = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double u = (i + 0.5) / n, x = 1.0 - u * u;
    integral += 2.0 * u / std::sqrt(1.0 - std::pow(x, 2.5)) / n;
  }
  return {dmax, 2.0 * dmax / v * integral};
}

constexpr double kEStar = 9.3e9;  // Pa

TEST(ContactLawPlugin, TwoGrainHertzCollisionMatchesImpactTheory) {
  auto mat = test::elastic_material();
  engine::EngineOptions opt;
  opt.timestep_safety = 0.02;  // resolve the contact finely
  engine::Simulation sim(mat, opt);
  sim.set_contact_law(std::make_shared<const HertzNormalLaw>(kEStar));
  const double ra = 1.3e-3, rb = 1e-3, v = 0.05;
  auto a = engine::sphere_grain(Vec3(0, 0, 0), ra, mat.grain_density_kg_m3);
  auto b = engine::sphere_grain(Vec3(ra + rb + 1e-6, 0, 0), rb, mat.grain_density_kg_m3);
  a.velocity = Vec3(v, 0, 0);
  b.velocity = Vec3(-v, 0, 0);
  sim.add_grain(a);
  sim.add_grain(b);
  const double m_star = a.mass * b.mass / (a.mass + b.mass);
  const double r_star = ra * rb / (ra + rb);
  const auto expected = hertz_impact(m_star, r_star, kEStar, 2 * v);

  double t_start = -1, t_end = -1, max_overlap = 0;
  for (int i = 0; i < 100000 && t_end < 0; ++i) {
    sim.step();
    if (i == 0) {
      // the time step follows the law's stiffness (one pair, no shear stiffness)
      const double k = 2.0 * kEStar * std::sqrt(r_star * 1e-3 * r_star);
      EXPECT_DOUBLE_EQ(sim.timestep(), 0.02 * std::sqrt(b.mass / k));
    }
    const auto& x = sim.grain_positions();
    max_overlap = std::max(max_overlap, ra + rb - (x[1] - x[0]).norm());
    const bool touching = sim.contact_count() > 0;
    if (touching && t_start < 0) t_start = sim.time() - sim.timestep();
    if (!touching && t_start >= 0) t_end = sim.time() - sim.timestep();
  }
  ASSERT_GT(t_end, 0.0) << "the grains never separated";
  EXPECT_NEAR(max_overlap / expected.max_overlap, 1.0, 0.01);
  EXPECT_NEAR((t_end - t_start) / expected.duration, 1.0, 0.02);
  // elastic and frictionless: velocities exchanged by the momentum balance, no spin
  const double va = sim.grain_velocities()[0].x(), vb = sim.grain_velocities()[1].x();
  EXPECT_NEAR(vb - va, 2 * v, 1e-3 * 2 * v);
  EXPECT_NEAR(a.mass * va + b.mass * vb, a.mass * v - b.mass * v, 1e-9 * a.mass * v);
  EXPECT_EQ(sim.grain_angular_velocities()[0].norm(), 0.0);
  // the budget closes with the law's strain energy
  EXPECT_LT(std::fabs(sim.energy().closure_error()), 1e-3);
}

TEST(ContactLawPlugin, SphereWallHertzImpactMatchesImpactTheory) {
  auto mat = test::elastic_material();
  engine::EngineOptions opt;
  opt.timestep_safety = 0.02;
  engine::Simulation sim(mat, opt);
  sim.set_contact_law(std::make_shared<const HertzNormalLaw>(kEStar));
  const double r = 1e-3, v = 0.1;
  auto g = engine::sphere_grain(Vec3(0, 0, r + 1e-6), r, mat.grain_density_kg_m3);
  g.velocity = Vec3(0, 0, -v);
  sim.add_grain(g);
  model::PlaneWall floor;
  floor.name = "floor";
  floor.normal = Vec3::UnitZ();
  sim.add_plane_wall(floor);
  const auto expected = hertz_impact(g.mass, r, kEStar, v);

  double t_start = -1, t_end = -1, max_overlap = 0;
  for (int i = 0; i < 100000 && t_end < 0; ++i) {
    sim.step();
    max_overlap = std::max(max_overlap, r - sim.grain_positions()[0].z());
    const bool touching = sim.plane_walls()[0].contacts > 0;
    if (touching && t_start < 0) t_start = sim.time() - sim.timestep();
    if (!touching && t_start >= 0) t_end = sim.time() - sim.timestep();
  }
  ASSERT_GT(t_end, 0.0) << "the sphere never left the wall";
  EXPECT_NEAR(max_overlap / expected.max_overlap, 1.0, 0.01);
  EXPECT_NEAR((t_end - t_start) / expected.duration, 1.0, 0.02);
  EXPECT_NEAR(sim.grain_velocities()[0].z(), v, 1e-3 * v);
  EXPECT_LT(std::fabs(sim.energy().closure_error()), 1e-3);
}

TEST(ContactLawPlugin, NullRestoresTheMaterialsLinearLaw) {
  auto mat = test::elastic_material();
  engine::Simulation plain(mat), restored(mat);
  restored.set_contact_law(std::make_shared<const HertzNormalLaw>(kEStar));
  restored.set_contact_law(nullptr);
  for (auto* s : {&plain, &restored}) {
    auto a = engine::sphere_grain(Vec3(0, 0, 0), 1e-3, mat.grain_density_kg_m3);
    auto b = engine::sphere_grain(Vec3(1.99e-3, 0, 0), 1e-3, mat.grain_density_kg_m3);
    s->add_grain(a);
    s->add_grain(b);
    s->run(20);
  }
  EXPECT_EQ(plain.grain_forces()[0], restored.grain_forces()[0]);
  EXPECT_EQ(plain.timestep(), restored.timestep());
}

}  // namespace
}  // namespace arenite
