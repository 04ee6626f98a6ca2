// tests/sample/cementation_test.cpp — cemented-contact overlap: hand-computable geometry
// (the neck radius, the lens of two inflated spheres, the porosity of an inflated lattice and
// the inflation factor that reaches a target), and the default specimen built by it:
// targets met, the coordination number emergent, stress-free at rest, bitwise on 1 and 2
// threads, and a v3 specimen file that round-trips its cementation record.
#include "arenite/sample/cementation.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "arenite/io/errors.hpp"
#include "arenite/sample/builder.hpp"
#include "arenite/sample/structure.hpp"

namespace arenite::sample {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Cementation, NeckRadiusOfHandComputablePairs) {
  // equal spheres 1.6 apart: the radical plane at 0.8, neck √(1 − 0.64) = 0.6
  EXPECT_NEAR(lens_neck_radius(1.0, 1.0, 1.6), 0.6, 1e-15);
  // 2 and 1 at 2.5: x = (6.25 + 4 − 1)/5 = 1.85, a = √(4 − 3.4225) = √0.5775
  EXPECT_NEAR(lens_neck_radius(2.0, 1.0, 2.5), std::sqrt(0.5775), 1e-14);
  EXPECT_NEAR(lens_neck_radius(1.0, 2.0, 2.5), std::sqrt(0.5775), 1e-14);  // symmetric
  EXPECT_EQ(lens_neck_radius(1.0, 1.0, 2.0), 0.0);                         // touching
  EXPECT_EQ(lens_neck_radius(1.0, 1.0, 2.1), 0.0);                         // apart
  EXPECT_EQ(lens_neck_radius(3.0, 1.0, 1.5), 1.0);                         // contained
  EXPECT_THROW(lens_neck_radius(-1.0, 1.0, 1.0), std::invalid_argument);
}

/// Volume of the lens where two spheres of radii R, r at distance d overlap (the sum of two
/// spherical caps; Weisstein, "Sphere-Sphere Intersection").
double lens_volume(double R, double r, double d) {
  return kPi * (R + r - d) * (R + r - d) *
         (d * d + 2 * d * r - 3 * r * r + 2 * d * R + 6 * r * R - 3 * R * R) / (12 * d);
}

TEST(Cementation, LensOfTwoInflatedSpheresIsCountedOnce) {
  // two spheres of radii 1 and 0.8 mm, 1.5 mm apart, inflated by 1.1: the measured solid
  // volume in a box around them is V_a + V_b − V_lens
  const double s = 1.1, ra = 1e-3, rb = 0.8e-3, d = 1.5e-3;
  GrainSpheres g;
  g.centres = {{Vec3(0, 0, 0)}, {Vec3(d, 0, 0)}};
  g.radii = {{ra}, {rb}};
  for (auto& v : g.radii) v[0] *= s;
  const CuboidSpecimen box(CuboidDimensions{6e-3, 6e-3, 6e-3});
  std::vector<Eigen::Vector3d> c{Vec3(0, 0, 3e-3), Vec3(d, 0, 3e-3)};
  std::vector<double> r{s * ra, s * rb};
  PorosityOptions po;
  po.line_spacing_m = 1e-5;
  const auto m = measure_porosity(box, c, r, po);
  const double solid = 4.0 / 3.0 * kPi * (std::pow(s * ra, 3) + std::pow(s * rb, 3)) -
                       lens_volume(s * ra, s * rb, d);
  EXPECT_NEAR(m.solid_volume_m3 / solid, 1.0, 2e-4);
  // the neck circle lies on both spheres: x² + a² = R² and (d − x)² + a² = r²
  const double a = lens_neck_radius(s * ra, s * rb, d);
  const double x = std::sqrt(s * ra * s * ra - a * a);
  EXPECT_NEAR((d - x) * (d - x) + a * a, s * rb * s * rb, 1e-18);
}

/// Solid fraction of a simple cubic lattice of spacing 2r with every sphere inflated to
/// R = s r (r < R < √2 r: each sphere overlaps its six neighbours only, no triple overlaps):
/// per sphere 4/3 π R³ minus six caps of height R − r.
double inflated_cubic_solid_fraction(double s) {
  const double R = s, h = s - 1.0;  // r = 1
  const double cap = kPi * h * h * (3 * R - h) / 3.0;
  return (4.0 / 3.0 * kPi * R * R * R - 6.0 * cap) / 8.0;
}

