// report/reproduce_report.cpp — see reproduce_report.hpp.
#include "arenite/report/reproduce_report.hpp"

#include <fmt/format.h>

#include <cmath>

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
std::string status_text(const ReproduceRun& r) {
  if (r.status != "ok" || r.peak_reached) return r.status;
  return fmt::format("**no peak** ({}): the peak columns are a lower bound", r.stop_reason);
}
const char* verdict(bool ok) {
  return ok ? "**yes**" : "**no**";
}
}  // namespace

std::vector<std::string> check_paper_findings(const std::vector<ReproduceRun>& rows,
                                              const PaperValues& paper) {
  std::vector<std::string> out;
  const double ucs = paper.ucs_mpa, e = paper.youngs_modulus_gpa,
               plane = paper.failure_plane_angle_deg;
  // a run whose findings can be checked: it finished and (unless `need_peak` is false, for
  // a lower bound) its curve has a peak
  auto find = [&](const std::string& name, bool need_peak = true) -> const ReproduceRun* {
    for (const auto& r : rows)
      if (r.name == name && r.status == "ok" && (r.peak_reached || !need_peak)) return &r;
    return nullptr;
  };
  auto why_missing = [&](const std::string& name) -> std::string {
    for (const auto& r : rows)
      if (r.name == name)
        return r.status != "ok" ? fmt::format("{} {}", name, r.status)
                                : fmt::format("{} has no peak ({})", name, r.stop_reason);
    return name + " was not run";
  };
  const auto* k25 = find("ucs_K2.5");
  const auto* k1 = find("ucs_K1");
  if (k25 && k1 && k25->peak_axial_stress_mpa && k1->peak_axial_stress_mpa) {
    const double e25 = std::abs(*k25->peak_axial_stress_mpa - ucs),
                 e1 = std::abs(*k1->peak_axial_stress_mpa - ucs);
    out.push_back(fmt::format(
        "K = 2.5 closer to the paper's UCS ({:g} MPa) than K = 1: {} ({:.1f} vs {:.1f} MPa away)",
        ucs, verdict(e25 < e1), e25, e1));
  } else {
    out.push_back(fmt::format("K = 2.5 closer to the paper's UCS than K = 1: not checked ({})",
                              !k25 ? why_missing("ucs_K2.5") : why_missing("ucs_K1")));
  }
  if (!k25) {
    out.push_back(fmt::format("UCS, E, failure plane and dilation (K = 2.5): not checked ({})",
                              why_missing("ucs_K2.5")));
  } else {
    if (k25->peak_axial_stress_mpa)
      out.push_back(
          fmt::format("UCS (K = 2.5) within {:g} MPa ± 20 %: {} ({:.1f} MPa, {:+.1f} %)", ucs,
                      verdict(std::abs(*k25->peak_axial_stress_mpa / ucs - 1) <= 0.2),
                      *k25->peak_axial_stress_mpa, 100 * (*k25->peak_axial_stress_mpa / ucs - 1)));
    if (k25->youngs_modulus_gpa)
      out.push_back(fmt::format("E (K = 2.5) within {:g} GPa ± 25 %: {} ({:.2f} GPa, {:+.1f} %)", e,
                                verdict(std::abs(*k25->youngs_modulus_gpa / e - 1) <= 0.25),
                                *k25->youngs_modulus_gpa,
                                100 * (*k25->youngs_modulus_gpa / e - 1)));
    if (k25->failure_plane_angle_deg)
      out.push_back(fmt::format("failure plane (K = 2.5) within {:g}° ± 15°: {} ({:.1f}°)", plane,
                                verdict(std::abs(*k25->failure_plane_angle_deg - plane) <= 15.0),
                                *k25->failure_plane_angle_deg));
    out.push_back(fmt::format(
        "dilation (volumetric strain reversal) before the peak in the UCS test (K = 2.5): {}{}",
        verdict(k25->dilation_onset_stress_mpa.has_value()),
        k25->dilation_onset_stress_mpa
            ? fmt::format(" (onset at {:.1f} MPa)", *k25->dilation_onset_stress_mpa)
            : std::string()));
  }
  // The rise with σ3, step by step. A run without a peak gives a lower bound of its
  // strength: a step i-1 → i holds if q_i (exact or a lower bound) exceeds an exact q_{i-1};
  // it cannot be decided when q_{i-1} is itself only a lower bound.
  for (const double k : {2.5, 1.0}) {
    struct Q {
      double value;
      bool exact;
    };
    std::vector<Q> q;
    std::vector<std::string> missing;
    for (const double s3 : {5.0, 10.0, 15.0, 20.0}) {
      const auto name = fmt::format("triaxial_{:g}MPa_K{:g}", s3, k);
      const auto* r = find(name, /*need_peak=*/false);
      if (r && r->peak_deviator_stress_mpa)
        q.push_back({*r->peak_deviator_stress_mpa, r->peak_reached});
      else
        missing.push_back(why_missing(name));
    }
    const std::string what =
        fmt::format("triaxial peak deviator rises with σ3 (5 < 10 < 15 < 20 MPa), K = {:g}", k);
    if (!missing.empty()) {
      std::string m;
      for (const auto& x : missing) m += (m.empty() ? "" : "; ") + x;
      out.push_back(fmt::format("{}: not checked ({})", what, m));
      continue;
    }
    bool falls = false, undecided = false;
    for (std::size_t i = 1; i < q.size(); ++i) {
      if (!q[i - 1].exact)
        undecided = true;  // the strength before is only a lower bound
      else if (q[i].value > q[i - 1].value)
        continue;  // holds, whether q_i is exact or a lower bound
      else if (q[i].exact)
        falls = true;
      else
        undecided = true;  // a lower bound at or below q_{i-1} decides nothing
    }
    std::string values;
    bool any_bound = false;
    for (const auto& x : q) {
      values += fmt::format("{}{}{:.1f}", values.empty() ? "" : ", ", x.exact ? "" : "≥ ", x.value);
      any_bound = any_bound || !x.exact;
    }
    const std::string bounds =
        any_bound ? "; ≥: no peak, the stress at the strain limit is a lower bound" : "";
    if (undecided && !falls)
      out.push_back(fmt::format(
          "{}: undecided ({} MPa{}: a step after a run without a peak cannot be decided)", what,
          values, bounds));
    else
      out.push_back(fmt::format("{}: {} ({} MPa{})", what, verdict(!falls), values, bounds));
  }
  return out;
}

