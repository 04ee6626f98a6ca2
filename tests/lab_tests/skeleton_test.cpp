// tests/lab_tests/skeleton_test.cpp — the uncemented-skeleton check: the mobilised friction
// angle of hand-computable stress states; a skeleton triaxial removes every bond once
// consolidated, keeps σ3 and mobilises an angle that rises with the grain friction; the
// check refuses a UCS test; the proxy check of `arenite sample` reports its peak.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <stdexcept>

#include "arenite/lab_tests/compression.hpp"
#include "arenite/lab_tests/skeleton_check.hpp"
#include "arenite/sample/builder.hpp"

namespace arenite::lab_tests {
namespace {

TEST(MobilisedFrictionAngle, HandComputableStressStates) {
  measure::CurvePoint p;
  p.confining_stress_pa = 10e6;
  // σ1/σ3 = 3: sin φ = 2/4, φ = 30°
  p.axial_stress_pa = 30e6;
  EXPECT_NEAR(mobilised_friction_angle_deg(p), 30.0, 1e-12);
  // σ1 = σ3: nothing mobilised
  p.axial_stress_pa = 10e6;
  EXPECT_NEAR(mobilised_friction_angle_deg(p), 0.0, 1e-12);
  // σ1/σ3 = tan²(45° + φ/2) is the Mohr–Coulomb identity: φ = 40°
  const double t = std::tan((45.0 + 20.0) * std::numbers::pi / 180.0);
  p.axial_stress_pa = 10e6 * t * t;
  EXPECT_NEAR(mobilised_friction_angle_deg(p), 40.0, 1e-10);
  // no confinement: undefined
  p.confining_stress_pa = 0.0;
  EXPECT_TRUE(std::isnan(mobilised_friction_angle_deg(p)));
}

/// A 150-grain cemented-overlap cylinder (12 × 24 mm): small, most grains at the walls.
sample::SampleOptions small_overlap(double porosity) {
  sample::SampleOptions o;
  o.geometry = std::make_shared<sample::CylinderSpecimen>(sample::CylinderDimensions{0.012, 0.024});
  o.grains = 150;
  o.seed = 5;
  o.threads = 1;
  o.target_porosity = porosity;
  o.target_coordination_number = 7.0;
  o.coordination_tolerance = 3.0;
  return o;
}

struct SkeletonRun {
  CompressionTestState state;
  std::size_t intact_bonds_after = 0;
  std::size_t bonds_built = 0;
};

SkeletonRun skeleton_triaxial(double friction_coefficient, double sigma3_pa) {
  model::Material mat;
  mat.friction_coefficient = friction_coefficient;
  const sample::Specimen sp = sample::build_specimen(small_overlap(0.28), mat);
  engine::EngineOptions eo;
  eo.threads = 1;
  engine::Simulation sim = sp.make_simulation(mat, eo);
  CompressionTestOptions o;
  o.kind = TestKind::Triaxial;
  o.confining_pressure_pa = sigma3_pa;
  o.skeleton = true;
  o.post_peak_axial_strain = 0.004;
  o.max_axial_strain = 0.02;  // frictionless grains may still harden there: their angle is low
  o.record_every_axial_strain = 1e-4;
  auto st = start_compression_test(sim, o, sp.stats.porosity);
  run_compression_test(sim, st, o, {});
  SkeletonRun r{st, sim.intact_bond_count(), sp.bonds.size()};
  std::printf(
      "skeleton mu %.2f s3 %.0f MPa: %zu bonds built, peak phi %.1f deg at %.4f, end %.1f\n",
      friction_coefficient, sigma3_pa * 1e-6, r.bonds_built,
      mobilised_friction_angle_deg(st.curve[st.peak_index]), st.curve[st.peak_index].axial_strain,
      mobilised_friction_angle_deg(st.curve.back()));
  return r;
}

TEST(Skeleton, BondsAreRemovedAndTheAngleRisesWithGrainFriction) {
  const SkeletonRun rough = skeleton_triaxial(0.6, 5e6);
  const SkeletonRun smooth = skeleton_triaxial(0.0, 5e6);
  for (const SkeletonRun* r : {&rough, &smooth}) {
    EXPECT_GT(r->bonds_built, 100u);  // the specimen was cemented...
    EXPECT_TRUE(r->state.bonds_removed);
    EXPECT_EQ(r->intact_bonds_after, 0u);  // ...and loaded without any bond
    EXPECT_EQ(r->state.phase, TestPhase::Done);
    ASSERT_GT(r->state.curve.size(), 5u);
    // σ3 held by the membrane during the loading
    for (const auto& p : r->state.curve) EXPECT_NEAR(p.confining_stress_pa, 5e6, 1e-6 * 5e6);
    // no crack is counted: the bonds were removed, not broken
    EXPECT_EQ(r->state.curve.back().cracks_tensile + r->state.curve.back().cracks_shear, 0u);
  }
  const double rough_peak = mobilised_friction_angle_deg(rough.state.curve[rough.state.peak_index]);
  const double smooth_peak =
      mobilised_friction_angle_deg(smooth.state.curve[smooth.state.peak_index]);
  // an uncemented skeleton carries a frictional deviator, far less than a cemented specimen
  // (whose σ1 at σ3 = 5 MPa is above 100 MPa): φ between 10 and 60°; frictionless grains
  // mobilise only what geometry gives them
  EXPECT_GT(rough_peak, 10.0);
  EXPECT_LT(rough_peak, 60.0);
  EXPECT_LT(smooth_peak, rough_peak - 5.0);
  EXPECT_LT(smooth_peak, 30.0);
}

TEST(Skeleton, IsRefusedOutsideATriaxialTest) {
  const model::Material mat;
  const sample::Specimen sp = sample::build_specimen(small_overlap(0.28), mat);
  engine::EngineOptions eo;
  eo.threads = 1;
  engine::Simulation sim = sp.make_simulation(mat, eo);
  CompressionTestOptions o;
  o.kind = TestKind::Ucs;
  o.skeleton = true;
  EXPECT_THROW(start_compression_test(sim, o, sp.stats.porosity), std::invalid_argument);
}

TEST(SkeletonCheck, ProxyReportsItsPeakAndWhatItRanOn) {
  model::Material mat;
  sample::SampleOptions so = small_overlap(0.28);
  SkeletonCheckOptions co;
  co.proxy_grains = 150;
  co.confining_pressure_pa = 5e6;
  const sample::SkeletonCheck a = check_skeleton(so, mat, co);
  EXPECT_TRUE(a.done);
  EXPECT_EQ(a.grains, 150u);
  EXPECT_EQ(a.confining_pressure_pa, 5e6);
  EXPECT_EQ(a.friction_coefficient, mat.friction_coefficient);
  EXPECT_GT(a.friction_angle_peak_deg, 10.0);
  EXPECT_TRUE(a.peak_reached);  // rough grains at 5 MPa peak within 1 % and soften
  EXPECT_GT(a.axial_strain_at_peak, 0.0);
  EXPECT_LT(a.friction_angle_peak_deg, 60.0);
}

}  // namespace
}  // namespace arenite::lab_tests
