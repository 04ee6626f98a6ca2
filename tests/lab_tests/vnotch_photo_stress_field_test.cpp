// tests/vnotch/photo_stress_field_test.cpp — the virtual photo-stress pipeline
// (measure/photo_stress_field.hpp): Gaussian smoothing, the simulated coating against
// δ = 2·t·f·(ε1 − ε2) by hand, on a synthetic uniform stress field and on a bonded lattice
// block under uniform uniaxial compression; points of interest, ridge and crack path.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "arenite/lab_tests/lattice_block.hpp"
#include "arenite/lab_tests/lattice_cylinder.hpp"
#include "arenite/measure/fields.hpp"
#include "arenite/measure/photo_stress_field.hpp"
#include "arenite/sample/lattice_pack.hpp"

namespace am = arenite::measure;
namespace al = arenite::lab_tests;
namespace as = arenite::sample;

namespace {

am::CoatingParameters paper_coating() {
  am::CoatingParameters p;
  p.thickness_m = 300e-6;
  p.strain_optic_coefficient = 0.06;
  p.youngs_modulus_pa = 18.6e9;
  p.poisson_ratio = 0.25;
  return p;
}

/// δ for uniaxial stress σ along one axis, by hand: ε_axial = σ/E, ε_lateral = −νσ/E,
/// ε1 − ε2 = (1 + ν)σ/E, δ = 2tf(1 + ν)σ/E.
double hand_retardation(double sigma_pa, const am::CoatingParameters& p) {
  const double e_axial = sigma_pa / p.youngs_modulus_pa;
  const double e_lateral = -p.poisson_ratio * sigma_pa / p.youngs_modulus_pa;
  return 2.0 * p.thickness_m * p.strain_optic_coefficient * (e_axial - e_lateral);
}

}  // namespace

TEST(CoatingStrain, UniaxialVerticalByHand) {
  const auto p = paper_coating();
  const auto c = am::coating_strain(0.0, 30e6, 0.0, p);  // 30 MPa vertical compression
  EXPECT_NEAR(c.ezz, 30e6 / 18.6e9, 1e-15);
  EXPECT_NEAR(c.exx, -0.25 * 30e6 / 18.6e9, 1e-15);
  EXPECT_NEAR(c.retardation_m, hand_retardation(30e6, p), 1e-18);
  EXPECT_NEAR(c.retardation_m * 1e9, 2 * 300e-6 * 0.06 * 1.25 * 30e6 / 18.6e9 * 1e9,
              1e-9);                       // 72.58 nm
  EXPECT_NEAR(c.theta1_deg, 90.0, 1e-12);  // the most compressive strain is vertical
  EXPECT_GT(c.gamma0, 0.0);                // vertical dominates: the ⊥ sign
  EXPECT_NEAR(c.max_shear_strain, c.e1 - c.e2, 1e-18);
}

TEST(CoatingStrain, RotatedStressKeepsRetardationAndTurnsDirection) {
  const auto p = paper_coating();
  // uniaxial σ along a direction at 30° from x: σxx = σcos², σzz = σsin², σxz = σ sin cos
  const double s = 20e6, a = 30.0 * M_PI / 180.0;
  const auto c = am::coating_strain(s * std::cos(a) * std::cos(a), s * std::sin(a) * std::sin(a),
                                    s * std::sin(a) * std::cos(a), p);
  EXPECT_NEAR(c.retardation_m, hand_retardation(s, p), 1e-18);
  EXPECT_NEAR(c.theta1_deg, 30.0, 1e-9);
  // horizontal uniaxial: the ∥ sign
  EXPECT_LT(am::coating_strain(s, 0.0, 0.0, p).gamma0, 0.0);
  EXPECT_NEAR(am::coating_strain(s, 0.0, 0.0, p).theta1_deg, 0.0, 1e-12);
}

TEST(CoatingStrain, RejectsImpossibleParameters) {
  auto p = paper_coating();
  p.thickness_m = 0.0;
  EXPECT_THROW(am::check(p), std::invalid_argument);
  p = paper_coating();
  p.poisson_ratio = 0.5;
  EXPECT_THROW(am::check(p), std::invalid_argument);
}

