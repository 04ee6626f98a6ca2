// report/reproduce_report.hpp — the markdown report of `arenite reproduce`: the paper's
// study (Antony et al.: UCS ≈ 125 MPa, E = 18.6 GPa, failure plane ≈ 45°) run as two sets
// on the same specimens — "as stated" (Table 1 as the paper gives it) and "calibrated"
// (the modulus and bond strength scales fitted on the K = 2.5 UCS test of the first seed,
// every other number a prediction) — each run repeated on one or more specimen seeds.
//
// Promise: check_findings and format_study_report are pure functions of plain values (the
// runs' summaries, per set, per run name, per seed): nothing is adjusted or re-measured.
// Every quantity is reported as mean ± SD over the seeds that gave it (sample SD, n − 1;
// one seed: the value alone). The verdict of each finding follows from those numbers by
// the scatter rule:
//   - a comparison "a > b": d = mean(a) − mean(b), scatter s = SD(a) + SD(b): **yes** when
//     d > s, **no** when d < −s, otherwise **undecided**;
//   - a band "x within c ± w": **yes** when [mean − SD, mean + SD] lies inside [c − w,
//     c + w], **no** when it lies wholly outside, otherwise **undecided**;
//   - a property each seed has or lacks (dilation before the peak): **yes** when every seed
//     has it, **no** when none has, **undecided** when the seeds disagree;
//   - with one seed (any quantity of the finding from a single seed) the scatter is not
//     measured: the same rules with SD = 0 decide, and the verdict says "one seed: scatter
//     not measured".
// A run without a peak on some seed (results.peak_reached false) gives a lower bound: no
// strength finding uses it, except that a step of the rise with σ3 onto it holds when the
// bound's mean exceeds the exact peak before it beyond the scatter; a step from a bound is
// undecided. A finding whose runs failed or are missing is "not checked", with the reason.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace arenite::report {

/// One run on one specimen seed (summary.json's results).
struct ReproduceRun {
  std::string name;            ///< e.g. "ucs_K2.5", "triaxial_15MPa_K1", "brazilian_K2.5"
  std::string kind;            ///< "ucs", "triaxial" or "brazilian"
  double stiffness_ratio = 0;  ///< K
  double confining_pressure_mpa = 0;
  long seed = 0;    ///< the specimen's seed (sample.seed)
  std::string dir;  ///< the run's directory relative to the report (e.g. "calibrated/runs/ucs_K1")
  std::optional<double> peak_axial_stress_mpa, peak_deviator_stress_mpa, youngs_modulus_gpa,
      poisson_ratio, axial_strain_at_peak, failure_plane_angle_deg, dilation_onset_stress_mpa;
  /// results.failure_plane_localisation_angle_deg (the strain-localisation measure), shown
  std::optional<double> failure_plane_localisation_angle_deg;
  /// results.failure_mode ("axial splitting", "single shear", "conjugate shear"; "" absent):
  /// reported, never scored
  std::string failure_mode;
  std::optional<double> tensile_strength_mpa;  ///< Brazilian: 2P/(πDt)
  bool central_diametral_crack = false;        ///< Brazilian
  long grains = 0;                             ///< Brazilian: the disc's grains
  long cracks_tensile = 0, cracks_shear = 0;
  double wall_s = 0;
  double cpu_s = 0;    ///< the run's process CPU time (performance.cpu_s)
  std::string status;  ///< "ok" or the failure
  /// false when the run stopped while still hardening (results.peak_reached): its "peak"
  /// values are the last recorded ones, a lower bound (see the rules above)
  bool peak_reached = true;
  std::string stop_reason;
};

/// The Mohr–Coulomb envelope fitted to one seed's triaxial and UCS peaks of one K.
struct MohrCoulombSeed {
  long seed = 0;
  bool valid = false;
  double uniaxial_strength_mpa = 0, friction_angle_deg = 0, cohesion_mpa = 0, r_squared = 0;
  int points = 0;
  std::string note;  ///< why it is not valid, or which runs were left out (no peak)
};

/// One set of the study.
struct StudySet {
  std::string name;         ///< "as_stated" or "calibrated"
  std::vector<long> seeds;  ///< the specimen seeds, in order (the first is the calibration's)
  /// run name → the run on each seed (seed order)
  std::map<std::string, std::vector<ReproduceRun>> runs;
  std::map<double, std::vector<MohrCoulombSeed>> mohr_coulomb;  ///< K → one per seed
};

struct PaperValues {
  double ucs_mpa = 125.0;
  double youngs_modulus_gpa = 18.6;
  double failure_plane_angle_deg = 45.0;
  double failure_plane_band_deg = 15.0;  ///< "≈ 45°" read as 45° ± 15°
  double ucs_band = 0.20;                ///< the as-stated set's UCS band (relative)
  double youngs_modulus_band = 0.25;     ///< the as-stated set's E band (relative)
  double failure_plane_sigma3_mpa = 15;  ///< the triaxial where the paper measured its plane
};

/// mean ± SD over the seeds (sample SD; 0 with one value).
struct SeedStat {
  std::size_t n = 0;
  double mean = 0, sd = 0;
};
SeedStat seed_stat(const std::vector<double>& values);

enum class Verdict { yes, no, undecided, not_checked, fitted };
const char* verdict_text(Verdict v);  ///< "**yes**", "**no**", "undecided", "not checked", "fitted"

struct Finding {
  std::string what;  ///< the finding
  Verdict verdict = Verdict::not_checked;
  std::string numbers;  ///< the numbers it was decided on, or why it was not checked
  bool one_seed = false;
  std::string text() const;  ///< verdict, numbers and the one-seed mark
};

/// The paper's findings on one set (runs named ucs_K<k>, triaxial_<σ3>MPa_K<k>), in this
/// order: UCS (K = 2.5) within 125 MPa ± 20 % and E within 18.6 GPa ± 25 % (`fitted` on a
/// calibrated set: not findings there), K = 2.5 closer to the lab UCS than K = 1, the
/// triaxial peak deviator rising with σ3 for K = 2.5 and K = 1 (5 < 10 < 15 < 20 MPa),
/// dilation before the peak (UCS, K = 2.5), the failure plane of the triaxial at σ3 =
/// 15 MPa, K = 2.5 (results.failure_plane_angle_deg) within 45° ± 15°.
std::vector<Finding> check_findings(const StudySet& set, const PaperValues& paper, bool calibrated);

/// What the calibration of the calibrated set gave (DIR/calibrated/calibration.json).
struct CalibrationOutcome {
  std::string status;  ///< "converged", "not converged", "conflicting targets", or the failure
  std::string message;
  int simulations = 0;
  std::optional<double> modulus_scale, strength_scale;
  std::optional<double> ucs_mpa, youngs_modulus_gpa;  ///< the best simulation's
  double tolerance = 0.05;
  int max_simulations = 8;
};

struct ReproduceContext {
  std::vector<std::string> specimens;  ///< one line per seed: grains, porosity, coordination
  bool quick = false;
  double total_wall_s = 0;
  double total_cpu_s = 0;            ///< reproduce's own process and all its runs
  std::string load_average;          ///< the machine's load at the start and at the end
  std::vector<std::string> figures;  ///< relative PNG paths
  std::vector<std::string> notes;
};

/// The one report.md of both sets, side by side.
std::string format_study_report(const StudySet& as_stated, const StudySet& calibrated,
                                const CalibrationOutcome& calibration, const PaperValues& paper,
                                const ReproduceContext& context);

}  // namespace arenite::report
