// tests/engine/path_equivalence_test.cpp — the engine's three ways of computing an
// interaction agree: the general (clump) path, the one-sphere path and its four-wide
// bond kernel give the same forces and torques for the same bonded and contacting
// spheres, and the kernel gives what the scalar parallel-bond law gives, whatever lane or
// group a bond is computed in.
//
// The differences are counted in ulps of the largest component of the quantity compared
// (a component near zero after cancellation has no meaningful ulp of its own).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "arenite/engine/bond_kernel4.hpp"
#include "arenite/physics/parallel_bond_law.hpp"
#include "engine_test_util.hpp"

namespace arenite::engine {
/// Test access: one-sphere grains sent through the general (clump) path.
struct SimulationAccess {
  static void use_general_path(Simulation& s) { s.all_single_spheres_ = false; }
};
}  // namespace arenite::engine

namespace arenite {
namespace {

/// The bond law is one text (physics/parallel_bond_law.hpp, a template over double and
/// four lanes) that both paths call with the same expressions in the same order, so bonds
/// agree bit for bit. Before the laws had one owner they did not: the general path took
/// the shear stiffness as kn / K and the kernel as kn · (1/K), the two derived n and k̄n
/// with different roundings (2 ulps on forces), and the general path's lever arms
/// c − x_grain, rounded at the scale of the coordinates, gave torques 632 ulps of the
/// largest torque apart after 40 steps.
///
/// Sphere-pair contacts: both paths run one template of the force pass (OwnedArrays over
/// GrainKin or SphereKin) with the same expressions, and the build contracts no multiply-add
/// (-ffp-contract=off), so contacts agree bit for bit too. Before both, the two loops were
/// copies that the compiler contracted and vectorised differently (-march=native fuses
/// multiply-adds): the torques' x and y components were 631.5 ulps of the largest torque
/// apart on the first step, and the drift moved the forces by 1 ulp within 40 steps.

/// A small deterministic generator (the test must not depend on the library's).
struct Lcg {
  std::uint64_t s;
  double uniform() {  // [0, 1)
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) * 0x1.0p-53;
  }
  double symmetric(double a) { return a * (2.0 * uniform() - 1.0); }
  Vec3 vec(double a) { return Vec3(symmetric(a), symmetric(a), symmetric(a)); }
};

/// |a − b|∞ in ulps of max(|a|∞, |b|∞) over a list of vectors (0 when both are zero).
double ulps_apart(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double worst = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    worst = std::max(worst, (a[i] - b[i]).cwiseAbs().maxCoeff());
    scale = std::max({scale, a[i].cwiseAbs().maxCoeff(), b[i].cwiseAbs().maxCoeff()});
  }
  if (worst == 0.0) return 0.0;
  const double ulp = std::nextafter(scale, std::numeric_limits<double>::infinity()) - scale;
  return worst / ulp;
}

/// 27 one-sphere grains on a jittered 3×3×3 grid: neighbours overlap (contacts with
/// friction and a dashpot), the x-neighbours are also bonded (some weakly, so they break
/// during the run), every grain moves and spins, the bottom layer presses on a wall.
engine::Simulation make_scene(bool touching) {
  model::Material m;  // Table 1, with a contact dashpot
  m.contact_damping_ratio = 0.2;
  engine::EngineOptions o;
  o.threads = 1;
  o.fixed_timestep_s = 2e-8;
  engine::Simulation sim(m, o);
  Lcg rng{12345};
  const double r = 1e-3, h = touching ? 1.96e-3 : 2.2e-3;
  for (int z = 0; z < 3; ++z)
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 3; ++x) {
        auto g = engine::sphere_grain(Vec3(x * h, y * h, z * h) + rng.vec(2e-5),
                                      r * (1.0 + rng.symmetric(0.04)), m.grain_density_kg_m3);
        g.velocity = rng.vec(0.05);
        g.angular_velocity = rng.vec(60.0);
        sim.add_grain(g);
      }
  for (std::uint32_t i = 0; i < 27; ++i) {
    if (i % 3 == 2) continue;
    const double strength = (i % 5 == 0) ? 4e6 : 120e6;  // a few break in the run
    sim.add_bond(i, i + 1, strength, strength);
  }
  model::PlaneWall floor;
  floor.name = "floor";
  floor.point = Vec3(0, 0, -0.99e-3);
  floor.normal = Vec3::UnitZ();
  floor.friction_coefficient = 0.4;
  sim.add_plane_wall(floor);
  return sim;
}

