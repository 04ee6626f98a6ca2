// report/reproduce_report.cpp — see reproduce_report.hpp.
#include "arenite/report/reproduce_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>

namespace arenite::report {

SeedStat seed_stat(const std::vector<double>& v) {
  SeedStat s;
  s.n = v.size();
  if (v.empty()) return s;
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  if (v.size() > 1) {
    double ss = 0;
    for (const double x : v) ss += (x - s.mean) * (x - s.mean);
    s.sd = std::sqrt(ss / static_cast<double>(v.size() - 1));
  }
  return s;
}

const char* verdict_text(Verdict v) {
  switch (v) {
    case Verdict::yes:
      return "**yes**";
    case Verdict::no:
      return "**no**";
    case Verdict::undecided:
      return "undecided";
    case Verdict::fitted:
      return "fitted";
    case Verdict::not_checked:
      break;
  }
  return "not checked";
}

std::string Finding::text() const {
  return fmt::format("{} ({}{})", verdict_text(verdict), numbers,
                     one_seed && verdict != Verdict::not_checked && verdict != Verdict::fitted
                         ? "; one seed: scatter not measured"
                         : "");
}

namespace {

using Runs = std::vector<ReproduceRun>;
using Getter = std::function<std::optional<double>(const ReproduceRun&)>;

/// "m ± sd" (n ≥ 2), "m" (n = 1), "n/a" (n = 0)
std::string stat_text(const SeedStat& s, const char* f) {
  if (s.n == 0) return "n/a";
  if (s.n == 1) return fmt::format(fmt::runtime(f), s.mean);
  return fmt::format(fmt::runtime(f), s.mean) + " ± " + fmt::format(fmt::runtime(f), s.sd);
}

const Runs* runs_of(const StudySet& set, const std::string& name) {
  const auto it = set.runs.find(name);
  return it == set.runs.end() ? nullptr : &it->second;
}

/// The value on every seed that finished (and, with need_peak, reached its peak).
std::vector<double> values(const Runs* runs, const Getter& get, bool need_peak = true) {
  std::vector<double> v;
  if (!runs) return v;
  for (const auto& r : *runs)
    if (r.status == "ok" && (r.peak_reached || !need_peak))
      if (const auto x = get(r)) v.push_back(*x);
  return v;
}

/// Why a run gives no value: "ucs_K1 was not run", "ucs_K1 failed (...)", "... has no peak".
std::string why_missing(const StudySet& set, const std::string& name) {
  const Runs* runs = runs_of(set, name);
  if (!runs || runs->empty()) return name + " was not run";
  for (const auto& r : *runs) {
    if (r.status != "ok") return fmt::format("{} (seed {}) {}", name, r.seed, r.status);
    if (!r.peak_reached)
      return fmt::format("{} (seed {}) has no peak ({})", name, r.seed, r.stop_reason);
  }
  return name + " has no value";
}

/// The comparison rule: d against the scatter s.
Verdict compare(double d, double s) {
  if (d > s) return Verdict::yes;
  if (d < -s) return Verdict::no;
  return Verdict::undecided;
}

/// The band rule: [m − sd, m + sd] against [c − w, c + w].
Verdict band(const SeedStat& x, double c, double w) {
  const double lo = x.mean - x.sd, hi = x.mean + x.sd;
  if (lo >= c - w && hi <= c + w) return Verdict::yes;
  if (hi < c - w || lo > c + w) return Verdict::no;
  return Verdict::undecided;
}

std::string run_name(const char* kind, double k, double s3 = 0) {
  return std::string(kind) == "ucs" ? fmt::format("ucs_K{:g}", k)
                                    : fmt::format("triaxial_{:g}MPa_K{:g}", s3, k);
}

const Getter kPeak = [](const ReproduceRun& r) { return r.peak_axial_stress_mpa; };
const Getter kDeviator = [](const ReproduceRun& r) { return r.peak_deviator_stress_mpa; };
const Getter kModulus = [](const ReproduceRun& r) { return r.youngs_modulus_gpa; };
const Getter kPlane = [](const ReproduceRun& r) { return r.failure_plane_angle_deg; };

}  // namespace

std::vector<Finding> check_findings(const StudySet& set, const PaperValues& paper,
                                    bool calibrated) {
  std::vector<Finding> out;
  const double ucs = paper.ucs_mpa;
  const std::string u25 = run_name("ucs", 2.5), u1 = run_name("ucs", 1);
  // 1-2. UCS and E of K = 2.5 against the paper's bands (what the calibration fits)
  for (const bool modulus : {false, true}) {
    Finding f;
    const double target = modulus ? paper.youngs_modulus_gpa : ucs;
    const double w = modulus ? paper.youngs_modulus_band : paper.ucs_band;
    f.what = modulus ? fmt::format("E (K = 2.5) within {:g} GPa ± {:g} %", target, 100 * w)
                     : fmt::format("UCS (K = 2.5) within {:g} MPa ± {:g} %", target, 100 * w);
    const auto v = values(runs_of(set, u25), modulus ? kModulus : kPeak);
    const auto s = seed_stat(v);
    f.one_seed = s.n == 1;
    if (s.n == 0) {
      f.numbers = why_missing(set, u25);
    } else {
      f.verdict = calibrated ? Verdict::fitted : band(s, target, w * target);
      const char* unit = modulus ? "GPa" : "MPa";
      const char* vf = modulus ? "{:.2f}" : "{:.1f}";
      f.numbers =
          fmt::format("{} {} ({:+.1f} %)", stat_text(s, vf), unit, 100 * (s.mean / target - 1));
      if (calibrated) {
        const Runs* runs = runs_of(set, u25);
        const auto first = runs && !runs->empty() && runs->front().status == "ok"
                               ? (modulus ? kModulus : kPeak)(runs->front())
                               : std::nullopt;
        f.numbers = fmt::format(
            "the calibration's target: seed {} {} {}, fitted{}",
            set.seeds.empty() ? 0 : set.seeds[0],
            first ? fmt::format(fmt::runtime(vf), *first) : std::string("n/a"), unit,
            s.n > 1 ? fmt::format("; over the {} seeds {} {}, the other seeds predicted", s.n,
                                  stat_text(s, vf), unit)
                    : std::string());
      }
    }
    out.push_back(f);
  }
  // 3. K = 2.5 closer to the lab UCS than K = 1
  {
    Finding f;
    f.what = fmt::format("K = 2.5 closer to the lab UCS ({:g} MPa) than K = 1", ucs);
    const auto a = seed_stat(values(runs_of(set, u25), kPeak)),
               b = seed_stat(values(runs_of(set, u1), kPeak));
    if (a.n == 0 || b.n == 0) {
      f.numbers = why_missing(set, a.n == 0 ? u25 : u1);
    } else {
      const double e25 = std::abs(a.mean - ucs), e1 = std::abs(b.mean - ucs);
      f.one_seed = a.n == 1 || b.n == 1;
      f.verdict = compare(e1 - e25, a.sd + b.sd);
      f.numbers = fmt::format(
          "UCS {} MPa (K = 2.5) and {} MPa (K = 1): {:.1f} vs {:.1f} MPa away, difference "
          "{:.1f} against the scatter {:.1f} MPa",
          stat_text(a, "{:.1f}"), stat_text(b, "{:.1f}"), e25, e1, e1 - e25, a.sd + b.sd);
    }
    out.push_back(f);
  }
  // 4-5. the triaxial peak deviator rises with σ3, step by step
  for (const double k : {2.5, 1.0}) {
    Finding f;
    f.what =
        fmt::format("triaxial peak deviator rises with σ3 (5 < 10 < 15 < 20 MPa), K = {:g}", k);
    struct Q {
      SeedStat s;
      bool exact;
    };
    std::vector<Q> q;
    std::vector<std::string> missing;
    for (const double s3 : {5.0, 10.0, 15.0, 20.0}) {
      const auto name = run_name("triaxial", k, s3);
      const Runs* runs = runs_of(set, name);
      const auto v = values(runs, kDeviator, /*need_peak=*/false);
      bool exact = !v.empty();
      for (const auto& r : runs ? *runs : Runs{})
        if (r.status == "ok" && !r.peak_reached) exact = false;
      if (v.empty())
        missing.push_back(why_missing(set, name));
      else
        q.push_back({seed_stat(v), exact});
    }
    if (!missing.empty()) {
      std::string m;
      for (const auto& x : missing) m += (m.empty() ? "" : "; ") + x;
      f.numbers = m;
      out.push_back(f);
      continue;
    }
    bool falls = false, undecided = false;
    for (std::size_t i = 1; i < q.size(); ++i) {
      const double d = q[i].s.mean - q[i - 1].s.mean, s = q[i].s.sd + q[i - 1].s.sd;
      const Verdict v = compare(d, s);
      if (!q[i - 1].exact)
        undecided = true;  // the strength before is only a lower bound
      else if (v == Verdict::yes)
        continue;  // holds, whether q_i is exact or a lower bound
      else if (v == Verdict::no && q[i].exact)
        falls = true;
      else
        undecided = true;
    }
    std::string vals;
    bool any_bound = false;
    for (const auto& x : q) {
      vals += fmt::format("{}{}{}", vals.empty() ? "" : ", ", x.exact ? "" : "≥ ",
                          stat_text(x.s, "{:.1f}"));
      any_bound = any_bound || !x.exact;
      f.one_seed = f.one_seed || x.s.n == 1;
    }
    f.verdict = falls ? Verdict::no : undecided ? Verdict::undecided : Verdict::yes;
    f.numbers = fmt::format("{} MPa{}", vals,
                            any_bound ? "; ≥: no peak, the stress at the strain limit is a lower "
                                        "bound: a step from it is undecided"
                                      : "");
    out.push_back(f);
  }
  // 6. dilation before the peak (UCS, K = 2.5): each seed has it or not
  {
    Finding f;
    f.what = "dilation (volumetric strain reversal) before the peak, UCS K = 2.5";
    const Runs* runs = runs_of(set, u25);
    std::size_t n = 0, with = 0;
    std::vector<double> onset, ratio;
    for (const auto& r : runs ? *runs : Runs{}) {
      if (r.status != "ok" || !r.peak_reached) continue;
      ++n;
      if (r.dilation_onset_stress_mpa) {
        ++with;
        onset.push_back(*r.dilation_onset_stress_mpa);
        if (r.peak_axial_stress_mpa && *r.peak_axial_stress_mpa > 0)
          ratio.push_back(*r.dilation_onset_stress_mpa / *r.peak_axial_stress_mpa);
      }
    }
    if (n == 0) {
      f.numbers = why_missing(set, u25);
    } else {
      f.one_seed = n == 1;
      f.verdict = with == n ? Verdict::yes : with == 0 ? Verdict::no : Verdict::undecided;
      f.numbers = fmt::format("{} of {} seed(s) dilate before the peak{}", with, n,
                              onset.empty() ? std::string()
                                            : fmt::format("; onset {} MPa, {} of the peak",
                                                          stat_text(seed_stat(onset), "{:.1f}"),
                                                          stat_text(seed_stat(ratio), "{:.2f}")));
    }
    out.push_back(f);
  }
  // 7. the failure plane where the paper measured it: the triaxial at σ3 = 15 MPa, K = 2.5
  {
    Finding f;
    const auto name = run_name("triaxial", 2.5, paper.failure_plane_sigma3_mpa);
    f.what = fmt::format("failure plane within {:g}° ± {:g}° ({}, the paper's Fig. 11)",
                         paper.failure_plane_angle_deg, paper.failure_plane_band_deg, name);
    const auto s = seed_stat(values(runs_of(set, name), kPlane, /*need_peak=*/false));
    if (s.n == 0) {
      f.numbers = why_missing(set, name);
    } else {
      f.one_seed = s.n == 1;
      f.verdict = band(s, paper.failure_plane_angle_deg, paper.failure_plane_band_deg);
      f.numbers = fmt::format("crack-plane fit {}°", stat_text(s, "{:.1f}"));
      const auto loc = seed_stat(values(
          runs_of(set, name),
          [](const ReproduceRun& r) { return r.failure_plane_localisation_angle_deg; }, false));
      if (loc.n)
        f.numbers +=
            fmt::format("; strain localisation {}° (shown, not scored)", stat_text(loc, "{:.1f}"));
    }
    out.push_back(f);
  }
  return out;
}

namespace {

/// "m ± sd" of a quantity of one run over the seeds (runs that finished; peak values need a
/// peak), "n/a" when none.
std::string cell(const StudySet& set, const std::string& name, const Getter& get, const char* f,
                 bool need_peak = true) {
  return stat_text(seed_stat(values(runs_of(set, name), get, need_peak)), f);
}

/// The failure modes of a run over the seeds ("seed 42: single shear, seed 43: —").
std::string modes(const StudySet& set, const std::string& name) {
  const Runs* runs = runs_of(set, name);
  if (!runs || runs->empty()) return "n/a";
  std::string s;
  for (const auto& r : *runs)
    s += fmt::format("{}{}{}", s.empty() ? "" : ", ",
                     runs->size() > 1 ? fmt::format("seed {}: ", r.seed) : std::string(),
                     r.status != "ok"         ? "failed"
                     : r.failure_mode.empty() ? "not classified"
                                              : r.failure_mode);
  return s;
}

std::string opt_text(const std::optional<double>& v, const char* f) {
  return v ? fmt::format(fmt::runtime(f), *v) : "n/a";
}

std::string status_text(const ReproduceRun& r) {
  if (r.status != "ok" || r.peak_reached) return r.status;
  return fmt::format("**no peak** ({}): the peak columns are a lower bound", r.stop_reason);
}

std::string mc_cell(const StudySet& set, double k) {
  const auto it = set.mohr_coulomb.find(k);
  if (it == set.mohr_coulomb.end() || it->second.empty()) return "n/a";
  std::vector<double> sc, phi, c, r2;
  std::string notes;
  for (const auto& m : it->second) {
    if (m.valid) {
      sc.push_back(m.uniaxial_strength_mpa);
      phi.push_back(m.friction_angle_deg);
      c.push_back(m.cohesion_mpa);
      r2.push_back(m.r_squared);
    }
    if (!m.note.empty()) notes += fmt::format("; seed {}: {}", m.seed, m.note);
  }
  if (sc.empty()) return "no fit" + notes;
  return fmt::format("σc {} MPa, φ {}°, c {} MPa, R² {}{}", stat_text(seed_stat(sc), "{:.1f}"),
                     stat_text(seed_stat(phi), "{:.1f}"), stat_text(seed_stat(c), "{:.1f}"),
                     stat_text(seed_stat(r2), "{:.3f}"), notes);
}

void run_table(std::string& o, const StudySet& set, const PaperValues& paper) {
  o += "| run | seed | K | σ3 (MPa) | peak σ1 (MPa) | peak q (MPa) | E (GPa) | ν | ε_a at peak | "
       "failure plane (°) | localisation plane (°) | failure mode | dilation onset (MPa) | "
       "σt (MPa) | cracks T/S | wall / CPU (s) | status |\n"
       "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  (void)paper;
  for (const char* kind : {"ucs", "triaxial", "brazilian"})
    for (const auto& [name, runs] : set.runs)
      for (const auto& r : runs) {
        if (r.kind != kind) continue;
        o += fmt::format(
            "| {} | {} | {:g} | {:g} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {}/{} | "
            "{:.0f} / {:.0f} | {} |\n",
            r.dir.empty() ? r.name : r.dir, r.seed, r.stiffness_ratio, r.confining_pressure_mpa,
            opt_text(r.peak_axial_stress_mpa, "{:.1f}"),
            opt_text(r.peak_deviator_stress_mpa, "{:.1f}"),
            opt_text(r.youngs_modulus_gpa, "{:.2f}"), opt_text(r.poisson_ratio, "{:.3f}"),
            opt_text(r.axial_strain_at_peak, "{:.4f}"),
            opt_text(r.failure_plane_angle_deg, "{:.1f}"),
            opt_text(r.failure_plane_localisation_angle_deg, "{:.1f}"),
            r.failure_mode.empty() ? "—" : r.failure_mode,
            opt_text(r.dilation_onset_stress_mpa, "{:.1f}"),
            opt_text(r.tensile_strength_mpa, "{:.2f}"), r.cracks_tensile, r.cracks_shear, r.wall_s,
            r.cpu_s, status_text(r));
      }
}

}  // namespace

std::string format_study_report(const StudySet& a, const StudySet& c, const CalibrationOutcome& cal,
                                const PaperValues& paper, const ReproduceContext& x) {
  std::string o;
  o += "# arenite reproduce — Antony, Olugbenga & Ozerkan, *Sensing, Measuring and Modelling the "
       "Mechanical Properties of Sandstone*\n\n";
  const std::size_t nseeds = std::max(a.seeds.size(), c.seeds.size());
  std::string seeds;
  for (const long s : c.seeds.empty() ? a.seeds : c.seeds)
    seeds += fmt::format("{}{}", seeds.empty() ? "" : ", ", s);
  o += fmt::format(
      "Mode: {}. {} specimen seed(s) ({}): every quantity is the mean ± SD over the seeds{}. "
      "Total wall time {:.0f} s, CPU time {:.0f} s{}.\n\n",
      x.quick ? "--quick (coarse specimen)" : "full", nseeds, seeds,
      nseeds == 1 ? " (one seed: the value alone, scatter not measured)" : "", x.total_wall_s,
      x.total_cpu_s,
      x.load_average.empty() ? std::string() : fmt::format(" (load average {})", x.load_average));
  for (const auto& s : x.specimens) o += "- specimen: " + s + "\n";
  if (!x.specimens.empty()) o += "\n";
  o += fmt::format(
      "Paper's values (UCS test, Fig. 9, Table 1; Fig. 11): UCS ≈ {:g} MPa, E = {:g} GPa, "
      "failure plane ≈ {:g}° (the triaxial at σ3 = {:g} MPa).\n\n",
      paper.ucs_mpa, paper.youngs_modulus_gpa, paper.failure_plane_angle_deg,
      paper.failure_plane_sigma3_mpa);
  o += "## The two sets\n\n";
  o += "- **as stated** (`as_stated/`): Table 1 exactly as the paper gives it; nothing "
       "fitted.\n";
  o += fmt::format(
      "- **calibrated** (`calibrated/`): the modulus scale and the bond strength scale — "
      "nothing else — fitted by `arenite calibrate` (`calibrated/calibration.json`) on the "
      "K = 2.5 UCS test of seed {} to UCS {:g} MPa and E {:g} GPa (± {:g} %, at most {} "
      "simulations): **{}** after **{}** simulation(s), modulus scale **{}**, strength scale "
      "**{}**; its best simulation gave UCS {} MPa ({}) and E {} GPa ({}){}. Every other "
      "number of the calibrated set is a **prediction** with those two scales unchanged: "
      "the K = 1 runs, every triaxial, the Brazilian disc, ν, the dilation, the failure "
      "planes, and the other seeds.\n\n",
      c.seeds.empty() ? 0 : c.seeds.front(), paper.ucs_mpa, paper.youngs_modulus_gpa,
      100 * cal.tolerance, cal.max_simulations, cal.status, cal.simulations,
      opt_text(cal.modulus_scale, "{:.4f}"), opt_text(cal.strength_scale, "{:.4f}"),
      opt_text(cal.ucs_mpa, "{:.1f}"),
      cal.ucs_mpa ? fmt::format("{:+.1f} %", 100 * (*cal.ucs_mpa / paper.ucs_mpa - 1)) : "n/a",
      opt_text(cal.youngs_modulus_gpa, "{:.2f}"),
      cal.youngs_modulus_gpa
          ? fmt::format("{:+.1f} %", 100 * (*cal.youngs_modulus_gpa / paper.youngs_modulus_gpa - 1))
          : "n/a",
      cal.message.empty() ? std::string() : " — " + cal.message);

  const auto fa = check_findings(a, paper, false), fc = check_findings(c, paper, true);
  o += "## The paper's findings\n\nChecked on the calibrated set (its predictions); the as-stated "
       "set for comparison. Rule: a comparison is **yes** when the difference of the means "
       "exceeds the sum of the two standard deviations over the seeds, **no** when it is "
       "beyond that the other way, otherwise undecided; a band (45° ± 15°) is yes when mean ± "
       "SD lies inside it, no when wholly outside; a property of each seed (dilation) is yes "
       "when every seed has it, no when none; with one seed the values alone decide and the "
       "verdict says so.\n\n| finding | calibrated (predicted) | as stated |\n|---|---|---|\n";
  for (std::size_t i = 0; i < fc.size() && i < fa.size(); ++i)
    o += fmt::format("| {} | {} | {} |\n", fc[i].what, fc[i].text(), fa[i].text());
  o += fmt::format(
      "\nUCS failure mode (classified, not scored against {:g}°): calibrated ucs_K2.5 {}, "
      "ucs_K1 {}; as stated ucs_K2.5 {}, ucs_K1 {}.\n",
      paper.failure_plane_angle_deg, modes(c, "ucs_K2.5"), modes(c, "ucs_K1"), modes(a, "ucs_K2.5"),
      modes(a, "ucs_K1"));

  // side by side, mean ± SD over the seeds
  o += "\n## UCS (Fig. 9), both sets\n\n| quantity | run | calibrated | role | as stated | "
       "paper |\n|---|---|---|---|---|---|\n";
  struct Row {
    const char* what;
    Getter get;
    const char* f;
    bool need_peak;
  };
  const std::vector<Row> ucs_rows = {
      {"UCS (MPa)", kPeak, "{:.1f}", true},
      {"E (GPa)", kModulus, "{:.2f}", true},
      {"ν", [](const ReproduceRun& r) { return r.poisson_ratio; }, "{:.3f}", true},
      {"ε_a at peak", [](const ReproduceRun& r) { return r.axial_strain_at_peak; }, "{:.4f}", true},
      {"dilation onset (MPa)", [](const ReproduceRun& r) { return r.dilation_onset_stress_mpa; },
       "{:.1f}", true},
      {"failure plane, crack fit (°)", kPlane, "{:.1f}", false},
      {"failure plane, localisation (°)",
       [](const ReproduceRun& r) { return r.failure_plane_localisation_angle_deg; }, "{:.1f}",
       false},
  };
  for (const double k : {2.5, 1.0}) {
    const auto name = run_name("ucs", k);
    for (const auto& row : ucs_rows) {
      const bool fitted =
          k == 2.5 && (std::string(row.what) == "UCS (MPa)" || std::string(row.what) == "E (GPa)");
      const std::string paper_value =
          k != 2.5                               ? ""
          : std::string(row.what) == "UCS (MPa)" ? fmt::format("{:g}", paper.ucs_mpa)
          : std::string(row.what) == "E (GPa)"   ? fmt::format("{:g}", paper.youngs_modulus_gpa)
                                                 : "";
      o += fmt::format("| {} | {} | {} | {} | {} | {} |\n", row.what, name,
                       cell(c, name, row.get, row.f, row.need_peak),
                       fitted ? fmt::format("fitted (seed {}){}", c.seeds.empty() ? 0 : c.seeds[0],
                                            c.seeds.size() > 1 ? ", other seeds predicted" : "")
                              : "predicted",
                       cell(a, name, row.get, row.f, row.need_peak), paper_value);
    }
    o += fmt::format("| failure mode | {} | {} | not scored | {} | |\n", name, modes(c, name),
                     modes(a, name));
  }
  o += "\n## Triaxial (Fig. 10), both sets\n\nThe paper plots the deviator curves but gives no "
       "peak values in its text. Calibrated: every value predicted.\n\n| run | peak q, calibrated "
       "(MPa) | peak q, as stated (MPa) | failure plane crack fit / localisation, calibrated (°) | "
       "the same, as stated (°) |\n|---|---|---|---|---|\n";
  const Getter loc = [](const ReproduceRun& r) { return r.failure_plane_localisation_angle_deg; };
  for (const double k : {2.5, 1.0})
    for (const double s3 : {5.0, 10.0, 15.0, 20.0}) {
      const auto name = run_name("triaxial", k, s3);
      auto q = [&](const StudySet& s) {
        const Runs* runs = runs_of(s, name);
        bool bound = false;
        for (const auto& r : runs ? *runs : Runs{})
          if (r.status == "ok" && !r.peak_reached) bound = true;
        return (bound ? "≥ " : "") + cell(s, name, kDeviator, "{:.1f}", false);
      };
      o += fmt::format("| {} | {} | {} | {} / {} | {} / {} |\n", name, q(c), q(a),
                       cell(c, name, kPlane, "{:.1f}", false), cell(c, name, loc, "{:.1f}", false),
                       cell(a, name, kPlane, "{:.1f}", false), cell(a, name, loc, "{:.1f}", false));
    }
  o += "\n## Mohr–Coulomb envelope of the peaks (UCS and triaxial, fitted per seed)\n\n| K | "
       "calibrated (predicted) | as stated |\n|---|---|---|\n";
  for (const double k : {2.5, 1.0})
    o += fmt::format("| {:g} | {} | {} |\n", k, mc_cell(c, k), mc_cell(a, k));
  {
    bool any = false;
    for (const auto* s : {&a, &c})
      for (const auto& [name, runs] : s->runs)
        for (const auto& r : runs) any = any || r.kind == "brazilian";
    if (any) {
      o += "\n## Tensile strength (Brazilian disc, ISRM 1978)\n\nSandstones have UCS / tensile "
           "strength 8–20; plain parallel-bond models give about 4–7 (Potyondy & Cundall "
           "2004). Calibrated: predicted.\n\n| K | σt calibrated (MPa) | UCS / σt calibrated | "
           "σt as stated (MPa) | UCS / σt as stated |\n|---|---|---|---|---|\n";
      const Getter st = [](const ReproduceRun& r) { return r.tensile_strength_mpa; };
      for (const double k : {2.5, 1.0}) {
        const auto name = fmt::format("brazilian_K{:g}", k);
        auto ratio = [&](const StudySet& s) {
          const auto t = seed_stat(values(runs_of(s, name), st, false));
          const auto u = seed_stat(values(runs_of(s, run_name("ucs", k)), kPeak));
          return t.n && u.n && t.mean > 0 ? fmt::format("{:.2f}", u.mean / t.mean)
                                          : std::string("n/a");
        };
        o += fmt::format("| {:g} | {} | {} | {} | {} |\n", k, cell(c, name, st, "{:.2f}", false),
                         ratio(c), cell(a, name, st, "{:.2f}", false), ratio(a));
      }
    }
  }
  o += "\n## Every run: calibrated\n\n";
  run_table(o, c, paper);
  o += "\n## Every run: as stated\n\n";
  run_table(o, a, paper);
  if (!x.figures.empty()) {
    o += "\n## Figures\n\n";
    for (const auto& f : x.figures) o += fmt::format("![{}]({})\n\n", f, f);
  }
  if (!x.notes.empty()) {
    o += "## Notes\n\n";
    for (const auto& n : x.notes) o += "- " + n + "\n";
  }
  return o;
}

}  // namespace arenite::report