GrainSpheres cubic_lattice(int n, double r) {
  GrainSpheres g;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        g.centres.push_back({Vec3((2 * i + 1 - n) * r, (2 * j + 1 - n) * r, (2 * k + 1) * r)});
        g.radii.push_back({r});
      }
  return g;
}

TEST(Cementation, InflatedCubicLatticeHasTheClosedFormPorosity) {
  // 6 × 6 × 6 spheres filling a box of whole cells: the box cuts the outer spheres exactly
  // at the cell faces, so the box holds 216 whole cells
  const int n = 6;
  const double r = 1e-3;
  const CuboidSpecimen box(CuboidDimensions{2 * n * r, 2 * n * r, 2 * n * r});
  for (double target : {0.40, 0.30, 0.22}) {
    GrainSpheres g = cubic_lattice(n, r);
    InflationOptions io;
    io.target_porosity = target;
    io.tolerance = 1e-5;
    io.lines_per_mean_radius = 32;  // 216 spheres: a fine grid (docs/specimen.md)
    const InflationResult res = inflate_to_porosity(box, g, io);
    EXPECT_NEAR(res.packed_porosity, 1.0 - kPi / 6.0, 1e-3);
    EXPECT_NEAR(res.porosity, target, 1e-5);
    // the closed form's inflation factor for this target, by bisection on the formula
    double lo = 1.0, hi = std::sqrt(2.0);
    for (int it = 0; it < 80; ++it) {
      const double mid = 0.5 * (lo + hi);
      (1.0 - inflated_cubic_solid_fraction(mid) > target ? lo : hi) = mid;
    }
    EXPECT_NEAR(res.inflation_factor, 0.5 * (lo + hi), 2e-4) << "target " << target;
    EXPECT_NEAR(g.radii[7][0], res.inflation_factor * r, 1e-18);  // every sphere scaled
  }
}

TEST(Cementation, UnreachablePorosityIsRefusedWithTheRange) {
  GrainSpheres g = cubic_lattice(3, 1e-3);
  const CuboidSpecimen box(CuboidDimensions{6e-3, 6e-3, 6e-3});
  InflationOptions io;
  io.target_porosity = 0.01;
  io.max_inflation = 1.2;
  try {
    inflate_to_porosity(box, g, io);
    FAIL() << "inflated to an unreachable porosity";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("sample.target_porosity = 0.010"), std::string::npos) << msg;
    EXPECT_NE(msg.find("reachable"), std::string::npos) << msg;
  }
}

// ---- the default specimen (overlap) on a small cylinder -------------------------------

SampleOptions overlap_cylinder(std::size_t grains, std::uint64_t seed) {
  SampleOptions o;  // defaults: overlap, porosity and coordination from the material
  const double s = std::cbrt(static_cast<double>(grains) / 20000.0);
  o.geometry = std::make_shared<CylinderSpecimen>(CylinderDimensions{0.038 * s, 0.090 * s});
  o.grains = grains;
  o.seed = seed;
  o.threads = 1;
  o.target_porosity = 0.22;
  o.target_coordination_number = 9.0;
  return o;
}

const Specimen& small_overlap_specimen() {
  static const Specimen sp = build_specimen(overlap_cylinder(400, 21), model::Material{});
  return sp;
}