struct PathRun {
  double first_force_ulps = 0.0, first_torque_ulps = 0.0, force_ulps = 0.0, torque_ulps = 0.0;
  std::size_t contacts = 0, bonds_before = 0, bonds_after = 0, wall_contacts = 0;
  engine::EnergyBudget single_energy, general_energy;
  std::size_t single_cracks = 0, general_cracks = 0;
};

/// The scene through both paths, 40 steps, comparing the forces and torques of every step.
PathRun run_both_paths(bool touching) {
  auto single = make_scene(touching);
  auto general = make_scene(touching);
  engine::SimulationAccess::use_general_path(general);
  PathRun out;
  out.bonds_before = single.intact_bond_count();
  for (int step = 0; step < 40; ++step) {
    single.step();
    general.step();
    const double fu = ulps_apart(single.grain_forces(), general.grain_forces());
    const double tu = ulps_apart(single.grain_torques(), general.grain_torques());
    if (step == 0) {
      out.first_force_ulps = fu;
      out.first_torque_ulps = tu;
    }
    out.force_ulps = std::max(out.force_ulps, fu);
    out.torque_ulps = std::max(out.torque_ulps, tu);
    out.contacts = std::max(out.contacts, single.contact_count());
    out.wall_contacts = std::max<std::size_t>(out.wall_contacts, single.plane_walls()[0].contacts);
  }
  out.bonds_after = single.intact_bond_count();
  out.single_energy = single.energy();
  out.general_energy = general.energy();
  out.single_cracks = single.cracks().size();
  out.general_cracks = general.cracks().size();
  return out;
}

TEST(PathEquivalence, BondedSpheresGiveBitwiseEqualForcesTorquesAndEnergyOnBothPaths) {
  const PathRun r = run_both_paths(false);
  // the scene exercises what it claims to: bonds that hold, bonds that break, a wall
  EXPECT_EQ(r.contacts, 0u);
  EXPECT_LT(r.bonds_after, r.bonds_before);
  EXPECT_GT(r.bonds_after, 0u);
  EXPECT_GT(r.wall_contacts, 0u);
  EXPECT_EQ(r.force_ulps, 0.0);
  EXPECT_EQ(r.torque_ulps, 0.0);
  EXPECT_EQ(r.single_cracks, r.general_cracks);
  EXPECT_EQ(r.single_energy.contact_strain, r.general_energy.contact_strain);
  EXPECT_EQ(r.single_energy.bond_strain, r.general_energy.bond_strain);
  EXPECT_EQ(r.single_energy.bond_breakage, r.general_energy.bond_breakage);
  EXPECT_EQ(r.single_energy.friction, r.general_energy.friction);
  EXPECT_EQ(r.single_energy.dashpot, r.general_energy.dashpot);
}

TEST(PathEquivalence, ContactingSpheresGiveBitwiseEqualForcesTorquesAndEnergyOnBothPaths) {
  const PathRun r = run_both_paths(true);
  EXPECT_GE(r.contacts, 20u);
  EXPECT_LT(r.bonds_after, r.bonds_before);
  EXPECT_GT(r.wall_contacts, 0u);
  EXPECT_EQ(r.first_force_ulps, 0.0);
  EXPECT_EQ(r.first_torque_ulps, 0.0);
  EXPECT_EQ(r.force_ulps, 0.0);
  EXPECT_EQ(r.torque_ulps, 0.0);
  EXPECT_EQ(r.single_cracks, r.general_cracks);
  EXPECT_EQ(r.single_energy.contact_strain, r.general_energy.contact_strain);
  EXPECT_EQ(r.single_energy.bond_strain, r.general_energy.bond_strain);
  EXPECT_EQ(r.single_energy.friction, r.general_energy.friction);
  EXPECT_EQ(r.single_energy.dashpot, r.general_energy.dashpot);
}

