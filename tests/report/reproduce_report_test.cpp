// tests/report/reproduce_report_test.cpp — the paper's findings follow from fixed per-seed
// numbers by the scatter rule (reproduce_report.hpp): yes, no and undecided all reachable
// for each finding, one seed decides on the values and says so, runs without a peak are
// never used as strengths, a calibrated set's UCS and E are "fitted", and the report shows
// both sets side by side with what was fitted and what predicted.
#include "arenite/report/reproduce_report.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace arenite::report {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

std::string kname(double k) {
  return k == 2.5 ? "2.5" : "1";
}

ReproduceRun ucs(double k, long seed, double peak, double e, double plane,
                 std::optional<double> onset) {
  ReproduceRun r;
  r.name = "ucs_K" + kname(k);
  r.kind = "ucs";
  r.stiffness_ratio = k;
  r.seed = seed;
  r.peak_axial_stress_mpa = peak;
  r.peak_deviator_stress_mpa = peak;
  r.youngs_modulus_gpa = e;
  r.failure_plane_angle_deg = plane;
  r.dilation_onset_stress_mpa = onset;
  r.failure_mode = "single shear";
  r.status = "ok";
  return r;
}

ReproduceRun triaxial(double s3, double k, long seed, double q, double plane = 40,
                      bool peak = true) {
  ReproduceRun r;
  r.name = "triaxial_" + std::to_string(static_cast<int>(s3)) + "MPa_K" + kname(k);
  r.kind = "triaxial";
  r.stiffness_ratio = k;
  r.confining_pressure_mpa = s3;
  r.seed = seed;
  r.peak_deviator_stress_mpa = q;
  r.peak_axial_stress_mpa = q + s3;
  r.failure_plane_angle_deg = plane;
  r.status = "ok";
  r.peak_reached = peak;
  r.stop_reason = peak ? "deviator stress fell to 70 % of its peak"
                       : "axial strain reached max_axial_strain = 0.03";
  return r;
}

/// One set: each run on the seeds 42, 43, 44 with the values v ± d (v − d, v, v + d).
StudySet study(double ucs25 = 126, double ucs1 = 160, double spread = 4) {
  StudySet s;
  s.name = "calibrated";
  s.seeds = {42, 43, 44};
  for (int i = 0; i < 3; ++i) {
    const long seed = 42 + i;
    const double d = (i - 1) * spread;
    s.runs["ucs_K2.5"].push_back(ucs(2.5, seed, ucs25 + d, 18.6 + 0.1 * d, 60, 100));
    s.runs["ucs_K1"].push_back(ucs(1, seed, ucs1 + d, 22 + 0.1 * d, 70, std::nullopt));
    for (const double k : {2.5, 1.0})
      for (const double s3 : {5.0, 10.0, 15.0, 20.0}) {
        const auto r = triaxial(s3, k, seed, (k == 2.5 ? 140 : 170) + 4 * s3 + d, 45 + 2 * d);
        s.runs[r.name].push_back(r);
      }
  }
  return s;
}

const Finding& find(const std::vector<Finding>& f, const std::string& what) {
  for (const auto& x : f)
    if (x.what.find(what) != std::string::npos) return x;
  static Finding none;
  ADD_FAILURE() << "no finding " << what;
  return none;
}

TEST(SeedStat, MeanAndSampleStandardDeviation) {
  const auto s = seed_stat({122, 126, 130});
  EXPECT_EQ(s.n, 3u);
  EXPECT_DOUBLE_EQ(s.mean, 126);
  EXPECT_DOUBLE_EQ(s.sd, 4);
  EXPECT_DOUBLE_EQ(seed_stat({5}).sd, 0);
  EXPECT_EQ(seed_stat({}).n, 0u);
}

TEST(Findings, CloserToTheLabUcsFollowsTheScatterRule) {
  // K = 2.5 1 MPa away, K = 1 35 MPa away: difference 34 > scatter 4 + 4 → yes
  auto f = find(check_findings(study(126, 160), {}, true), "closer");
  EXPECT_EQ(f.verdict, Verdict::yes);
  EXPECT_THAT(f.numbers, HasSubstr("1.0 vs 35.0 MPa away"));
  EXPECT_THAT(f.numbers, HasSubstr("126.0 ± 4.0"));
  EXPECT_FALSE(f.one_seed);
  // 1 vs 7 MPa away: difference 6 < scatter 8 → undecided
  EXPECT_EQ(find(check_findings(study(126, 132), {}, true), "closer").verdict, Verdict::undecided);
  // K = 1 closer by 29 MPa: no
  EXPECT_EQ(find(check_findings(study(160, 126), {}, true), "closer").verdict, Verdict::no);
  // the same 6 MPa with a scatter of 2 + 2 → yes
  EXPECT_EQ(find(check_findings(study(126, 132, 2), {}, true), "closer").verdict, Verdict::yes);
}