std::string format_reproduce_report(const std::vector<ReproduceRun>& runs, const PaperValues& paper,
                                    const ReproduceContext& c) {
  std::string o;
  o += "# arenite reproduce — Antony, Olugbenga & Ozerkan, *Sensing, Measuring and Modelling the "
       "Mechanical "
       "Properties of Sandstone*\n\n";
  o += fmt::format(
      "Mode: {}. Specimen: {}. Total wall time {:.0f} s, CPU time {:.0f} s{}.\n\n",
      c.quick ? "--quick (coarse specimen)" : "full", c.specimen_description, c.total_wall_s,
      c.total_cpu_s,
      c.load_average.empty() ? std::string() : fmt::format(" (load average {})", c.load_average));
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
       "error | dilation onset (MPa) | cracks T/S | wall / CPU (s) | status "
       "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : runs) {
    if (r.kind != "ucs") continue;
    o += fmt::format(
        "| {} | {:g} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {}/{} | {:.0f} / {:.0f} | {} "
        "|\n",
        r.name, r.stiffness_ratio, val(r.peak_axial_stress_mpa, "{:.1f}"),
        rel(r.peak_axial_stress_mpa, paper.ucs_mpa), val(r.youngs_modulus_gpa, "{:.2f}"),
        rel(r.youngs_modulus_gpa, paper.youngs_modulus_gpa), val(r.poisson_ratio, "{:.3f}"),
        val(r.axial_strain_at_peak, "{:.4f}"), val(r.failure_plane_angle_deg, "{:.1f}"),
        diff(r.failure_plane_angle_deg, paper.failure_plane_angle_deg),
        val(r.dilation_onset_stress_mpa, "{:.1f}"), r.cracks_tensile, r.cracks_shear, r.wall_s,
        r.cpu_s, status_text(r));
  }
  o += "\n## Triaxial (Fig. 10)\n\nThe paper plots the deviator curves but gives no peak values in "
       "its text; the "
       "table lists what was measured.\n\n| run | K | σ3 (MPa) | peak q (MPa) | peak σ1 (MPa) | E "
       "(GPa) | ε_a at peak | "
       "failure plane (°) | error | cracks T/S | wall / CPU (s) | status "
       "|\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : runs) {
    if (r.kind != "triaxial") continue;
    o += fmt::format(
        "| {} | {:g} | {:g} | {} | {} | {} | {} | {} | {} | {}/{} | {:.0f} / {:.0f} | {} |\n",
        r.name, r.stiffness_ratio, r.confining_pressure_mpa,
        val(r.peak_deviator_stress_mpa, "{:.1f}"), val(r.peak_axial_stress_mpa, "{:.1f}"),
        val(r.youngs_modulus_gpa, "{:.2f}"), val(r.axial_strain_at_peak, "{:.4f}"),
        val(r.failure_plane_angle_deg, "{:.1f}"),
        diff(r.failure_plane_angle_deg, paper.failure_plane_angle_deg), r.cracks_tensile,
        r.cracks_shear, r.wall_s, r.cpu_s, status_text(r));
  }
  if (!c.tensile.empty()) {
    o += "\n## Tensile strength (Brazilian disc, ISRM 1978)\n\nSandstones have UCS / tensile "
         "strength 8–20; plain parallel-bond models give about 4–7 (Potyondy & Cundall "
         "2004).\n\n";
    for (const auto& l : c.tensile) o += "- " + l + "\n";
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
