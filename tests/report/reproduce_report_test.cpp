// tests/report/reproduce_report_test.cpp — the paper's findings are checked on the runs'
// numbers (yes and no both reachable), runs without a peak are never used as strengths and
// the report says why a finding was not checked.
#include "arenite/report/reproduce_report.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace arenite::report {
namespace {

using ::testing::AllOf;
using ::testing::Contains;
using ::testing::HasSubstr;
using ::testing::Not;

ReproduceRun ucs(double k, double peak, double e, double plane) {
  ReproduceRun r;
  r.name = k == 2.5 ? "ucs_K2.5" : "ucs_K1";
  r.kind = "ucs";
  r.stiffness_ratio = k;
  r.peak_axial_stress_mpa = peak;
  r.peak_deviator_stress_mpa = peak;
  r.youngs_modulus_gpa = e;
  r.failure_plane_angle_deg = plane;
  r.dilation_onset_stress_mpa = 0.9 * peak;
  r.status = "ok";
  return r;
}

ReproduceRun triaxial(double s3, double k, double q, bool peak = true) {
  ReproduceRun r;
  r.name = "triaxial_" + std::to_string(static_cast<int>(s3)) + "MPa_K" + (k == 2.5 ? "2.5" : "1");
  r.kind = "triaxial";
  r.stiffness_ratio = k;
  r.confining_pressure_mpa = s3;
  r.peak_deviator_stress_mpa = q;
  r.peak_axial_stress_mpa = q + s3;
  r.status = "ok";
  r.peak_reached = peak;
  r.stop_reason = peak ? "deviator stress fell to 70 % of its peak"
                       : "axial strain reached max_axial_strain = 0.03";
  return r;
}

std::vector<ReproduceRun> study() {
  return {ucs(2.5, 130, 20, 50),      ucs(1, 180, 26, 80),    triaxial(5, 2.5, 150),
          triaxial(10, 2.5, 170),     triaxial(15, 2.5, 185), triaxial(20, 2.5, 200),
          triaxial(5, 1, 190),        triaxial(10, 1, 210),   triaxial(15, 1, 350, false),
          triaxial(20, 1, 410, false)};
}

TEST(PaperFindings, MetFindingsSayYesWithTheirNumbers) {
  const auto lines = check_paper_findings(study(), {});
  EXPECT_THAT(lines, Contains(AllOf(HasSubstr("closer"), HasSubstr("**yes**"),
                                    HasSubstr("5.0 vs 55.0 MPa"))));
  EXPECT_THAT(lines, Contains(AllOf(HasSubstr("UCS (K = 2.5)"), HasSubstr("**yes**"),
                                    HasSubstr("+4.0 %"))));
  EXPECT_THAT(lines, Contains(AllOf(HasSubstr("failure plane"), HasSubstr("**yes**"))));
  EXPECT_THAT(lines, Contains(AllOf(HasSubstr("K = 2.5: **yes**"),
                                    HasSubstr("150.0, 170.0, 185.0, 200.0"))));
}

TEST(PaperFindings, MissedFindingsSayNo) {
  auto runs = study();
  runs[0] = ucs(2.5, 233.5, 24.4, 79);  // the 1 000-grain figures of docs/lab-tests.md
  runs[1] = ucs(1, 169.4, 26.4, 80);
  runs[4].peak_deviator_stress_mpa = 160;  // 15 MPa below 10 MPa
  const auto lines = check_paper_findings(runs, {});
  EXPECT_THAT(lines, Contains(AllOf(HasSubstr("closer"), HasSubstr("**no**"))));
  EXPECT_THAT(lines, Contains(AllOf(HasSubstr("UCS (K = 2.5)"), HasSubstr("**no**"),
                                    HasSubstr("+86.8 %"))));
  EXPECT_THAT(lines, Contains(AllOf(HasSubstr("E (K = 2.5)"), HasSubstr("**no**"))));
  EXPECT_THAT(lines, Contains(AllOf(HasSubstr("failure plane"), HasSubstr("**no**"))));
  EXPECT_THAT(lines, Contains(AllOf(HasSubstr("K = 2.5: **no**"))));
}

TEST(PaperFindings, RunsWithoutAPeakAreNotStrengths) {
  const auto runs = study();
  const auto lines = check_paper_findings(runs, {});
  // K = 1's 15 and 20 MPa runs hardened to the strain limit: 10 → 15 MPa holds on the lower
  // bound (350 > 210), 15 → 20 MPa cannot be decided (a bound before it)
  EXPECT_THAT(lines, Contains(AllOf(HasSubstr("K = 1: undecided"),
                                    HasSubstr("190.0, 210.0, ≥ 350.0, ≥ 410.0 MPa"))));
  EXPECT_THAT(lines, Not(Contains(AllOf(HasSubstr("rises with"), HasSubstr("K = 1: **")))));
  // the UCS checks never use a run without a peak
  auto no_peak_ucs = runs;
  no_peak_ucs[0].peak_reached = false;
  no_peak_ucs[0].stop_reason = "axial strain reached max_axial_strain = 0.03";
  EXPECT_THAT(check_paper_findings(no_peak_ucs, {}),
              Contains(AllOf(HasSubstr("not checked"), HasSubstr("ucs_K2.5 has no peak"))));
  const auto md = format_reproduce_report(runs, {}, {});
  EXPECT_THAT(md, HasSubstr("**no peak** (axial strain reached max_axial_strain = 0.03)"));
}

TEST(PaperFindings, ALowerBoundAboveAnExactPeakStillShowsTheRise) {
  auto runs = study();
  runs[5].peak_reached = false;  // K = 2.5, 20 MPa: ≥ 200 > 185 exact
  runs[5].stop_reason = "axial strain reached max_axial_strain = 0.03";
  EXPECT_THAT(check_paper_findings(runs, {}),
              Contains(AllOf(HasSubstr("K = 2.5: **yes**"), HasSubstr("185.0, ≥ 200.0 MPa"))));
  runs[5].peak_deviator_stress_mpa = 180;  // a bound below the exact 185 decides nothing
  EXPECT_THAT(check_paper_findings(runs, {}), Contains(HasSubstr("K = 2.5: undecided")));
  runs[5].peak_reached = true;  // an exact fall is a no
  EXPECT_THAT(check_paper_findings(runs, {}), Contains(HasSubstr("K = 2.5: **no**")));
}

TEST(PaperFindings, AFailedUcsRunLeavesItsFindingsUnchecked) {
  auto runs = study();
  runs[0].status = "failed (exit 3, see runs/ucs_K2.5.log)";
  const auto lines = check_paper_findings(runs, {});
  EXPECT_THAT(lines, Contains(AllOf(HasSubstr("not checked"), HasSubstr("ucs_K2.5 failed"))));
  EXPECT_THAT(lines, Not(Contains(HasSubstr("UCS (K = 2.5) within"))));
}

}  // namespace
}  // namespace arenite::report
