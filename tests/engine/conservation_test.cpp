// tests/engine/conservation_test.cpp — energy and momentum conservation without damping,
// the closed energy budget with damping, friction and breakage, clump dynamics,
// determinism across thread counts, and refusal of bad input.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <random>

#include "engine_test_util.hpp"

namespace arenite {
namespace {

Vec3 linear_momentum(const engine::Simulation& s) {
  Vec3 p = Vec3::Zero();
  for (std::size_t g = 0; g < s.grain_count(); ++g)
    p += s.inertial_mass(g) * s.grain_velocities()[g];
  return p;
}

Vec3 angular_momentum(const engine::Simulation& s) {
  Vec3 l = Vec3::Zero();
  for (std::size_t g = 0; g < s.grain_count(); ++g) {
    l += s.grain_positions()[g].cross(s.inertial_mass(g) * s.grain_velocities()[g]) +
         s.grain_angular_momentum(g);
  }
  return l;
}

void shake(engine::Simulation& sim, double speed, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t g = 0; g < sim.grain_count(); ++g) {
    sim.set_grain_velocity(g, speed * Vec3(u(rng), u(rng), u(rng)));
    sim.set_grain_angular_velocity(g, speed / 1e-3 * Vec3(u(rng), u(rng), u(rng)));
  }
}

TEST(Conservation, UndampedBondedClusterConservesEnergyAndMomentum) {
  engine::EngineOptions opt;
  opt.timestep_safety = 0.02;
  engine::Simulation sim(test::elastic_material(), opt);
  test::add_bonded_lattice(sim, 3, 1e-3, 1e12, 1.0);
  shake(sim, 1e-3, 7);
  sim.step();
  const Vec3 p0 = linear_momentum(sim), l0 = angular_momentum(sim);
  // drift = change of the mean total energy between the first and the last 1000 steps
  auto window_mean = [&] {
    double sum = 0.0;
    for (int i = 0; i < 1000; ++i) {
      sim.step();
      sum += sim.energy().stored();
    }
    return sum / 1000.0;
  };
  const double e_start = window_mean();
  ASSERT_GT(e_start, 0.0);
  sim.run(98000);
  const double e_end = window_mean();
  EXPECT_EQ(sim.steps(), 100001u);
  EXPECT_LT(std::fabs(e_end - e_start) / e_start, 1e-4) << "energy drift over 1e5 steps";
  EXPECT_NEAR(sim.energy().closure_error(), 0.0, 1e-3) << "undamped budget";
  const double pscale = sim.grain_masses()[0] * 1e-3 * 27;
  EXPECT_LT((linear_momentum(sim) - p0).norm(), 1e-12 * pscale);
  EXPECT_LT((angular_momentum(sim) - l0).norm(), 1e-6 * l0.norm());
}

TEST(Conservation, EnergyBudgetClosesWithDampingFrictionAndBreakage) {
  model::Material mat;  // Table 1: friction 0.6, local damping 0.7
  mat.contact_damping_ratio = 0.1;
  engine::EngineOptions opt;
  opt.timestep_safety = 0.2;
  engine::Simulation sim(mat, opt);
  const int n = 4;
  const double r = 1e-3;
  test::add_bonded_lattice(sim, n, r, 5e6, 1.0);
  // bottom layer held, top layer pulled up and sideways: tension, shear and sliding
  for (std::size_t g = 0; g < sim.grain_count(); ++g) {
    const double z = sim.grain_positions()[g].z();
    if (z < 0.5 * r) sim.set_grain_fixed(g, true);
    if (z > (2 * (n - 1) - 0.5) * r) {
      sim.set_grain_fixed(g, true);
      sim.set_grain_velocity(g, Vec3(0.02, 0.0, 0.01));
    }
  }
  for (int i = 0; i < 200000 && sim.cracks().size() < 20; ++i) sim.step();
  sim.run(2000);
  const auto& e = sim.energy();
  ASSERT_GT(sim.cracks().size(), 0u) << "the test must break bonds";
  ASSERT_GT(e.friction, 0.0);
  ASSERT_GT(e.local_damping, 0.0);
  ASSERT_GT(e.dashpot, 0.0);
  ASSERT_GT(e.bond_breakage, 0.0);
  EXPECT_LT(std::fabs(e.closure_error()), 0.01)
      << "W=" << e.boundary_work << " kin=" << e.kinetic << " contact=" << e.contact_strain
      << " bond=" << e.bond_strain << " fric=" << e.friction << " dash=" << e.dashpot
      << " damp=" << e.local_damping << " break=" << e.bond_breakage << " init=" << e.initial;
}

engine::GrainSpec asymmetric_clump(const Vec3& at) {
  engine::GrainSpec g;
  g.position = at;
  g.mass = 1e-5;
  g.principal_inertia = Vec3(1e-12, 2e-12, 3e-12);
  g.spheres = {{Vec3(-5e-4, 0, 0), 5e-4}, {Vec3(5e-4, 0, 0), 5e-4}, {Vec3(0, 4e-4, 0), 3e-4}};
  return g;
}

TEST(Clump, FreeAsymmetricClumpConservesAngularMomentumWhileTumbling) {
  engine::EngineOptions opt;
  opt.fixed_timestep_s = 1e-5;
  engine::Simulation sim(test::elastic_material(), opt);
  auto g = asymmetric_clump(Vec3::Zero());
  g.angular_velocity = Vec3(0.1, 10.0, 0.1);  // near the unstable intermediate axis
  sim.add_grain(g);
  const Vec3 l0 = sim.grain_angular_momentum(0);
  const double e0 = sim.kinetic_energy();
  // in the body (principal) frame the spin about the intermediate axis flips sign
  double wy_body_min = 10.0;
  for (int i = 0; i < 200000; ++i) {
    sim.step();
    const Vec3 wb = sim.grain_orientations()[0].conjugate() * sim.grain_angular_velocities()[0];
    wy_body_min = std::min(wy_body_min, wb.y());
  }
  EXPECT_LT((sim.grain_angular_momentum(0) - l0).norm(), 1e-12 * l0.norm());
  EXPECT_NEAR(sim.kinetic_energy() / e0, 1.0, 1e-3);
  EXPECT_LT(wy_body_min, -5.0) << "the clump did not tumble (Dzhanibekov flip expected)";
  // the member spheres follow the orientation
  const Vec3 expected = sim.grain_positions()[0] + sim.grain_orientations()[0] * Vec3(-5e-4, 0, 0);
  EXPECT_LT((sim.sphere_positions()[0] - expected).norm(), 1e-15);
}

std::vector<double> run_pack(int threads) {
  engine::EngineOptions opt;
  opt.threads = threads;
  opt.resort_every_rebuilds = 2;
  model::Material mat;
  mat.bond_normal_strength_mean_pa = 10e6;
  engine::Simulation sim(mat, opt);
  test::add_bonded_lattice(sim, 12, 1e-3, 2e6, 1.0);  // 1728 grains: several chunks
  shake(sim, 0.02, 3);
  model::PlaneWall top;
  top.point = Vec3(0, 0, 23e-3);
  top.normal = -Vec3::UnitZ();
  top.velocity = Vec3(0, 0, -2.0);
  sim.add_plane_wall(top);
  sim.run(3000);
  std::vector<double> out;
  for (std::size_t g = 0; g < sim.grain_count(); ++g) {
    for (int k = 0; k < 3; ++k) out.push_back(sim.grain_positions()[g][k]);
    for (int k = 0; k < 3; ++k) out.push_back(sim.grain_angular_velocities()[g][k]);
  }
  out.push_back(static_cast<double>(sim.cracks().size()));
  out.push_back(sim.energy().local_damping);
  out.push_back(static_cast<double>(sim.neighbour_rebuilds()));
  return out;
}

TEST(Determinism, OneAndTwoThreadsGiveBitwiseIdenticalStates) {
  const auto one = run_pack(1);
  const auto two = run_pack(2);
  ASSERT_EQ(one.size(), two.size());
  EXPECT_GT(one[one.size() - 3], 0.0) << "the determinism run should break bonds";
  EXPECT_GT(one.back(), 1.0) << "the determinism run should rebuild (and re-sort) neighbours";
  std::size_t differing = 0;
  for (std::size_t i = 0; i < one.size(); ++i)
    differing += std::memcmp(&one[i], &two[i], sizeof(double)) != 0;
  EXPECT_EQ(differing, 0u);
}

// Clumps take the engine's general path (lever arms, member spheres, contacts between
// members of the same two grains): 10 x 10 x 6 three-sphere clumps, several grain chunks.
std::vector<double> run_clump_pack(int threads) {
  engine::EngineOptions opt;
  opt.threads = threads;
  opt.resort_every_rebuilds = 2;
  model::Material mat;
  engine::Simulation sim(mat, opt);
  const int nx = 10, ny = 10, nz = 6;
  std::vector<std::uint32_t> first;
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        const auto g = sim.add_grain(asymmetric_clump(Vec3(2e-3 * x, 1e-3 * y, 1e-3 * z)));
        first.push_back(sim.grain_first_sphere(g));
      }
  auto at = [&](int x, int y, int z) {
    return first[static_cast<std::size_t>((z * ny + y) * nx + x)];
  };
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        if (x + 1 < nx) sim.add_bond(at(x, y, z) + 1, at(x + 1, y, z), 3e6, 3e6);
        if (y + 1 < ny) sim.add_bond(at(x, y, z), at(x, y + 1, z), 3e6, 3e6);
        if (z + 1 < nz) sim.add_bond(at(x, y, z) + 1, at(x, y, z + 1) + 1, 3e6, 3e6);
      }
  shake(sim, 0.02, 11);
  model::PlaneWall top;
  top.point = Vec3(0, 0, 1e-3 * (nz - 1) + 5.5e-4);
  top.normal = -Vec3::UnitZ();
  top.velocity = Vec3(0, 0, -2.0);
  sim.add_plane_wall(top);
  sim.run(1500);
  std::vector<double> out;
  for (std::size_t g = 0; g < sim.grain_count(); ++g) {
    for (int k = 0; k < 3; ++k) out.push_back(sim.grain_positions()[g][k]);
    for (int k = 0; k < 3; ++k) out.push_back(sim.grain_angular_velocities()[g][k]);
    for (int k = 0; k < 4; ++k) out.push_back(sim.grain_orientations()[g].coeffs()[k]);
  }
  out.push_back(static_cast<double>(sim.contact_count()));
  out.push_back(static_cast<double>(sim.cracks().size()));
  out.push_back(sim.energy().local_damping);
  out.push_back(static_cast<double>(sim.neighbour_rebuilds()));
  return out;
}