TEST(Findings, OneSeedDecidesOnTheValuesAndSaysSo) {
  auto s = study(126, 134);
  for (auto& [name, runs] : s.runs) runs.resize(1);
  s.seeds = {42};
  const auto f = find(check_findings(s, {}, true), "closer");
  EXPECT_EQ(f.verdict, Verdict::yes);  // 3 vs 5 MPa away (values 122, 130), no scatter
  EXPECT_TRUE(f.one_seed);
  EXPECT_THAT(f.text(), HasSubstr("one seed: scatter not measured"));
  EXPECT_THAT(f.text(), HasSubstr("**yes**"));
}

TEST(Findings, TheRiseWithSigma3StepByStep) {
  auto s = study();
  // K = 2.5: 160, 180, 200, 220 ± 4: every step 20 > 8 → yes
  EXPECT_EQ(
      find(check_findings(s, {}, true), "rises with σ3 (5 < 10 < 15 < 20 MPa), K = 2.5").verdict,
      Verdict::yes);
  EXPECT_THAT(
      find(check_findings(s, {}, true), "rises with σ3 (5 < 10 < 15 < 20 MPa), K = 2.5").numbers,
      HasSubstr("160.0 ± 4.0, 180.0 ± 4.0, 200.0 ± 4.0, 220.0 ± 4.0 MPa"));
  // a step of 5 MPa within the scatter 8: undecided
  for (auto& r : s.runs["triaxial_20MPa_K2.5"]) *r.peak_deviator_stress_mpa -= 15;
  EXPECT_EQ(
      find(check_findings(s, {}, true), "rises with σ3 (5 < 10 < 15 < 20 MPa), K = 2.5").verdict,
      Verdict::undecided);
  // a fall of 15 MPa beyond the scatter: no
  for (auto& r : s.runs["triaxial_20MPa_K2.5"]) *r.peak_deviator_stress_mpa -= 20;
  EXPECT_EQ(
      find(check_findings(s, {}, true), "rises with σ3 (5 < 10 < 15 < 20 MPa), K = 2.5").verdict,
      Verdict::no);
}

TEST(Findings, RunsWithoutAPeakAreLowerBounds) {
  auto s = study();
  // K = 1 at 15 MPa hardened to the strain limit on one seed: 10 → 15 holds on the bound,
  // 15 → 20 cannot be decided (a bound before it)
  s.runs["triaxial_15MPa_K1"][1].peak_reached = false;
  const auto f = find(check_findings(s, {}, true), "rises with σ3 (5 < 10 < 15 < 20 MPa), K = 1");
  EXPECT_EQ(f.verdict, Verdict::undecided);
  EXPECT_THAT(f.numbers, HasSubstr("≥ 230.0"));
  // a UCS run without a peak is not a strength: its seed is left out
  auto t = study();
  t.runs["ucs_K2.5"][0].peak_reached = false;
  t.runs["ucs_K2.5"][1].peak_reached = false;
  t.runs["ucs_K2.5"][2].peak_reached = false;
  const auto g = find(check_findings(t, {}, true), "closer");
  EXPECT_EQ(g.verdict, Verdict::not_checked);
  EXPECT_THAT(g.numbers, HasSubstr("ucs_K2.5 (seed 42) has no peak"));
}

TEST(Findings, DilationOnEverySeedNoneOrSome) {
  auto s = study();
  EXPECT_EQ(find(check_findings(s, {}, true), "dilation").verdict, Verdict::yes);
  EXPECT_THAT(find(check_findings(s, {}, true), "dilation").numbers, HasSubstr("3 of 3 seed(s)"));
  s.runs["ucs_K2.5"][2].dilation_onset_stress_mpa.reset();
  EXPECT_EQ(find(check_findings(s, {}, true), "dilation").verdict, Verdict::undecided);
  for (auto& r : s.runs["ucs_K2.5"]) r.dilation_onset_stress_mpa.reset();
  EXPECT_EQ(find(check_findings(s, {}, true), "dilation").verdict, Verdict::no);
}

TEST(Findings, TheFailurePlaneIsScoredOnTheTriaxialAt15MPa) {
  auto s = study();  // the UCS planes are 60°: never used; triaxial_15MPa_K2.5 37, 45, 53
  auto f = find(check_findings(s, {}, true), "failure plane");
  EXPECT_THAT(f.what, HasSubstr("triaxial_15MPa_K2.5"));
  EXPECT_EQ(f.verdict, Verdict::yes);  // 45 ± 8 inside 30-60
  for (auto& r : s.runs["triaxial_15MPa_K2.5"]) *r.failure_plane_angle_deg += 13;  // 58 ± 8
  EXPECT_EQ(find(check_findings(s, {}, true), "failure plane").verdict, Verdict::undecided);
  for (auto& r : s.runs["triaxial_15MPa_K2.5"]) *r.failure_plane_angle_deg -= 40;  // 18 ± 8
  EXPECT_EQ(find(check_findings(s, {}, true), "failure plane").verdict, Verdict::no);
  for (auto& r : s.runs["triaxial_15MPa_K2.5"]) r.failure_plane_localisation_angle_deg = 44;
  EXPECT_THAT(find(check_findings(s, {}, true), "failure plane").numbers,
              HasSubstr("strain localisation 44.0 ± 0.0° (shown, not scored)"));
}

