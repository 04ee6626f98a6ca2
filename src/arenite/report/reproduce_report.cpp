// report/reproduce_report.cpp — see reproduce_report.hpp.
#include "arenite/report/reproduce_report.hpp"

#include <fmt/format.h>

namespace arenite::report {
namespace {
std::string val(const std::optional<double>& v, const char* f) {
  return v ? fmt::format(fmt::runtime(f), *v) : "n/a";
}
std::string rel(const std::optional<double>& v, double paper) {
  return v ? fmt::format("{:+.1f} %", 100.0 * (*v / paper - 1.0)) : "n/a";
}
std::string diff(const std::optional<double>& v, double paper) {
  return v ? fmt::format("{:+.1f}°", *v - paper) : "n/a";
}
}  // namespace

std::string format_reproduce_report(const std::vector<ReproduceRun>& runs, const PaperValues& paper,
                                    const ReproduceContext& c) {
  std::string o;
  o += "# arenite reproduce — Antony, Olugbenga & Ozerkan, *Sensing, Measuring and Modelling the "
       "Mechanical "
       "Properties of Sandstone*\n\n";
  o += fmt::format("Mode: {}. Specimen: {}. Total wall time {:.0f} s.\n\n",
                   c.quick ? "--quick (coarse specimen)" : "full", c.specimen_description,
                   c.total_wall_s);
  o += "Paper's values (UCS test, Fig. 9, Table 1): UCS ≈ " + fmt::format("{:g}", paper.ucs_mpa) +
       " MPa, E = " + fmt::format("{:g}", paper.youngs_modulus_gpa) + " GPa, failure plane ≈ " +
       fmt::format("{:g}", paper.failure_plane_angle_deg) +
       "°. Errors are measured/paper − 1 (angles: difference).\n\n";
  if (!c.checks.empty()) {
    o += "## The paper's findings, checked on these runs\n\n";
    for (const auto& l : c.checks) o += "- " + l + "\n";
    o += "\n";
  }
  o += "## UCS against the paper\n\n| run | K | UCS (MPa) | error | E (GPa) | error | ν | ε_a at "
       "peak | failure plane (°) | "
       "error | dilation onset (MPa) | cracks T/S | wall (s) | status "
       "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : runs) {
    if (r.kind != "ucs") continue;
    o += fmt::format(
        "| {} | {:g} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {}/{} | {:.0f} | {} |\n",
        r.name, r.stiffness_ratio, val(r.peak_axial_stress_mpa, "{:.1f}"),
        rel(r.peak_axial_stress_mpa, paper.ucs_mpa), val(r.youngs_modulus_gpa, "{:.2f}"),
        rel(r.youngs_modulus_gpa, paper.youngs_modulus_gpa), val(r.poisson_ratio, "{:.3f}"),
        val(r.axial_strain_at_peak, "{:.4f}"), val(r.failure_plane_angle_deg, "{:.1f}"),
        diff(r.failure_plane_angle_deg, paper.failure_plane_angle_deg),
        val(r.dilation_onset_stress_mpa, "{:.1f}"), r.cracks_tensile, r.cracks_shear, r.wall_s,
        r.status);
  }
  o += "\n## Triaxial (Fig. 10)\n\nThe paper plots the deviator curves but gives no peak values in "
       "its text; the "
       "table lists what was measured.\n\n| run | K | σ3 (MPa) | peak q (MPa) | peak σ1 (MPa) | E "
       "(GPa) | ε_a at peak | "
       "failure plane (°) | error | cracks T/S | wall (s) | status "
       "|\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : runs) {
    if (r.kind != "triaxial") continue;
    o += fmt::format(
        "| {} | {:g} | {:g} | {} | {} | {} | {} | {} | {} | {}/{} | {:.0f} | {} |\n", r.name,
        r.stiffness_ratio, r.confining_pressure_mpa, val(r.peak_deviator_stress_mpa, "{:.1f}"),
        val(r.peak_axial_stress_mpa, "{:.1f}"), val(r.youngs_modulus_gpa, "{:.2f}"),
        val(r.axial_strain_at_peak, "{:.4f}"), val(r.failure_plane_angle_deg, "{:.1f}"),
        diff(r.failure_plane_angle_deg, paper.failure_plane_angle_deg), r.cracks_tensile,
        r.cracks_shear, r.wall_s, r.status);
  }
  if (!c.mohr_coulomb.empty()) {
    o += "\n## Mohr–Coulomb envelope of the simulated peaks\n\n";
    for (const auto& l : c.mohr_coulomb) o += "- " + l + "\n";
  }
  if (!c.figures.empty()) {
    o += "\n## Figures\n\n";
    for (const auto& f : c.figures) o += fmt::format("![{}]({})\n\n", f, f);
  }
  if (!c.notes.empty()) {
    o += "## Notes\n\n";
    for (const auto& n : c.notes) o += "- " + n + "\n";
  }
  return o;
}

}  // namespace arenite::report