TEST(SmoothFaceStress, UniformSyntheticFieldGivesHandRetardation) {
  // grains of different volumes scattered over a notched square; a uniform uniaxial stress
  auto inside = [](double x, double z) { return !(z > 0.015 && std::fabs(x) < (z - 0.015)); };
  const auto grid = am::make_face_grid(-0.02, 0.02, 0.0, 0.02, 0.0005, inside);
  std::vector<am::FaceSample> samples;
  std::uint64_t rng = 7;
  for (int k = 0; k < 2000; ++k) {
    am::FaceSample s;
    s.x_m = -0.02 + 0.04 * as::uniform01(rng);
    s.z_m = 0.02 * as::uniform01(rng);
    if (!inside(s.x_m, s.z_m)) continue;
    s.volume_m3 = 1e-9 * (0.5 + as::uniform01(rng));
    s.szz_pa = 25e6;
    samples.push_back(s);
  }
  const auto stress = am::smooth_face_stress(samples, grid, 0.002);
  const auto coat = am::simulate_coating(stress, paper_coating());
  const double hand = hand_retardation(25e6, paper_coating());
  std::size_t checked = 0, outside_nan = 0;
  for (std::size_t k = 0; k < grid.size(); ++k) {
    if (!grid.inside[k]) {
      outside_nan += std::isnan(coat.retardation_m[k]) ? 1 : 0;
      continue;
    }
    ASSERT_TRUE(std::isfinite(coat.retardation_m[k]));
    EXPECT_NEAR(coat.retardation_m[k] / hand, 1.0, 1e-9);
    ++checked;
  }
  EXPECT_GT(checked, 2000u);
  EXPECT_EQ(outside_nan + checked, grid.size());
  // bilinear sampling of a uniform field is the field
  EXPECT_NEAR(am::sample_grid(grid, coat.retardation_m, 0.0031, 0.0047) / hand, 1.0, 1e-9);
}

TEST(SmoothFaceStress, KernelAveragesALinearFieldToItsValue) {
  // σzz = a + b·x: a symmetric kernel reproduces it exactly away from the edges
  const auto grid =
      am::make_face_grid(-0.01, 0.01, 0.0, 0.01, 0.001, [](double, double) { return true; });
  std::vector<am::FaceSample> samples;
  for (int i = -40; i <= 40; ++i)
    for (int j = -20; j <= 60; ++j) {
      am::FaceSample s;
      s.x_m = 0.00025 * i;
      s.z_m = 0.00025 * j;
      s.volume_m3 = 1e-10;
      s.szz_pa = 10e6 + 1e9 * s.x_m;
      samples.push_back(s);
    }
  // kernel width 1.04 mm: the 3-sigma cut-off (3.12 mm) falls between the sample
  // distances (multiples of 0.25 mm, r^2 = 0.0625 mm^2 (m^2 + n^2)), so which samples it
  // includes does not hang on the last bit of rounding (it did at exactly 3.00 mm: the
  // ASan build, compiled without -march=native, included another set of edge samples)
  const auto f = am::smooth_face_stress(samples, grid, 0.00104);
  EXPECT_NEAR(f.szz_pa[grid.index(10, 5)], 10e6 + 1e9 * grid.x(10), 1.0);
  EXPECT_NEAR(f.szz_pa[grid.index(13, 4)], 10e6 + 1e9 * grid.x(13), 1.0);
}

TEST(PointsOfInterest, FindsLargestPositiveAndNegativeGamma0NearTheCentre) {
  const auto grid =
      am::make_face_grid(-0.01, 0.01, 0.0, 0.02, 0.001, [](double, double) { return true; });
  am::CoatingField f;
  f.gamma0.assign(grid.size(), 0.0);
  f.gamma0[grid.index(12, 10)] = 3e-3;  // (0.002, 0.010): inside the radius
  f.gamma0[grid.index(8, 11)] = -2e-3;  // (−0.002, 0.011)
  f.gamma0[grid.index(0, 0)] = 9e-3;    // far away: ignored
  const auto p = am::find_points_of_interest(grid, f, 0.0, 0.01, 0.005);
  ASSERT_TRUE(p.valid);
  EXPECT_NEAR(p.perp_x_m, 0.002, 1e-12);
  EXPECT_NEAR(p.perp_z_m, 0.010, 1e-12);
  EXPECT_NEAR(p.par_x_m, -0.002, 1e-12);
  EXPECT_NEAR(p.par_z_m, 0.011, 1e-12);
  EXPECT_DOUBLE_EQ(p.perp_gamma0, 3e-3);
  EXPECT_DOUBLE_EQ(p.par_gamma0, -2e-3);
}

TEST(CrackPathVsRidge, DistancesByHand) {
  const auto grid =
      am::make_face_grid(-0.01, 0.01, 0.0, 0.01, 0.001, [](double, double) { return true; });
  std::vector<double> field(grid.size(), 0.0);
  for (std::size_t j = 0; j < grid.nz; ++j) field[grid.index(13, j)] = 1.0;  // ridge at x = 0.003
  const auto ridge = am::ridge_by_rows(grid, field, 0.0, 0.01);
  ASSERT_EQ(ridge.size(), grid.nz);
  for (const auto& p : ridge) EXPECT_NEAR(p[0], 0.003, 1e-12);
  // cracks scattered about x = 0.001 (median 0.001 in each bin)
  std::vector<double> x, z;
  for (int b = 0; b < 10; ++b)
    for (double dx : {-0.0005, 0.0, 0.0004}) {
      x.push_back(0.001 + dx);
      z.push_back(0.001 * b + 0.0005);
    }
  const auto path = am::crack_path(x, z, 0.0, 0.01, 0.001, 1);
  ASSERT_EQ(path.size(), 10u);
  for (const auto& p : path) EXPECT_NEAR(p[0], 0.001, 1e-12);
  EXPECT_NEAR(am::mean_distance_to_path(path, ridge), 0.002, 1e-12);
  EXPECT_TRUE(std::isnan(am::mean_distance_to_path({}, ridge)));
}

