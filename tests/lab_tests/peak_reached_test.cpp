// tests/lab_tests/peak_reached_test.cpp — a curve has a peak only when the stress after it
// fell below the stop fraction or the strain went post_peak_axial_strain past it; a run
// that stops while hardening (max_axial_strain, max_steps) has none.
#include <gtest/gtest.h>

#include "arenite/lab_tests/compression.hpp"

namespace arenite::lab_tests {
namespace {

CompressionTestState curve(std::initializer_list<std::pair<double, double>> strain_q_mpa) {
  CompressionTestState st;
  for (const auto& [e, q] : strain_q_mpa) {
    measure::CurvePoint p;
    p.axial_strain = e;
    p.deviator_stress_pa = q * 1e6;
    p.axial_stress_pa = q * 1e6;
    st.curve.push_back(p);
    if (p.deviator_stress_pa > st.peak_deviator_pa) {
      st.peak_deviator_pa = p.deviator_stress_pa;
      st.peak_index = st.curve.size() - 1;
    }
  }
  return st;
}

TEST(PeakReached, SofteningBelowTheStopFractionIsAPeak) {
  CompressionTestOptions o;
  o.stop_stress_fraction = 0.7;
  o.post_peak_axial_strain = 0.01;
  EXPECT_TRUE(peak_reached(curve({{0.0, 0}, {0.005, 100}, {0.006, 69}}), o));
  EXPECT_FALSE(peak_reached(curve({{0.0, 0}, {0.005, 100}, {0.006, 71}}), o));
}

TEST(PeakReached, StrainPastThePeakIsAPeak) {
  CompressionTestOptions o;
  o.stop_stress_fraction = 0.7;
  o.post_peak_axial_strain = 0.004;
  EXPECT_TRUE(peak_reached(curve({{0.0, 0}, {0.010, 200}, {0.014, 190}}), o));
  EXPECT_FALSE(peak_reached(curve({{0.0, 0}, {0.010, 200}, {0.0139, 190}}), o));
  o.post_peak_axial_strain = 0;  // rule off: only the stress drop counts
  EXPECT_FALSE(peak_reached(curve({{0.0, 0}, {0.010, 200}, {0.03, 190}}), o));
}

TEST(PeakReached, HardeningToTheLastPointIsNoPeak) {
  CompressionTestOptions o;
  EXPECT_FALSE(peak_reached(curve({{0.0, 0}, {0.01, 200}, {0.02, 300}, {0.03, 350}}), o));
  EXPECT_FALSE(peak_reached(CompressionTestState{}, o));
}

}  // namespace
}  // namespace arenite::lab_tests