TEST(CementationBuilder, DefaultSpecimenReachesItsTargetsByOverlap) {
  const Specimen& sp = small_overlap_specimen();
  const auto& c = sp.stats.cementation;
  EXPECT_EQ(c.method, "overlap");
  EXPECT_TRUE(c.reference_overlaps);
  EXPECT_NEAR(sp.stats.porosity, 0.22, 0.005);
  EXPECT_GT(c.inflation_factor, 1.0);
  EXPECT_GT(c.packed_porosity, sp.stats.porosity);
  EXPECT_NEAR(sp.stats.coordination_number, 9.0, 1.5);  // emergent: nothing forced
  EXPECT_NEAR(sp.stats.radius_ratio, 1.66, 0.05);
  // uniform inflation keeps the packed spheres' spread (doublet vs triplet members)
  EXPECT_NEAR(sp.stats.sphere_radius_ratio, sp.stats.packed_sphere_radius_ratio, 1e-9);
  EXPECT_GT(c.overlapping_pairs, sp.bonds.size() / 2);
  EXPECT_GT(c.reference_overlap_mean_fraction, 0.0);
  EXPECT_LE(c.reference_overlap_mean_fraction, c.reference_overlap_max_fraction);
  EXPECT_LT(c.reference_overlap_max_fraction, 0.5);
  EXPECT_GT(c.bond_radius_mean_m, 0.0);
  if (c.core_porosity >= 0.0) {
    EXPECT_LT(c.core_porosity, sp.stats.porosity);
  }
  // every bond joins two grains whose spheres overlap or lie within the installation gap
  std::vector<Vec3> x;
  std::vector<double> r;
  for (const auto& g : sp.grains) {
    const Mat3 R = g.orientation.toRotationMatrix();
    for (const auto& m : g.spheres) x.push_back(g.position + R * m.offset), r.push_back(m.radius);
  }
  for (const auto& b : sp.bonds) {
    const double gap = (x[b.sphere_a] - x[b.sphere_b]).norm() - r[b.sphere_a] - r[b.sphere_b];
    EXPECT_LE(gap, c.installation_gap_m + 1e-12);
    EXPECT_EQ(b.radius_m, 0.0);  // smaller_sphere: the engine's λ̄·min(Ra, Rb)
  }
}

TEST(CementationBuilder, BuiltSpecimenIsStressFreeAtRest) {
  // 1 000 steps with no loading: every contact force below 1e-6 of σ̄c·(mean bond area),
  // the kinetic energy at round-off (here exactly zero: every force is zero)
  const Specimen& sp = small_overlap_specimen();
  const model::Material mat;
  engine::EngineOptions eo;
  eo.threads = 1;
  engine::Simulation sim = sp.make_simulation(mat, eo);
  sim.run(1000);
  const double area =
      kPi * sp.stats.cementation.bond_radius_mean_m * sp.stats.cementation.bond_radius_mean_m;
  const double scale = mat.bond_normal_strength_mean_pa * area;
  double worst = 0.0;
  for (const auto& ct : sim.contacts()) worst = std::max(worst, ct.force_on_a.norm());
  EXPECT_LT(worst, 1e-6 * scale);
  double fmax = 0.0;
  for (const auto& f : sim.grain_forces()) fmax = std::max(fmax, f.norm());
  EXPECT_LT(fmax, 1e-6 * scale);
  EXPECT_LT(sim.kinetic_energy(), 1e-30);
  EXPECT_EQ(sim.intact_bond_count(), sp.bonds.size());
}

TEST(CementationBuilder, SameSpecimenOnOneAndTwoThreads) {
  SampleOptions o = overlap_cylinder(150, 4);
  o.target_coordination_number = 7.5;  // 150 grains: most of them at the walls
  const Specimen a = build_specimen(o, model::Material{});
  o.threads = 2;
  const Specimen b = build_specimen(o, model::Material{});
  ASSERT_EQ(a.grains.size(), b.grains.size());
  for (std::size_t i = 0; i < a.grains.size(); ++i) {
    ASSERT_EQ(a.grains[i].position, b.grains[i].position) << i;
    ASSERT_EQ(a.grains[i].mass, b.grains[i].mass) << i;
    for (std::size_t m = 0; m < a.grains[i].spheres.size(); ++m)
      ASSERT_EQ(a.grains[i].spheres[m].radius, b.grains[i].spheres[m].radius) << i;
  }
  ASSERT_EQ(a.bonds.size(), b.bonds.size());
  EXPECT_EQ(a.stats.cementation.inflation_factor, b.stats.cementation.inflation_factor);
  EXPECT_EQ(a.stats.porosity, b.stats.porosity);
}

