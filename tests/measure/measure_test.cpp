// tests/measure/measure_test.cpp — the gauges, the inertial number and the failure-plane
// fit against hand values.
#include <gtest/gtest.h>

#include <cmath>

#include "arenite/measure/compression_curve.hpp"
#include "arenite/measure/failure_plane.hpp"
#include "arenite/measure/fields.hpp"
#include "arenite/measure/strain_gauges.hpp"

namespace arenite::measure {
namespace {

TEST(StrainGauges, AxialStrainAndStressFromPlatens) {
  // 90 mm specimen shortened by 0.45 mm: 0.5 % axial strain
  EXPECT_NEAR(axial_strain(0.090, 0.090 - 0.00045), 0.005, 1e-15);
  // 100 kN on each platen over a 38 mm diameter: 88.17 MPa
  const double area = 3.14159265358979323846 * 0.019 * 0.019;
  EXPECT_NEAR(axial_stress_pa(100e3, 100e3, area) * 1e-6, 88.1745, 1e-3);
  EXPECT_DOUBLE_EQ(axial_stress_pa(90e3, 110e3, 2.0), 50e3);
  EXPECT_THROW(axial_strain(0.0, 1.0), std::invalid_argument);
}

TEST(StrainGauges, LateralAndVolumetricStrain) {
  // ring of gauges at R0 = 19 mm moving out by 19 µm: ε_l = −1e-3 (expansion negative)
  const std::vector<double> r0 = {0.019, 0.0185, 0.0188}, r = {0.019019, 0.018519, 0.018819};
  EXPECT_NEAR(lateral_strain(r0, r, 0.019), -1e-3, 1e-12);
  EXPECT_DOUBLE_EQ(volumetric_strain(0.004, -0.001), 0.002);
  EXPECT_DOUBLE_EQ(deviator_stress_pa(120e6, 15e6), 105e6);
  EXPECT_DOUBLE_EQ(mean_stress_pa(120e6, 15e6), 50e6);
  EXPECT_THROW(lateral_strain({}, {}, 0.019), std::invalid_argument);
}

TEST(StrainGauges, InertialNumberHandValue) {
  // I = 2 /s × 2 mm × sqrt(2120 / 50e6) = 2.6046e-5
  EXPECT_NEAR(inertial_number(2.0, 0.002, 2120.0, 50e6), 2.0 * 0.002 * std::sqrt(2120.0 / 50e6),
              1e-18);
  EXPECT_NEAR(inertial_number(2.0, 0.002, 2120.0, 50e6), 2.6046e-5, 1e-8);
  EXPECT_NEAR(strain_rate_for_inertial_number(2.6046e-5, 0.002, 2120.0, 50e6), 2.0, 1e-4);
  EXPECT_THROW(inertial_number(1.0, 0.002, 2120.0, 0.0), std::invalid_argument);
}

TEST(StrainGauges, LateralGaugeReadsRadialMotionOfOuterGrains) {
  model::Material m;
  engine::Simulation sim(m);
  // a ring of 12 grains at r = 10 mm at mid-height, an inner grain and one far above
  for (int i = 0; i < 12; ++i) {
    const double a = 2 * 3.14159265358979323846 * i / 12;
    sim.add_grain(
        engine::sphere_grain(Vec3(0.01 * std::cos(a), 0.01 * std::sin(a), 0.02), 5e-4, 2120));
  }
  sim.add_grain(engine::sphere_grain(Vec3(0, 0, 0.02), 5e-4, 2120));
  sim.add_grain(engine::sphere_grain(Vec3(0.01, 0, 0.039), 5e-4, 2120));
  LateralGauge gauge(sim, 0.0, 0.0, 0.0105, 0.02, 1e-3, 2e-3);
  EXPECT_EQ(gauge.grain_count(), 12u);
  // move every grain radially out by 21 µm over one step: ε_l = −21e-6/10.5e-3 = −2e-3
  sim.step();
  const double dt = sim.timestep();
  for (std::size_t g = 0; g < sim.grain_count(); ++g) {
    const Vec3 p = sim.grain_positions()[g];
    const double r = std::hypot(p.x(), p.y());
    if (r > 0) sim.set_grain_velocity(g, Vec3(p.x() / r, p.y() / r, 0) * (21e-6 / dt));
  }
  sim.step();
  EXPECT_NEAR(gauge.read(sim), -2e-3, 1e-6);
}

std::vector<Vec3> plane_cloud(const Vec3& normal, std::size_t n_plane, std::size_t n_noise,
                              double jitter, std::uint64_t seed) {
  // points on the plane through (0, 0, 45 mm) inside a 38 × 90 mm cylinder, plus uniform noise
  std::vector<Vec3> pts;
  const Vec3 nrm = normal.normalized();
  const Vec3 u = nrm.unitOrthogonal(), v = nrm.cross(u);
  auto rnd = [&seed]() {
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(seed >> 11) * 0x1.0p-53;
  };
  const Vec3 c(0, 0, 0.045);
  while (pts.size() < n_plane) {
    const Vec3 p =
        c + (rnd() - 0.5) * 0.1 * u + (rnd() - 0.5) * 0.1 * v + (rnd() - 0.5) * 2 * jitter * nrm;
    if (std::hypot(p.x(), p.y()) < 0.019 && p.z() > 0 && p.z() < 0.09) pts.push_back(p);
  }
  for (std::size_t i = 0; i < n_noise; ++i) {
    const double r = 0.019 * std::sqrt(rnd()), a = 2 * 3.14159265358979323846 * rnd();
    pts.emplace_back(r * std::cos(a), r * std::sin(a), 0.09 * rnd());
  }
  return pts;
}

TEST(FailurePlane, RecoversAKnownInclinedPlaneDespiteOutliers) {
  // plane dipping 50° (normal at 50° from vertical), 300 cracks within ±0.5 mm, 150 outliers
  const double dip = 50.0 * 3.14159265358979323846 / 180.0;
  const Vec3 n(std::sin(dip) * std::cos(0.3), std::sin(dip) * std::sin(0.3), std::cos(dip));
  const auto pts = plane_cloud(n, 300, 150, 0.0005, 11);
  PlaneFitOptions o;
  o.inlier_distance_m = 0.002;
  const auto f = fit_failure_plane(pts, o);
  ASSERT_TRUE(f.valid) << f.note;
  EXPECT_NEAR(f.angle_to_horizontal_deg, 50.0, 1.0);
  EXPECT_GT(std::fabs(f.normal.dot(n)), std::cos(1.5 * 3.14159265358979323846 / 180));
  EXPECT_NEAR((f.point - Vec3(0, 0, 0.045)).dot(n), 0.0, 5e-4);
  EXPECT_GE(f.inliers, 300u);
  // deterministic
  const auto g = fit_failure_plane(pts, o);
  EXPECT_EQ(g.normal, f.normal);
}

TEST(FailurePlane, HorizontalAndVerticalPlanesAndTooFewPoints) {
  PlaneFitOptions o;
  o.inlier_distance_m = 0.002;
  EXPECT_NEAR(
      fit_failure_plane(plane_cloud(Vec3::UnitZ(), 200, 20, 0.0003, 5), o).angle_to_horizontal_deg,
      0.0, 1.0);
  EXPECT_NEAR(
      fit_failure_plane(plane_cloud(Vec3::UnitX(), 200, 20, 0.0003, 6), o).angle_to_horizontal_deg,
      90.0, 1.0);
  EXPECT_NEAR(plane_angle_to_horizontal_deg(Vec3(1, 0, 1)), 45.0, 1e-12);
  const auto few = fit_failure_plane({Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY()}, o);
  EXPECT_FALSE(few.valid);
  EXPECT_NE(few.note.find("fewer"), std::string::npos);
}

TEST(CompressionCurve, ReducedByTheIsrmRules) {
  // linear elastic curve E = 20 GPa, ν = 0.25 up to 100 MPa, then softening
  std::vector<CurvePoint> c;
  for (int i = 0; i <= 100; ++i) {
    CurvePoint p;
    p.axial_strain = 5e-5 * i;
    p.lateral_strain = -0.25 * p.axial_strain;
    p.axial_stress_pa = 20e9 * p.axial_strain;
    c.push_back(p);
  }
  for (int i = 1; i <= 10; ++i) {
    CurvePoint p;
    p.axial_strain = 5e-3 + 5e-5 * i;
    p.lateral_strain = -0.25 * 5e-3 - 2e-4 * i;
    p.axial_stress_pa = 100e6 - 5e6 * i;
    c.push_back(p);
  }
  const auto r = reduce_curve(c, 0.0);
  EXPECT_NEAR(r.peak_axial_stress_pa, 100e6, 1);
  EXPECT_NEAR(r.tangent_youngs_modulus_pa, 20e9, 1e3);
  EXPECT_NEAR(r.poisson_ratio, 0.25, 1e-9);
  EXPECT_NEAR(r.axial_strain_at_peak, 5e-3, 1e-15);
  EXPECT_EQ(curve_row(c[100]).size(), curve_columns().size());
  EXPECT_DOUBLE_EQ(curve_row(c[100])[5], 100.0);  // MPa column
}

TEST(Fields, LoveWeberStressOfACompressedPair) {
  // two bonded spheres pushed together by walls: grain stress tensor is compressive along z
  model::Material m;
  engine::Simulation sim(m);
  const double r = 1e-3;
  sim.add_grain(engine::sphere_grain(Vec3(0, 0, r), r, 2120));
  sim.add_grain(engine::sphere_grain(Vec3(0, 0, 3 * r), r, 2120));
  model::PlaneWall bottom, top;
  bottom.point = Vec3(0, 0, 0.0);
  bottom.normal = Vec3::UnitZ();
  top.point = Vec3(0, 0, 4 * r - 2e-6);
  top.normal = -Vec3::UnitZ();
  sim.add_plane_wall(bottom);
  sim.add_plane_wall(top);
  for (int i = 0; i < 200; ++i) sim.step();
  const auto s = grain_stresses(sim, 0.0);
  ASSERT_EQ(s.size(), 2u);
  for (const auto& t : s) {
    EXPECT_GT(t(2, 2), 0.0);                        // compression positive
    EXPECT_LT(std::fabs(t(0, 0)), 1e-6 * t(2, 2));  // nothing sideways
    EXPECT_NEAR(t(0, 2), t(2, 0), 1e-9 * t(2, 2));  // symmetric
  }
  // σzz = F·2r/V for a sphere loaded at both poles by F
  const double f = sim.plane_walls()[0].normal_force();
  const double v = 4.0 / 3.0 * 3.14159265358979323846 * r * r * r;
  EXPECT_NEAR(s[0](2, 2), f * 2 * r / v, 0.05 * f * 2 * r / v);
}

}  // namespace
}  // namespace arenite::measure