TEST(LatticeBlockUniaxial, RetardationMatchesHandWithinTwoPercent) {
  // A bonded lattice cuboid compressed between frictionless platens (uniform uniaxial
  // stress); the front-face layer's smoothed Love–Weber stress through the coating must
  // give δ = 2tf(1 + ν)σ/E with σ = platen force / face area, within 2 %.
  arenite::model::Material m;
  const as::CuboidDimensions dims{0.016, 0.012, 0.016};
  al::LatticeSpecimenOptions lo;
  lo.grains = 900;
  lo.seed = 3;
  lo.radius_ratio = 1.0;  // equal spheres: flat faces, the platens seat at once
  const auto spec = al::make_lattice_specimen(std::make_shared<as::CuboidSpecimen>(dims), lo, m);
  EXPECT_NEAR(static_cast<double>(spec.grains.size()), 900.0,
              0.12 * 900);  // a lattice count is coarse
  arenite::engine::EngineOptions eo;
  eo.threads = 1;
  auto sim = spec.make_simulation(m, eo);
  double zlo = 1e300, zhi = -1e300, yface = 1e300;
  for (std::size_t s = 0; s < sim.sphere_count(); ++s) {
    zlo = std::min(zlo, sim.sphere_positions()[s].z() - sim.sphere_radii()[s]);
    zhi = std::max(zhi, sim.sphere_positions()[s].z() + sim.sphere_radii()[s]);
    yface = std::min(yface, sim.sphere_positions()[s].y() - sim.sphere_radii()[s]);
  }
  arenite::model::PlaneWall bottom, top;
  bottom.point = arenite::Vec3(0, 0, zlo);
  bottom.normal = arenite::Vec3::UnitZ();
  top.point = arenite::Vec3(0, 0, zhi);
  top.normal = -arenite::Vec3::UnitZ();
  const auto ib = sim.add_plane_wall(bottom), it = sim.add_plane_wall(top);
  sim.step();
  const double v = 0.02;  // m/s each platen
  sim.plane_walls()[ib].velocity = arenite::Vec3(0, 0, v);
  sim.plane_walls()[it].velocity = arenite::Vec3(0, 0, -v);
  sim.run(3000);
  sim.plane_walls()[ib].velocity.setZero();
  sim.plane_walls()[it].velocity.setZero();
  sim.run(3000);  // relax at fixed strain
  const double area = dims.width_m * dims.thickness_m;
  const double ft = sim.plane_walls()[it].normal_force(), fb = sim.plane_walls()[ib].normal_force();
  ASSERT_GT(ft, 0.0);
  EXPECT_NEAR(ft / fb, 1.0, 0.01);  // equilibrium
  const double sigma = 0.5 * (ft + fb) / area;
  EXPECT_GT(sigma, 1e6);
  EXPECT_EQ(sim.cracks().size(), 0u);  // elastic

  double d = 0.0;
  for (const double mass : sim.grain_masses())
    d += 2.0 * std::cbrt(3.0 * mass / (4.0 * M_PI * m.grain_density_kg_m3));
  d /= static_cast<double>(sim.grain_count());
  const auto stress = am::grain_stresses(sim, spec.stats.porosity);
  // the default surface layer, 2.5 grain diameters (three FCC planes; docs/vnotch.md: one or two
  // planes under-read σzz − σxx by 4–15 % on the lattice)
  const auto layer = am::face_layer_grains(sim, yface, +1, 2.5 * d);
  const auto samples = am::face_samples(sim, stress, layer, spec.stats.porosity);
  const auto grid =
      am::make_face_grid(-0.008, 0.008, 0.0, 0.016, 0.25 * d, [](double, double) { return true; });
  const auto coat = am::simulate_coating(am::smooth_face_stress(samples, grid, d), paper_coating());
  const double hand = hand_retardation(sigma, paper_coating());
  // the face centre (the field is uniform there) and a central patch mean
  const double centre = am::sample_grid(grid, coat.retardation_m, 0.0, 0.008);
  EXPECT_NEAR(centre / hand, 1.0, 0.02)
      << "centre " << centre * 1e9 << " nm, hand " << hand * 1e9 << " nm";
  double sum = 0.0;
  int n = 0;
  for (std::size_t j = 0; j < grid.nz; ++j)
    for (std::size_t i = 0; i < grid.nx; ++i)
      if (std::fabs(grid.x(i)) < 0.004 && std::fabs(grid.z(j) - 0.008) < 0.004) {
        sum += coat.retardation_m[grid.index(i, j)];
        ++n;
      }
  EXPECT_NEAR(sum / n / hand, 1.0, 0.02)
      << "patch mean " << sum / n * 1e9 << " nm, hand " << hand * 1e9 << " nm";
}