// ---- the four-wide kernel against the scalar law -------------------------------------

struct KernelScene {
  std::vector<engine::GrainKin> kin;
  std::vector<std::uint32_t> a, b, slot;
  std::vector<std::uint8_t> intact, broke;
  std::vector<double> sigma_c, tau_c, radius;
  std::vector<physics::BondState> state;
  std::vector<Vec3> other;
  engine::simd4::BondArrays arrays() {
    return {kin.data(),   a.data(),      b.data(),     slot.data(),  intact.data(), sigma_c.data(),
            tau_c.data(), radius.data(), state.data(), other.data(), broke.data()};
  }
};

/// Seven bonds between eight moving grains, each with some history (forces and moments
/// already in the springs); bond 5 is weak enough to break, bond 6 is already broken.
KernelScene make_kernel_scene() {
  KernelScene s;
  Lcg rng{777};
  for (int i = 0; i < 8; ++i) {
    engine::GrainKin k;
    k.x = Vec3(2e-3 * i, 0, 0) + rng.vec(5e-5);
    k.r = 1e-3 * (1.0 + rng.symmetric(0.1));
    k.v = rng.vec(0.05);
    k.w = rng.vec(60.0);
    s.kin.push_back(k);
  }
  for (std::uint32_t k = 0; k < 7; ++k) {
    // alternate which side is the lower sphere (the owner)
    s.a.push_back(k % 2 ? k + 1 : k);
    s.b.push_back(k % 2 ? k : k + 1);
    s.slot.push_back(k);
    s.intact.push_back(k == 6 ? 0 : 1);
    s.broke.push_back(0);
    s.sigma_c.push_back(k == 5 ? 1e3 : 120e6);
    s.tau_c.push_back(k == 5 ? 1e3 : 120e6);
    s.radius.push_back(0.9e-3 * (1.0 + rng.symmetric(0.1)));
    physics::BondState st;
    if (k != 6) {
      st.normal_force = rng.symmetric(2.0);
      st.shear_force = rng.vec(1.0);
      st.twist_moment = rng.symmetric(1e-4);
      st.bending_moment = rng.vec(1e-4);
    }
    s.state.push_back(st);
  }
  s.other.assign(2 * 7, Vec3::Zero());
  return s;
}

/// One bond by the scalar law (ParallelBondLaw's templates with T = double), with the one-sphere
/// kinematics (spheres at their grains' centres): force and torque on the owner, on the other
/// grain, the new state and the failure code.
struct ScalarBond {
  physics::BondState state;
  Vec3 own_force, own_torque, other_force, other_torque;
  int failure = 0;
};
ScalarBond scalar_bond(const KernelScene& s, std::uint32_t k, const physics::ParallelBondLaw& law,
                       double dt) {
  const auto& A = s.kin[s.a[k]];
  const auto& B = s.kin[s.b[k]];
  const auto geo = physics::bond_geometry(physics::lanes(B.x - A.x), A.r, B.r);
  // the one-sphere kinematics in the law's scalar text (physics::V3, no Eigen: its
  // vectorised products round differently)
  const auto& n = geo.n;
  const auto wa = physics::lanes(A.w), wb = physics::lanes(B.w);
  const auto v =
      (physics::lanes(B.v) - physics::lanes(A.v)) - physics::cross(geo.lb * wb + geo.la * wa, n);
  const auto sec = physics::BondSection::of_radius(s.radius[k]);
  const double kn = law.normal_stiffness(geo.inv_radius_sum);
  ScalarBond out;
  auto st = physics::lanes(s.state[k]);
  law.advance(sec, kn, law.shear_stiffness(kn), n, v, wb - wa, 0.5 * physics::dot(wa + wb, n), dt,
              st);
  const auto fail = law.failure(sec, st, s.sigma_c[k], s.tau_c[k]);
  out.failure = fail.tensile ? 1 : (fail.sheared ? 2 : 0);
  out.state = physics::bond_state(st);
  const Vec3 f = physics::vec3(physics::ParallelBondLaw::force_on_a(st, n));
  const auto m = physics::ParallelBondLaw::moment_on_a(st, n);
  const auto nxs = physics::cross(n, st.shear_force);
  const Vec3 ta = physics::vec3(geo.la * nxs + m), tb = physics::vec3(geo.lb * nxs - m);
  const bool a_owns = s.a[k] < s.b[k];
  out.own_force = a_owns ? f : Vec3(-f);
  out.own_torque = a_owns ? ta : tb;
  out.other_force = -out.own_force;
  out.other_torque = a_owns ? tb : ta;
  return out;
}