TEST(Findings, TheCalibratedSetsUcsAndModulusAreFittedNotFindings) {
  const auto s = study();
  EXPECT_EQ(find(check_findings(s, {}, true), "UCS (K = 2.5) within").verdict, Verdict::fitted);
  EXPECT_THAT(find(check_findings(s, {}, true), "UCS (K = 2.5) within").numbers,
              HasSubstr("seed 42 122.0 MPa, fitted; over the 3 seeds 126.0 ± 4.0 MPa, the other "
                        "seeds predicted"));
  EXPECT_EQ(find(check_findings(s, {}, true), "E (K = 2.5) within").verdict, Verdict::fitted);
  EXPECT_EQ(find(check_findings(s, {}, false), "UCS (K = 2.5) within").verdict, Verdict::yes);
  const auto stated = study(250, 190, 10);  // the Table 1 inputs at 1 000 grains
  EXPECT_EQ(find(check_findings(stated, {}, false), "UCS (K = 2.5) within").verdict, Verdict::no);
}

TEST(Findings, AFailedRunLeavesItsFindingsUnchecked) {
  auto s = study();
  for (auto& r : s.runs["ucs_K1"]) r.status = "failed (exit 3, see runs/ucs_K1.log)";
  const auto f = find(check_findings(s, {}, true), "closer");
  EXPECT_EQ(f.verdict, Verdict::not_checked);
  EXPECT_THAT(f.numbers, HasSubstr("ucs_K1 (seed 42) failed"));
  s.runs.erase("triaxial_10MPa_K1");
  EXPECT_THAT(
      find(check_findings(s, {}, true), "rises with σ3 (5 < 10 < 15 < 20 MPa), K = 1").numbers,
      HasSubstr("triaxial_10MPa_K1 was not run"));
}

TEST(StudyReport, BothSetsSideBySideWithWhatWasFittedAndPredicted) {
  auto c = study();
  auto a = study(250, 190, 10);
  a.name = "as_stated";
  for (auto* s : {&a, &c}) {
    s->mohr_coulomb[2.5] = {{42, true, 150, 31, 40, 0.99, 5, ""},
                            {43, true, 154, 33, 42, 0.98, 5, ""},
                            {44, false, 0, 0, 0, 0, 0, "fewer than two peaks"}};
    ReproduceRun b;
    b.name = "brazilian_K2.5";
    b.kind = "brazilian";
    b.stiffness_ratio = 2.5;
    b.seed = 42;
    b.tensile_strength_mpa = 21;
    b.status = "ok";
    s->runs[b.name].push_back(b);
  }
  CalibrationOutcome cal;
  cal.status = "converged";
  cal.simulations = 3;
  cal.modulus_scale = 0.66;
  cal.strength_scale = 0.5;
  cal.ucs_mpa = 124.0;
  cal.youngs_modulus_gpa = 18.9;
  const auto md = format_study_report(a, c, cal, {}, {});
  EXPECT_THAT(md, HasSubstr("**converged** after **3** simulation(s), modulus scale **0.6600**, "
                            "strength scale **0.5000**"));
  EXPECT_THAT(md, HasSubstr("UCS 124.0 MPa (-0.8 %)"));
  EXPECT_THAT(md, HasSubstr("| K = 2.5 closer to the lab UCS (125 MPa) than K = 1 | **yes** ("));
  EXPECT_THAT(md, HasSubstr("| UCS (MPa) | ucs_K2.5 | 126.0 ± 4.0 | fitted (seed 42), other "
                            "seeds predicted | 250.0 ± 10.0 | 125 |"));
  EXPECT_THAT(md, HasSubstr("| UCS (MPa) | ucs_K1 | 160.0 ± 4.0 | predicted |"));
  EXPECT_THAT(md, HasSubstr("| failure mode | ucs_K2.5 | seed 42: single shear"));
  EXPECT_THAT(md, HasSubstr("| triaxial_15MPa_K2.5 | 200.0 ± 4.0 |"));
  EXPECT_THAT(md, HasSubstr("σc 152.0 ± 2.8 MPa, φ 32.0 ± 1.4°"));
  EXPECT_THAT(md, HasSubstr("seed 44: fewer than two peaks"));
  EXPECT_THAT(md, HasSubstr("| 2.5 | 21.00 | 6.00 | 21.00 | 11.90 |"));
  EXPECT_THAT(md, HasSubstr("## Every run: calibrated"));
  EXPECT_THAT(md, Not(HasSubstr("one seed: scatter not measured")));
}

}  // namespace
}  // namespace arenite::report
