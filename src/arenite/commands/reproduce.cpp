// commands/reproduce.cpp — `arenite reproduce [--quick] --out DIR [--jobs N]
// [--lab-curve CSV]`: the paper's study. Builds one specimen (saved to DIR/specimen) and
// runs on it, as separate `arenite run` processes (N at a time, default 2, one thread
// each): UCS and triaxial at σ3 = 5, 10, 15, 20 MPa, each with K = 2.5 (measured) and
// K = 1 (isotropic), and the Brazilian disc test with both K (a disc of the cylinder's
// diameter D and thickness D/2 at its grain size, built by each run: UCS / tensile strength
// in the report). Writes
// DIR/report.md (each run against the paper's values with the
// error), DIR/fig9a_ucs.png, DIR/fig9b_strains.png, DIR/fig10_<σ3>MPa.png and every run's
// own outputs under DIR/runs/<name>/. The specimen is the builder's random clumped packing
// of the paper's 38 x 90 mm cylinder (porosity 0.22, coordination 9; docs/specimen.md);
// --quick uses a coarse one (kQuickGrains), the default kFullGrains; --set sample.KEY=V
// passes builder keys, --specimen DIR reuses a saved specimen. Runs start longest first;
// a progress line every 30 s names each running run's state; the report gives wall and
// CPU time with the machine's load.
#include <fmt/format.h>
#include <omp.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "arenite/calibrate/simulation_runner.hpp"
#include "arenite/commands/commands.hpp"
#include "arenite/io/atomic_file.hpp"
#include "arenite/io/config.hpp"
#include "arenite/io/csv.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/io/output_dir.hpp"
#include "arenite/lab/mohr_coulomb.hpp"
#include "arenite/lab_tests/run_driver.hpp"
#include "arenite/report/gnuplot.hpp"
#include "arenite/report/lab_test_plots.hpp"
#include "arenite/report/reproduce_report.hpp"
#include "arenite/sample/geometry.hpp"
#include "arenite/sample/specimen.hpp"