std::vector<Vec3> flatten(const physics::BondState& st) {
  return {Vec3(st.normal_force, st.twist_moment, 0.0), st.shear_force, st.bending_moment};
}

TEST(PathEquivalence, FourWideKernelMatchesTheScalarLawInEveryLaneAndGroup) {
  const model::Material m;
  const engine::simd4::BondConstants c{2e-8, physics::ParallelBondLaw(m)};
  const KernelScene base = make_kernel_scene();
  // reference: the scalar law, bond by bond
  std::vector<ScalarBond> ref;
  for (std::uint32_t k = 0; k < 7; ++k) ref.push_back(scalar_bond(base, k, c.law, c.dt));
  ASSERT_NE(ref[5].failure, 0);
  for (std::uint32_t k = 0; k < 5; ++k) ASSERT_EQ(ref[k].failure, 0);

  // groupings: all seven from each start (4 + 3, 1 + 4 + 2, …) and one by one
  double worst = 0.0;
  for (int group = 1; group <= 4; ++group) {
    for (std::uint32_t start = 0; start < 4; ++start) {
      KernelScene s = make_kernel_scene();
      auto arrays = s.arrays();
      std::vector<Vec3> own(2 * 7, Vec3::Constant(std::nan("")));
      bool any = false;
      std::uint32_t k = 0;
      if (start > 0) {  // a first group of `start` bonds, then groups of `group`
        any |= engine::simd4::bond_step4(arrays, c, 0, static_cast<int>(start), own.data());
        k = start;
      }
      for (; k < 7; k += static_cast<std::uint32_t>(group)) {
        const int count = static_cast<int>(std::min<std::uint32_t>(group, 7 - k));
        any |= engine::simd4::bond_step4(arrays, c, k, count, own.data() + 2 * k);
      }
      EXPECT_TRUE(any);
      for (std::uint32_t b = 0; b < 6; ++b) {
        SCOPED_TRACE(testing::Message()
                     << "group " << group << ", start " << start << ", bond " << b);
        EXPECT_EQ(s.broke[b], ref[b].failure);
        if (b == 5) {
          // it broke: nothing on either side, the state kept for the crack record
          EXPECT_EQ(s.other[2 * b], Vec3::Zero());
          EXPECT_EQ(s.other[2 * b + 1], Vec3::Zero());
          worst = std::max(worst, ulps_apart(flatten(s.state[b]), flatten(ref[b].state)));
          continue;
        }
        worst = std::max(worst, ulps_apart(flatten(s.state[b]), flatten(ref[b].state)));
        worst = std::max(worst, ulps_apart({own[2 * b]}, {ref[b].own_force}));
        worst = std::max(worst, ulps_apart({own[2 * b + 1]}, {ref[b].own_torque}));
        worst = std::max(worst, ulps_apart({s.other[2 * b]}, {ref[b].other_force}));
        worst = std::max(worst, ulps_apart({s.other[2 * b + 1]}, {ref[b].other_torque}));
      }
      // the broken bond stays broken and empty
      EXPECT_EQ(s.broke[6], 0);
      EXPECT_EQ(s.state[6].normal_force, 0.0);
      EXPECT_EQ(s.other[12], Vec3::Zero());
    }
  }
  EXPECT_EQ(worst, 0.0);
}

}  // namespace
}  // namespace arenite
