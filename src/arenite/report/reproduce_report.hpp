// report/reproduce_report.hpp — the markdown report of `arenite reproduce`: each run
// against the paper's values (Antony et al.: UCS ≈ 125 MPa, E = 18.6 GPa, failure plane
// ≈ 45°) with the relative error, the triaxial peaks against σ3, and the figure list.
//
// Promise: format_reproduce_report is a pure function of its inputs (plain values): a
// table row per run with the measured value, the paper's value where the paper gives one,
// and the error (measured/paper − 1, or the difference in degrees for angles); missing
// values print as "n/a". Nothing is adjusted: the numbers are the runs' summaries.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace arenite::report {

struct ReproduceRun {
  std::string name;            ///< e.g. "ucs_K2.5"
  std::string kind;            ///< "ucs" or "triaxial"
  double stiffness_ratio = 0;  ///< K
  double confining_pressure_mpa = 0;
  std::optional<double> peak_axial_stress_mpa, peak_deviator_stress_mpa, youngs_modulus_gpa,
      poisson_ratio, axial_strain_at_peak, failure_plane_angle_deg, dilation_onset_stress_mpa;
  long cracks_tensile = 0, cracks_shear = 0;
  double wall_s = 0;
  double cpu_s = 0;    ///< the run's process CPU time (performance.cpu_s)
  std::string status;  ///< "ok" or the failure
  /// false when the run stopped while still hardening (results.peak_reached): its "peak"
  /// values are the last recorded ones, a lower bound: no finding uses them as a strength
  /// (the rise with σ3 uses them as lower bounds, check_paper_findings)
  bool peak_reached = true;
  std::string stop_reason;
};

struct PaperValues {
  double ucs_mpa = 125.0;
  double youngs_modulus_gpa = 18.6;
  double failure_plane_angle_deg = 45.0;
};

struct ReproduceContext {
  std::string specimen_description;  ///< grains, porosity, coordination number, source
  bool quick = false;
  double total_wall_s = 0;
  double total_cpu_s = 0;            ///< reproduce's own process and all its runs
  std::string load_average;          ///< the machine's load at the start and at the end
  std::vector<std::string> figures;  ///< relative PNG paths
  std::vector<std::string> notes;
  std::vector<std::string> mohr_coulomb;  ///< one line per K
  /// The Brazilian disc runs: one line per K (tensile strength, UCS / tensile strength)
  std::vector<std::string> tensile;
  std::vector<std::string> checks;  ///< the paper's findings, each with yes/no and the numbers
};

/// The paper's qualitative findings checked on the runs (named ucs_K<k>,
/// triaxial_<σ3>MPa_K<k>): UCS, E and failure plane of K = 2.5 within the bands,
/// K = 2.5 closer to the paper's UCS than K = 1, dilation before the UCS peak, and the
/// triaxial peak deviator rising with σ3 for each K. One line per finding, each with a
/// bold yes/no and the numbers; runs that failed or have no peak are not used as strengths
/// (for the rise with σ3 a run without a peak is a lower bound: a step onto it holds when
/// the bound exceeds the exact peak before it, otherwise it is "undecided"), and a finding
/// that cannot be checked says why.
std::vector<std::string> check_paper_findings(const std::vector<ReproduceRun>& runs,
                                              const PaperValues& paper);

std::string format_reproduce_report(const std::vector<ReproduceRun>& runs, const PaperValues& paper,
                                    const ReproduceContext& context);

}  // namespace arenite::report