TEST(CementationBuilder, NeckRadiiBondOnlyOverlappingPairs) {
  SampleOptions o = overlap_cylinder(150, 4);
  o.target_coordination_number = 7.5;  // 150 grains: most of them at the walls
  o.bond_radius = BondRadiusRule::Neck;
  const Specimen sp = build_specimen(o, model::Material{});
  EXPECT_EQ(sp.stats.cementation.bond_radius, "neck");
  EXPECT_EQ(sp.stats.cementation.installation_gap_m, 0.0);
  std::vector<Vec3> x;
  std::vector<double> r;
  for (const auto& g : sp.grains) {
    const Mat3 R = g.orientation.toRotationMatrix();
    for (const auto& m : g.spheres) x.push_back(g.position + R * m.offset), r.push_back(m.radius);
  }
  ASSERT_FALSE(sp.bonds.empty());
  for (const auto& b : sp.bonds) {
    const double d = (x[b.sphere_a] - x[b.sphere_b]).norm();
    ASSERT_LT(d, r[b.sphere_a] + r[b.sphere_b]);
    EXPECT_NEAR(b.radius_m, lens_neck_radius(r[b.sphere_a], r[b.sphere_b], d), 1e-9 * b.radius_m);
  }
  // the simulation takes λ̄ × the neck radius (bonds by their stable id: the engine
  // re-sorts them in memory)
  model::Material mat;
  mat.bond_radius_multiplier = 0.5;
  const engine::Simulation sim = sp.make_simulation(mat, {});
  ASSERT_EQ(sim.bond_count(), sp.bonds.size());
  for (std::size_t k = 0; k < sim.bond_count(); ++k)
    EXPECT_EQ(sim.bond(k).radius_m, 0.5 * sp.bonds[sim.bond_id(k)].radius_m) << k;
}

TEST(CementationBuilder, CoordinationFarFromTheTargetIsRefusedWithWhatEmerges) {
  SampleOptions o = overlap_cylinder(150, 4);
  o.target_coordination_number = 4.0;
  o.coordination_tolerance = 0.5;
  try {
    build_specimen(o, model::Material{});
    FAIL() << "a coordination number far from what emerges was accepted";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find("sample.target_coordination_number = 4.00"), 0u) << msg;
    EXPECT_NE(msg.find("emergent coordination number"), std::string::npos) << msg;
    EXPECT_NE(msg.find("sample.bond_installation_gap_fraction"), std::string::npos) << msg;
    EXPECT_NE(msg.find("reachable"), std::string::npos) << msg;
  }
}

TEST(CementationBuilder, SpecimenFileKeepsTheCementationRecord) {
  const Specimen& sp = small_overlap_specimen();
  const auto dir = std::filesystem::temp_directory_path() /
                   ("arenite-cementation-" + std::to_string(::getpid()));
  save_specimen(sp, dir);
  const Specimen back = load_specimen(dir);
  std::filesystem::remove_all(dir);
  const auto &a = sp.stats.cementation, &b = back.stats.cementation;
  EXPECT_EQ(a.method, b.method);
  EXPECT_EQ(a.reference_overlaps, b.reference_overlaps);
  EXPECT_EQ(a.inflation_factor, b.inflation_factor);
  EXPECT_EQ(a.overlapping_pairs, b.overlapping_pairs);
  EXPECT_EQ(a.reference_overlap_max_fraction, b.reference_overlap_max_fraction);
  EXPECT_EQ(a.bond_radius, b.bond_radius);
  EXPECT_EQ(a.core_porosity, b.core_porosity);
  const auto j = back.summary_json();
  EXPECT_EQ(j.at("cementation").at("method"), "overlap");
  EXPECT_EQ(j.at("cementation").at("inflation_factor").get<double>(), a.inflation_factor);
  // the loaded specimen is as force-free as the built one (round-off only: the first steps
  // recompute the member positions from the orientations)
  engine::EngineOptions eo;
  eo.threads = 1;
  engine::Simulation sim = back.make_simulation(model::Material{}, eo);
  sim.run(50);
  double worst = 0.0;
  for (const auto& ct : sim.contacts()) worst = std::max(worst, ct.force_on_a.norm());
  EXPECT_LT(worst, 1e-6 * model::Material{}.bond_normal_strength_mean_pa * a.bond_radius_mean_m *
                       a.bond_radius_mean_m);
}

}  // namespace
}  // namespace arenite::sample