TEST(Determinism, ClumpsGiveBitwiseIdenticalStatesOnOneAndTwoThreads) {
  const auto one = run_clump_pack(1);
  const auto two = run_clump_pack(2);
  ASSERT_EQ(one.size(), two.size());
  EXPECT_GT(one[one.size() - 4], 0.0) << "the clump run should have contacts";
  EXPECT_GT(one.back(), 1.0) << "the clump run should rebuild (and re-sort) neighbours";
  std::size_t differing = 0;
  for (std::size_t i = 0; i < one.size(); ++i)
    differing += std::memcmp(&one[i], &two[i], sizeof(double)) != 0;
  EXPECT_EQ(differing, 0u);
}

TEST(BadInput, LibraryRefusesImpossibleValues) {
  EXPECT_THROW(engine::sphere_grain(Vec3::Zero(), -1e-3, 2120), std::invalid_argument);
  EXPECT_THROW(engine::sphere_grain(Vec3::Zero(), 1e-3, 0.0), std::invalid_argument);
  model::Material bad;
  bad.contact_modulus_pa = -1.0;
  EXPECT_THROW(engine::Simulation{bad}, std::invalid_argument);
  engine::Simulation sim(test::elastic_material());
  auto g = engine::sphere_grain(Vec3::Zero(), 1e-3, 2120);
  g.mass = 0.0;
  EXPECT_THROW(sim.add_grain(g), std::invalid_argument);
  g = engine::sphere_grain(Vec3::Zero(), 1e-3, 2120);
  g.position.x() = NAN;
  EXPECT_THROW(sim.add_grain(g), std::invalid_argument);
  g = engine::sphere_grain(Vec3::Zero(), 1e-3, 2120);
  g.spheres.clear();
  EXPECT_THROW(sim.add_grain(g), std::invalid_argument);
  EXPECT_THROW(sim.step(), std::invalid_argument) << "stepping an empty simulation";
}