namespace arenite::commands {
namespace fs = std::filesystem;
namespace {

/// Specimen resolutions (docs/lab-tests.md, "Specimen"): the coarse one for --quick (about
/// 9 grains across the 38 mm diameter, the fewest at which the builder still reaches the
/// whole-specimen porosity 0.22 with its defaults) and the default one.
constexpr std::size_t kQuickGrains = 1000;
constexpr std::size_t kFullGrains = 4000;

struct Job {
  std::string name, kind;
  double k = 2.5, sigma3 = 0.0;
  fs::path dir;
  int rc = -1;
  nlohmann::json summary;  ///< DIR/summary.json, null when the run wrote none
};

/// How often reproduce prints where its running runs are.
constexpr auto kProgressEvery = std::chrono::seconds(30);

/// The last progress line a run wrote to its log (`[ucs] strain 0.8 %  stress ...`), without
/// the label, or "starting" before the first one.
std::string last_progress_line(const fs::path& log) {
  std::ifstream in(log, std::ios::binary);
  if (!in) return "starting";
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::streamoff>(in.tellg());
  const std::streamoff tail = std::min<std::streamoff>(size, 4096);
  in.seekg(size - tail);
  std::string text(static_cast<std::size_t>(tail), '\0');
  in.read(text.data(), tail);
  std::string last;
  std::size_t begin = 0;
  while (begin < text.size()) {  // lines end in \n (a file) or \r (a terminal's rewrites)
    std::size_t end = text.find_first_of("\r\n", begin);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(begin, end - begin);
    if (line.size() > 2 && line[0] == '[') last = line;
    begin = end + 1;
  }
  if (last.empty()) return "starting";
  const auto close = last.find("] ");
  return close == std::string::npos ? last : last.substr(close + 2);
}

std::optional<double> opt(const nlohmann::json& j, const char* k) {
  if (!j.contains(k) || j[k].is_null()) return std::nullopt;
  return j[k].get<double>();
}

}  // namespace

CommandResult reproduce(const ReproduceRequest& o) {
  if (o.jobs < 1) throw InputError("reproduce: --jobs must be >= 1");
  io::check_output_dir(o.out, "--out");  // before any work
  if (!o.lab_curve.empty())
    io::read_numeric_csv(o.lab_curve, {"axial_stress_mpa", "axial_strain", "lateral_strain"}, 3);
  const auto t0 = std::chrono::steady_clock::now();
  double load_start = -1;  // the machine is shared: the report gives the load with the times
  if (getloadavg(&load_start, 1) != 1) load_start = -1;
  // one specimen for every run: the builder's, from the default material and the --set keys
  for (const auto& kv : o.overrides)
    if (kv.rfind("sample.", 0) != 0)
      throw InputError(fmt::format(
          "reproduce: --set {}: only sample.* keys (the specimen builder's) may be set here; "
          "the study fixes the material, the tests and their K",
          kv));
  const fs::path out = fs::absolute(o.out);
  const std::size_t grains = o.grains ? o.grains : (o.quick ? kQuickGrains : kFullGrains);
  std::vector<std::string> sets = {fmt::format("sample.grains={}", grains)};
  sets.insert(sets.end(), o.overrides.begin(), o.overrides.end());
  const auto built = lab_tests::parse_run_config_text(
      "[material]\n[sample]\npacking = \"random\"\n[test]\ntype = \"ucs\"\n",
      "reproduce's specimen", "reproduce.toml", fs::current_path(), sets);
  fs::create_directories(out / "runs");  // after every check: bad input leaves nothing behind
  if (o.specimen.empty()) omp_set_num_threads(std::max(1, o.jobs));
  const auto spec = o.specimen.empty()
                        ? lab_tests::build_random_specimen(built.builder, built.material)
                        : sample::load_specimen(o.specimen);
  sample::save_specimen(spec, out / "specimen");
  fmt::print("arenite reproduce: specimen {} grains, porosity {:.3f}, coordination {:.2f} -> {}\n",
             spec.stats.grains, spec.stats.porosity, spec.stats.coordination_number,
             (out / "specimen").string());
  std::vector<Job> jobs;
  for (const double k : {2.5, 1.0}) {
    jobs.push_back({fmt::format("ucs_K{:g}", k), "ucs", k, 0.0, {}, -1, {}});
    for (const double s3 : {5.0, 10.0, 15.0, 20.0})
      jobs.push_back({fmt::format("triaxial_{:g}MPa_K{:g}", s3, k), "triaxial", k, s3, {}, -1, {}});
  }
  // the Brazilian disc of the cylinder's diameter D, thickness D/2 (ISRM: t ≈ R; the paper's
  // 38 mm cylinder gives the 38 x 19 mm disc) at the cylinder's grain size: each run builds it
  // with the same builder keys and seed (the two K runs load the same disc)
  sample::BrazilianDiscDimensions disc;
  if (const auto* c = dynamic_cast<const sample::CylinderSpecimen*>(spec.geometry.get())) {
    disc.diameter_m = c->dimensions().diameter_m;
    disc.thickness_m = 0.5 * disc.diameter_m;
  }
  const double cylinder_volume = spec.geometry ? spec.geometry->volume_m3() : 0.0;
  const double disc_share =
      cylinder_volume > 0 ? sample::BrazilianDisc(disc).volume_m3() / cylinder_volume : 0.0;
  const std::size_t disc_grains =
      disc_share > 0
          ? std::max<std::size_t>(50, static_cast<std::size_t>(std::lround(
                                          static_cast<double>(spec.stats.grains) * disc_share)))
          : 200;
  for (const double k : {2.5, 1.0})
    jobs.push_back({fmt::format("brazilian_K{:g}", k), "brazilian", k, 0.0, {}, -1, {}});
  std::deque<std::size_t> queue;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    auto& j = jobs[i];
    j.dir = out / "runs" / j.name;
    fs::remove_all(j.dir);
    if (j.kind == "brazilian") {
      io::write_file_atomic(
          out / "runs" / (j.name + ".toml"),
          fmt::format("# generated by arenite reproduce\n[material]\nstiffness_ratio = {}\n"
                      "[sample]\ngeometry = \"brazilian\"\npacking = \"random\"\n"
                      "grains = {}\nseed = {}\ndiameter_mm = {}\nthickness_mm = {}\n[test]\n"
                      "type = \"brazilian\"\n[output]\nvtk = false\nprogress = \"on\"\n",
                      j.k, disc_grains, spec.stats.seed, disc.diameter_m * 1e3,
                      disc.thickness_m * 1e3));
      queue.push_back(i);
      continue;
    }
    const std::string cfg = fmt::format(
        "# generated by arenite reproduce\n[material]\nstiffness_ratio = {}\n[test]\ntype = "
        "\"{}\"\nconfining_pressure_mpa = {}\n"
        "post_peak_axial_strain = {}\nspecimen_dir = {}\n{}[output]\nvtk = {}\nprogress = "
        "\"on\"\n",
        j.k, j.kind, j.sigma3, j.kind == "ucs" ? 0.01 : 0.004,
        io::toml_quote((out / "specimen").string()),
        o.lab_curve.empty() || j.kind != "ucs"
            ? ""
            : fmt::format("lab_curve = {}\n", io::toml_quote(fs::absolute(o.lab_curve).string())),
        i == 0 ? "true" : "false");
    io::write_file_atomic(out / "runs" / (j.name + ".toml"), cfg);
    queue.push_back(i);
  }
  // longest first, so that no core idles at the end while one long run finishes: the
  // triaxial runs take more steps the higher σ3 (the K = 1 ones the most: a smaller time
  // step, and at 15-20 MPa they harden to the strain limit), the UCS runs the fewest
  // (docs/lab-tests.md, the --quick run's wall times)
  std::stable_sort(queue.begin(), queue.end(), [&](std::size_t a, std::size_t b) {
    const auto key = [&](const Job& j) { return std::pair{-j.sigma3, j.k}; };
    return key(jobs[a]) < key(jobs[b]);
  });
  // the one process pool (calibrate/simulation_runner): `arenite run CONFIG --out DIR
  // --threads 1`, one OpenMP thread per process, at most --jobs at once
  std::vector<calibrate::SimulationJob> pool_jobs;
  for (const std::size_t i : queue) {
    const auto& j = jobs[i];
    std::vector<std::string> sets;  // the disc: the study's builder keys but its own grains
    if (j.kind == "brazilian")
      for (const auto& kv : o.overrides)
        if (kv.rfind("sample.grains=", 0) != 0 && kv.rfind("sample.seed=", 0) != 0 &&
            kv.rfind("sample.geometry=", 0) != 0 && kv.rfind("sample.height_mm=", 0) != 0 &&
            kv.rfind("sample.diameter_mm=", 0) != 0 && kv.rfind("sample.thickness_mm=", 0) != 0)
          sets.push_back(kv);
    pool_jobs.push_back(
        {j.name, out / "runs" / (j.name + ".toml"), sets, j.dir, out / "runs" / (j.name + ".log")});
  }
  std::size_t done = 0;
  calibrate::PoolProgress progress;
  progress.every = kProgressEvery;
  progress.on_start = [&](std::size_t q) {
    fmt::print("  started {}\n", pool_jobs[q].label);
    std::fflush(stdout);
  };
  progress.on_wait = [&](const std::vector<std::size_t>& running) {
    std::string line = fmt::format(
        "  [{:.1f} min] {}/{} runs done;",
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 60.0, done,
        jobs.size());
    for (const std::size_t q : running)
      line +=
          fmt::format(" {}: {};", pool_jobs[q].label, last_progress_line(pool_jobs[q].log_file));
    line.pop_back();
    fmt::print("{}\n", line);
    std::fflush(stdout);
  };
  const auto outcomes = calibrate::run_simulations(
      o.executable.empty() ? calibrate::self_executable() : o.executable, pool_jobs, o.jobs,
      [&](std::size_t q, const calibrate::SimulationOutcome& r) {
        ++done;
        fmt::print("  finished {} (exit {}), {}/{} done\n", pool_jobs[q].label, r.exit_code, done,
                   jobs.size());
        std::fflush(stdout);
      },
      progress);
  for (std::size_t q = 0; q < queue.size(); ++q) {
    jobs[queue[q]].rc = outcomes[q].exit_code;
    jobs[queue[q]].summary = outcomes[q].summary;
  }
  // collect
  std::vector<report::ReproduceRun> rows;
  std::map<std::string, io::CsvTable> curves;
  std::map<double, double> tensile_mpa;  // K → Brazilian strength
  for (const auto& j : jobs) {
    if (j.kind == "brazilian") {
      if (j.rc == 0 && j.summary.is_object()) {
        const auto& res = j.summary["results"];
        if (const auto st = opt(res, "tensile_strength_mpa")) tensile_mpa[j.k] = *st;
      }
      continue;
    }
    report::ReproduceRun r;
    r.name = j.name;
    r.kind = j.kind;
    r.stiffness_ratio = j.k;
    r.confining_pressure_mpa = j.sigma3;
    r.status = j.rc == 0 ? "ok" : fmt::format("failed (exit {}, see runs/{}.log)", j.rc, j.name);
    if (j.rc == 0 && j.summary.is_object()) {
      const auto& s = j.summary;
      const auto& res = s["results"];
      r.peak_axial_stress_mpa = opt(res, "peak_axial_stress_mpa");
      r.peak_deviator_stress_mpa = opt(res, "peak_deviator_stress_mpa");
      r.youngs_modulus_gpa = opt(res, "youngs_modulus_gpa");
      r.poisson_ratio = opt(res, "poisson_ratio");
      r.axial_strain_at_peak = opt(res, "axial_strain_at_peak");
      r.failure_plane_angle_deg = opt(res, "failure_plane_angle_deg");
      r.dilation_onset_stress_mpa = opt(res, "volumetric_reversal_stress_mpa");
      r.cracks_tensile = res["cracks_tensile"].get<long>();
      r.cracks_shear = res["cracks_shear"].get<long>();
      r.wall_s = s["performance"]["wall_s"].get<double>();
      r.cpu_s = s["performance"].value("cpu_s", 0.0);
      r.peak_reached = res.value("peak_reached", true);
      r.stop_reason = res.value("stop_reason", std::string());
      curves.emplace(j.name, io::read_numeric_csv(j.dir / "curve.csv",
                                                  {"axial_strain", "axial_stress_mpa"}, 1));
    }
    rows.push_back(r);
  }
  report::ReproduceContext ctx;
  ctx.quick = o.quick;
  ctx.specimen_description = fmt::format(
      "{} grains ({} spheres: random clumped packing of the {}, docs/specimen.md), porosity "
      "{:.3f}, "
      "coordination number {:.2f}, {} bonds, grain radius ratio {:.2f}, mean grain diameter "
      "{:.2f} mm, seed {}",
      spec.stats.grains, spec.stats.spheres, spec.geometry ? spec.geometry->describe() : "specimen",
      spec.stats.porosity, spec.stats.coordination_number, spec.stats.bonds,
      spec.stats.radius_ratio, 2e3 * spec.stats.mean_grain_radius_m, spec.stats.seed);
  for (const auto& n : spec.stats.notes) ctx.notes.push_back("specimen: " + n);
  ctx.checks = report::check_paper_findings(rows, {});
  for (const auto& j : jobs) {
    if (j.kind != "brazilian") continue;
    if (!tensile_mpa.count(j.k)) {
      ctx.tensile.push_back(
          fmt::format("K = {:g}: {} failed (exit {}, see runs/{}.log)", j.k, j.name, j.rc, j.name));
      continue;
    }
    const auto& res = j.summary["results"];
    std::optional<double> ucs;
    for (const auto& r : rows)
      if (r.kind == "ucs" && r.stiffness_ratio == j.k && r.peak_reached)
        ucs = r.peak_axial_stress_mpa;
    ctx.tensile.push_back(fmt::format(
        "K = {:g}: tensile strength 2P/(πDt) {:.2f} MPa ({} grains, {}{}); UCS / tensile "
        "strength {}",
        j.k, tensile_mpa[j.k], j.summary["specimen"].value("grains", 0),
        res.value("central_diametral_crack", false) ? "central diametral crack"
                                                    : "not a central diametral crack",
        res.value("peak_reached", false) ? "" : ", no peak: a lower bound",
        ucs ? fmt::format("{:.2f}", *ucs / tensile_mpa[j.k]) : std::string("n/a")));
  }
  // Mohr–Coulomb per K
  for (const double k : {2.5, 1.0}) {
    std::vector<double> s3, s1;
    std::string left_out;  // runs without a peak: their σ1 is a lower bound, not a strength
    for (const auto& r : rows)
      if (r.stiffness_ratio == k && r.peak_axial_stress_mpa) {
        if (!r.peak_reached) {
          left_out +=
              fmt::format("{}{:g} MPa", left_out.empty() ? "" : ", ", r.confining_pressure_mpa);
          continue;
        }
        s3.push_back(r.confining_pressure_mpa * 1e6);
        s1.push_back(*r.peak_axial_stress_mpa * 1e6);
      }
    const std::string excluded =
        left_out.empty() ? std::string() : fmt::format("; left out, no peak: σ3 = {}", left_out);
    if (s3.size() >= 2) {
      const auto mc = lab::fit_mohr_coulomb(s3, s1);
      ctx.mohr_coulomb.push_back(
          mc.valid
              ? fmt::format(
                    "K = {:g}: sigma_c = {:.1f} MPa, slope q = {:.3f}, friction angle {:.1f}°, "
                    "cohesion {:.1f} MPa, R² = {:.3f} ({} points)",
                    k, mc.uniaxial_strength_pa * 1e-6, mc.slope, mc.friction_angle_deg,
                    mc.cohesion_pa * 1e-6, mc.r_squared, mc.n) +
                    excluded
              : fmt::format("K = {:g}: no Mohr–Coulomb friction angle: {}{}", k, mc.note,
                            excluded));
    } else if (!excluded.empty()) {
      ctx.mohr_coulomb.push_back(
          fmt::format("K = {:g}: fewer than two peaks to fit{}", k, excluded));
    }
  }
  // figures
  try {
    if (!report::gnuplot_available()) throw std::runtime_error("gnuplot with pngcairo not found");
    auto series = [&](const std::string& name, const char* ycol, const std::string& label,
                      const std::string& style) {
      report::CurveSeries s{label, {}, {}, style};
      auto it = curves.find(name);
      if (it == curves.end()) return s;
      for (double v : it->second.column("axial_strain")) s.x.push_back(100 * v);
      s.y = it->second.column(ycol);
      return s;
    };
    std::vector<report::CurveSeries> f9a = {
        series("ucs_K2.5", "axial_stress_mpa", "DEM K = 2.5", "lines lw 2"),
        series("ucs_K1", "axial_stress_mpa", "DEM K = 1", "lines lw 2")};
    if (!o.lab_curve.empty()) {
      const auto lab = io::read_numeric_csv(
          o.lab_curve, {"axial_stress_mpa", "axial_strain", "lateral_strain"}, 3);
      report::CurveSeries s{
          "experiment", {}, lab.column("axial_stress_mpa"), "lines lw 2 dt 2 lc rgb 'black'"};
      for (double v : lab.column("axial_strain")) s.x.push_back(100 * v);
      f9a.push_back(s);
    }
    report::plot_curves(out / "fig9a_ucs.png", "Fig. 9a: UCS test", "axial strain (%)",
                        "axial stress (MPa)", f9a);
    ctx.figures.push_back("fig9a_ucs.png");
    std::vector<report::CurveSeries> f9b;
    for (const char* name : {"ucs_K2.5", "ucs_K1"}) {
      auto it = curves.find(name);
      if (it == curves.end() || !it->second.has_column("lateral_strain")) continue;
      const auto& t = it->second;
      report::CurveSeries a{
          std::string(name) + " axial", {}, t.column("axial_stress_mpa"), "lines lw 2"},
          l{std::string(name) + " lateral", {}, t.column("axial_stress_mpa"), "lines lw 2"},
          v{std::string(name) + " volumetric", {}, t.column("axial_stress_mpa"), "lines lw 2"};
      for (double x : t.column("axial_strain")) a.x.push_back(100 * x);
      for (double x : t.column("lateral_strain")) l.x.push_back(100 * x);
      for (double x : t.column("volumetric_strain")) v.x.push_back(100 * x);
      f9b.insert(f9b.end(), {a, l, v});
    }
    if (!f9b.empty()) {
      report::plot_curves(out / "fig9b_strains.png",
                          "Fig. 9b: axial, lateral and volumetric strain (UCS)", "strain (%)",
                          "axial stress (MPa)", f9b);
      ctx.figures.push_back("fig9b_strains.png");
    }
    for (const double s3 : {5.0, 10.0, 15.0, 20.0}) {
      const auto png = fmt::format("fig10_{:g}MPa.png", s3);
      report::plot_curves(out / png, fmt::format("Fig. 10: deviator stress, sigma3 = {:g} MPa", s3),
                          "axial strain (%)", "deviator stress (MPa)",
                          {series(fmt::format("triaxial_{:g}MPa_K2.5", s3), "deviator_stress_mpa",
                                  "DEM K = 2.5", "lines lw 2"),
                           series(fmt::format("triaxial_{:g}MPa_K1", s3), "deviator_stress_mpa",
                                  "DEM K = 1", "lines lw 2")});
      ctx.figures.push_back(png);
    }
  } catch (const std::exception& e) {
    ctx.notes.push_back(std::string("figures skipped: ") + e.what());
  }
  ctx.total_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  {
    struct rusage self_usage {
    }, children{};
    getrusage(RUSAGE_SELF, &self_usage);
    getrusage(RUSAGE_CHILDREN, &children);
    const auto secs = [](const timeval& t) { return t.tv_sec + 1e-6 * t.tv_usec; };
    ctx.total_cpu_s = secs(self_usage.ru_utime) + secs(self_usage.ru_stime) +
                      secs(children.ru_utime) + secs(children.ru_stime);
    double load_end = -1;
    if (getloadavg(&load_end, 1) != 1) load_end = -1;
    ctx.load_average = fmt::format("{:.2f} → {:.2f}", load_start, load_end);
  }
  io::write_file_atomic(out / "report.md", report::format_reproduce_report(rows, {}, ctx));
  fmt::print("arenite reproduce: report in {}\n", (out / "report.md").string());
  std::fflush(stdout);
  CommandResult result;
  result.summary = {{"report", (out / "report.md").string()}, {"runs", nlohmann::json::object()}};
  for (const auto& j : jobs) {
    nlohmann::json s;  // null when the run wrote none
    if (j.rc == 0 && fs::exists(j.dir / "summary.json")) {
      std::ifstream in(j.dir / "summary.json");
      s = nlohmann::json::parse(in);
    }
    result.summary["runs"][j.name] = s;
  }
  for (const auto& r : rows)
    if (r.status != "ok") result.exit_code = 1;
  for (const auto& j : jobs)
    if (j.kind == "brazilian" && j.rc != 0) result.exit_code = 1;
  return result;
}

}  // namespace arenite::commands
