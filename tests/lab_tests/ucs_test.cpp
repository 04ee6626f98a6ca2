// tests/lab_tests/ucs_test.cpp — small compression runs on a lattice cylinder: a UCS run
// reaches a peak and stops on the post-peak rule; the automatic loading rate is
// quasi-static (halving it changes the peak stress and the modulus by < 3 %); the
// triaxial peak axial stress rises with the confining pressure (membrane), which holds σ3.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "arenite/lab_tests/compression.hpp"
#include "arenite/lab_tests/lattice_cylinder.hpp"

namespace arenite::lab_tests {
namespace {

struct Outcome {
  CompressionTestState state;
  lab::IsrmResult isrm;
};

Outcome small_test(double rate_factor, TestKind kind = TestKind::Ucs, double sigma3 = 0.0) {
  const model::Material mat;
  LatticeCylinderOptions lo;
  lo.grains = 300;
  lo.diameter_m = 0.012;
  lo.height_m = 0.024;
  const auto spec = make_lattice_cylinder(lo, mat);
  engine::EngineOptions eo;
  eo.threads = 1;
  auto sim = spec.make_simulation(mat, eo);
  CompressionTestOptions o;
  o.kind = kind;
  o.confining_pressure_pa = sigma3;
  o.post_peak_axial_strain = 0.002;
  if (rate_factor != 1.0) {
    // the automatic rate, scaled
    auto probe_sim = spec.make_simulation(mat, eo);
    const auto probe = start_compression_test(probe_sim, o, spec.stats.porosity);
    o.axial_strain_rate_per_s = rate_factor * probe.strain_rate_per_s;
  }
  auto st = start_compression_test(sim, o, spec.stats.porosity);
  run_compression_test(sim, st, o, {});
  Outcome out{st, measure::reduce_curve(st.curve, sigma3)};
  std::printf(
      "%s s3=%.0f MPa rate %.3g /s (I_ref %.2g): peak q %.2f MPa at %.5f, E %.2f GPa, nu %.3f, %zu "
      "pts, %s\n",
      to_string(kind), sigma3 * 1e-6, st.strain_rate_per_s, st.inertial_number_reference,
      out.isrm.peak_deviator_stress_pa * 1e-6, out.isrm.axial_strain_at_peak,
      out.isrm.tangent_youngs_modulus_pa * 1e-9, out.isrm.poisson_ratio, st.curve.size(),
      st.stop_reason.c_str());
  return out;
}

TEST(Ucs, ReachesPeakAndStopsOnPostPeakRule) {
  const auto r = small_test(1.0);
  EXPECT_EQ(r.state.phase, TestPhase::Done);
  EXPECT_NE(r.state.stop_reason.find("fell to 70 %"), std::string::npos) << r.state.stop_reason;
  EXPECT_GT(r.isrm.peak_axial_stress_pa, 10e6);
  EXPECT_LT(r.state.curve.back().axial_stress_pa, 0.7 * r.isrm.peak_axial_stress_pa);
  EXPECT_GT(r.state.peak_index, 3u);
  EXPECT_LT(r.state.peak_index + 1, r.state.curve.size());
  EXPECT_GT(r.isrm.tangent_youngs_modulus_pa, 1e9);
  EXPECT_GT(r.state.curve.back().cracks_tensile + r.state.curve.back().cracks_shear, 10u);
  EXPECT_LT(r.state.inertial_number_reference, 1e-3);
  EXPECT_LT(inertial_number_at_peak(r.state, 2120.0), 1e-3);
}

TEST(Ucs, HalvingTheRateChangesPeakAndModulusByLessThanThreePercent) {
  const auto a = small_test(1.0);
  const auto b = small_test(0.5);
  EXPECT_NEAR(b.state.strain_rate_per_s, 0.5 * a.state.strain_rate_per_s,
              1e-12 * a.state.strain_rate_per_s);
  const double dpeak = std::fabs(b.isrm.peak_axial_stress_pa / a.isrm.peak_axial_stress_pa - 1);
  const double dmod =
      std::fabs(b.isrm.tangent_youngs_modulus_pa / a.isrm.tangent_youngs_modulus_pa - 1);
  std::printf("half rate: peak changes %.2f %%, tangent E %.2f %%\n", 100 * dpeak, 100 * dmod);
  EXPECT_LT(dpeak, 0.03);
  EXPECT_LT(dmod, 0.03);
}

TEST(Triaxial, MembraneHoldsSigma3AndPeakAxialStressRisesWithConfinement) {
  const auto lo = small_test(1.0, TestKind::Triaxial, 5e6);
  const auto hi = small_test(1.0, TestKind::Triaxial, 20e6);
  EXPECT_TRUE(lo.state.consolidation_converged);
  EXPECT_TRUE(hi.state.consolidation_converged);
  // the peak axial stress rises with confinement; on this 300-grain lattice cylinder the
  // peak DEVIATOR does not (107 MPa at 5 MPa, 105 MPa at 20 MPa: docs/lab-tests.md), so
  // that is not asserted here — `arenite reproduce` measures it on larger specimens.
  EXPECT_GT(hi.isrm.peak_axial_stress_pa, lo.isrm.peak_axial_stress_pa);
  // σ3 held by the membrane during loading
  EXPECT_DOUBLE_EQ(hi.state.curve.back().confining_stress_pa, 20e6);
  EXPECT_NEAR(hi.state.membrane.total_radial_force_n / hi.state.membrane.lateral_area_m2, 20e6,
              1.0);
}

TEST(LatticeCylinder, DeterministicStructure) {
  const model::Material mat;
  LatticeCylinderOptions lo;
  lo.grains = 500;
  const auto a = make_lattice_cylinder(lo, mat), b = make_lattice_cylinder(lo, mat);
  ASSERT_EQ(a.grains.size(), b.grains.size());
  EXPECT_GT(a.grains.size(), 300u);
  EXPECT_LT(a.grains.size(), 700u);
  EXPECT_NEAR(a.stats.coordination_number, 9.0, 0.1);
  EXPECT_GT(a.stats.porosity, 0.2);
  EXPECT_LT(a.stats.porosity, 0.7);
  for (std::size_t i = 0; i < a.grains.size(); ++i)
    EXPECT_EQ(a.grains[i].position, b.grains[i].position);
}

}  // namespace
}  // namespace arenite::lab_tests