TEST(Instability, TooLargeTimeStepIsDetectedWithCauseAndRemedy) {
  engine::EngineOptions opt;
  opt.fixed_timestep_s = 1e-5;  // far above the critical step of a mm-sized grain
  opt.check_every_steps = 10;
  engine::Simulation sim(test::elastic_material(), opt);
  test::add_bonded_lattice(sim, 3, 1e-3, 1e12, 0.999);
  shake(sim, 1e-3, 1);
  try {
    sim.run(10000);
    FAIL() << "instability not detected";
  } catch (const InstabilityError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("Remedy"), std::string::npos) << msg;
    EXPECT_NE(msg.find("step"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace arenite

namespace arenite {
namespace {

TEST(Checkpoint, RestoredEngineStepsOnBitwiseIdentically) {
  auto make = [] {
    model::Material mat;
    mat.bond_normal_strength_mean_pa = 2e6;
    engine::EngineOptions opt;
    opt.resort_every_rebuilds = 2;
    auto sim = std::make_unique<engine::Simulation>(mat, opt);
    test::add_bonded_lattice(*sim, 6, 1e-3, 2e6, 1.0);
    shake(*sim, 0.02, 5);
    model::PlaneWall top;
    top.point = Vec3(0, 0, 11e-3);
    top.normal = -Vec3::UnitZ();
    top.velocity = Vec3(0, 0, -2.0);
    sim->add_plane_wall(top);
    return sim;
  };
  auto straight = make();
  straight->run(1500);
  auto first = make();
  first->run(700);
  const auto bytes = first->serialize();
  auto resumed = make();  // a different object, then overwritten by the checkpoint
  resumed->run(3);
  resumed->deserialize(bytes.data(), bytes.size());
  resumed->run(800);
  EXPECT_GT(straight->cracks().size(), 0u);
  EXPECT_EQ(straight->serialize(), resumed->serialize());
  // a truncated or corrupted state is refused
  EXPECT_THROW(resumed->deserialize(bytes.data(), bytes.size() / 2), InputError);
  auto bad = bytes;
  bad[0] ^= 0xff;
  EXPECT_THROW(resumed->deserialize(bad.data(), bad.size()), InputError);
}

}  // namespace
}  // namespace arenite
