// commands/reproduce.cpp — `arenite reproduce [--quick] --out DIR [--jobs N] [--seeds N]
// [--grains N] [--set sample.KEY=V ...] [--specimen DIR] [--lab-curve CSV]`: the paper's
// study as calibrate-then-predict. Builds one specimen per seed (the builder's random
// clumped packing of the paper's 38 x 90 mm cylinder, porosity 0.22, coordination 9;
// docs/specimen.md; seeds S, S+1, … from sample.seed, default 42; saved to DIR/specimen for
// the first seed and DIR/specimen_seed<S> for the others) and runs on each, as separate
// `arenite run` processes (N at a time, default 2, one thread each), two sets:
//   as stated  — Table 1 exactly as the paper gives it;
//   calibrated — the modulus scale and the bond strength scale (nothing else) fitted by
//                the calibration (calibrate/calibration.hpp, in this process: its runs are
//                child processes too) on the K = 2.5 UCS test of the first seed to the
//                paper's UCS 125 MPa and E 18.6 GPa (± 5 %, at most 8 simulations); every
//                run of the set then uses those two scales unchanged (the K = 1 runs
//                override material.stiffness_ratio only): predictions.
// Each set: UCS and triaxial at σ3 = 5, 10, 15, 20 MPa with K = 2.5 and K = 1, and the
// Brazilian disc test with both K (a disc of the cylinder's diameter D, thickness D/2, at its
// grain size, built by each run). Layout:
//   DIR/report.md, DIR/fig9a_ucs.png, DIR/fig9b_strains.png, DIR/fig10_<σ3>MPa.png (both sets)
//   DIR/<set>/runs/<run>/            the first seed's run (summary.json, curve.csv, …), run
//                                    names ucs_K2.5, ucs_K1, triaxial_<σ3>MPa_K<K>, brazilian_K<K>
//   DIR/<set>/runs/<run>_seed<S>/    the same run on seed S (every seed after the first)
//   DIR/<set>/runs/<run>[_seed<S>].toml and .log   its config and log
//   DIR/calibrated/calibration.json, material.toml, calibrate.toml, iterations.csv,
//   DIR/calibrated/runs/sim_NNN_ucs/ the calibration (docs/calibration.md)
// --quick uses a coarse specimen (kQuickGrains) and one seed; the default kFullGrains and
// kFullSeeds seeds; --seeds N overrides; --specimen DIR reuses a saved specimen (one seed).
// report.md gives every quantity as mean ± SD over the seeds and checks the paper's
// findings by the scatter rule of report/reproduce_report.hpp. Runs start longest first; a
// progress line every 30 s names each running run's state; the report gives wall and CPU
// time with the machine's load. Exit 0 when the calibration converged and every run
// succeeded, else 1.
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

#include "arenite/calibrate/calibration.hpp"
#include "arenite/calibrate/simulation_runner.hpp"
#include "arenite/commands/commands.hpp"
#include "arenite/io/atomic_file.hpp"
#include "arenite/io/config.hpp"
#include "arenite/io/csv.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/io/output_dir.hpp"
#include "arenite/lab/mohr_coulomb.hpp"
#include "arenite/lab_tests/run_config.hpp"
#include "arenite/lab_tests/run_driver.hpp"
#include "arenite/model/material.hpp"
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
/// Specimen seeds of the default study and of --quick (docs/lab-tests.md, "Seeds").
constexpr int kFullSeeds = 3;
constexpr int kQuickSeeds = 1;
/// The calibration of the calibrated set: targets (the paper's UCS and E), tolerance, budget.
constexpr double kCalibrationTolerance = 0.05;
constexpr int kCalibrationBudget = 8;

const char* const kSets[] = {"as_stated", "calibrated"};

struct Job {
  std::string set, name, kind;  ///< set: "as_stated" or "calibrated"; name: e.g. "ucs_K2.5"
  double k = 2.5, sigma3 = 0.0;
  std::size_t seed_index = 0;
  long seed = 0;
  std::string dir_name;  ///< name, or name_seed<S> after the first seed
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
  if (o.seeds < 0) throw InputError("reproduce: --seeds must be >= 1");
  io::check_output_dir(o.out, "--out");  // before any work
  if (!o.lab_curve.empty())
    io::read_numeric_csv(o.lab_curve, {"axial_stress_mpa", "axial_strain", "lateral_strain"}, 3);
  const auto t0 = std::chrono::steady_clock::now();
  double load_start = -1;  // the machine is shared: the report gives the load with the times
  if (getloadavg(&load_start, 1) != 1) load_start = -1;
  // one specimen per seed for every run: the builder's, from the default material and the
  // --set keys
  for (const auto& kv : o.overrides)
    if (kv.rfind("sample.", 0) != 0)
      throw InputError(fmt::format(
          "reproduce: --set {}: only sample.* keys (the specimen builder's) may be set here; "
          "the study fixes the material, the tests and their K",
          kv));
  const int nseeds =
      o.seeds > 0 ? o.seeds : (o.quick || !o.specimen.empty() ? kQuickSeeds : kFullSeeds);
  if (!o.specimen.empty() && nseeds > 1)
    throw InputError(fmt::format(
        "reproduce: --specimen is one specimen, one seed: --seeds {} needs the builder", nseeds));
  const fs::path out = fs::absolute(o.out);
  const std::size_t grains = o.grains ? o.grains : (o.quick ? kQuickGrains : kFullGrains);
  std::vector<std::string> sets = {fmt::format("sample.grains={}", grains)};
  sets.insert(sets.end(), o.overrides.begin(), o.overrides.end());
  const char* const kBase = "[material]\n[sample]\npacking = \"random\"\n[test]\ntype = \"ucs\"\n";
  const auto built = lab_tests::parse_run_config_text(kBase, "reproduce's specimen",
                                                      "reproduce.toml", fs::current_path(), sets);
  fs::create_directories(out);  // after every check: bad input leaves nothing behind
  for (const char* set : kSets) fs::create_directories(out / set / "runs");
  if (o.specimen.empty()) omp_set_num_threads(std::max(1, o.jobs));
  std::vector<sample::Specimen> specs;
  std::vector<fs::path> spec_dirs;
  std::vector<long> seeds;
  for (int i = 0; i < nseeds; ++i) {
    const long seed = static_cast<long>(built.sample_seed) + i;
    spec_dirs.push_back(i == 0 ? out / "specimen" : out / fmt::format("specimen_seed{}", seed));
    if (!o.specimen.empty()) {
      specs.push_back(sample::load_specimen(o.specimen));
    } else {
      auto seed_sets = sets;
      seed_sets.push_back(fmt::format("sample.seed={}", seed));
      const auto in = lab_tests::parse_run_config_text(
          kBase, "reproduce's specimen", "reproduce.toml", fs::current_path(), seed_sets);
      specs.push_back(lab_tests::build_random_specimen(in.builder, in.material));
    }
    const auto& spec = specs.back();
    seeds.push_back(static_cast<long>(spec.stats.seed));
    sample::save_specimen(spec, spec_dirs.back());
    fmt::print(
        "arenite reproduce: specimen {} grains, porosity {:.3f}, coordination {:.2f}, seed {} -> "
        "{}\n",
        spec.stats.grains, spec.stats.porosity, spec.stats.coordination_number, spec.stats.seed,
        spec_dirs.back().string());
    std::fflush(stdout);
  }
  const auto& spec = specs.front();
  const fs::path exe = o.executable.empty() ? calibrate::self_executable() : o.executable;

  // --- the calibrated set's two scales: `arenite calibrate` on the first seed's K = 2.5 UCS
  const fs::path cdir = out / "calibrated";
  report::CalibrationOutcome cal;
  cal.tolerance = kCalibrationTolerance;
  cal.max_simulations = kCalibrationBudget;
  const auto ucs_config = [&](double k, const fs::path& specimen_dir, const std::string& material,
                              bool vtk) {
    return fmt::format(
        "# generated by arenite reproduce\n[material]\n{}stiffness_ratio = {}\n[test]\ntype = "
        "\"ucs\"\nconfining_pressure_mpa = 0\npost_peak_axial_strain = 0.01\nspecimen_dir = "
        "{}\n{}[output]\nvtk = {}\nprogress = \"on\"\n",
        material, k, io::toml_quote(specimen_dir.string()),
        o.lab_curve.empty()
            ? ""
            : fmt::format("lab_curve = {}\n", io::toml_quote(fs::absolute(o.lab_curve).string())),
        vtk ? "true" : "false");
  };
  double calibration_wall_s = 0;
  {
    const auto tc = std::chrono::steady_clock::now();
    io::write_file_atomic(cdir / "table1-material.toml",
                          "# generated by arenite reproduce: Table 1 as stated, the calibration's "
                          "fixed inputs\n" +
                              model::material_to_toml(built.material));
    io::write_file_atomic(cdir / "calibration-ucs.toml",
                          ucs_config(2.5, spec_dirs.front(), "", false));
    io::write_file_atomic(
        cdir / "calibrate.toml",
        fmt::format(
            "# generated by arenite reproduce: the modulus and bond strength scales (nothing "
            "else)\n# fitted on the K = 2.5 UCS test of seed {} to the paper's UCS and E\n"
            "[calibration]\nmaterial = \"table1-material.toml\"\nrun_config = "
            "\"calibration-ucs.toml\"\ngrains = {}\nmax_simulations = {}\njobs = {}\nverify = "
            "false\n\n[search]\nsensitivity_probes = false\n\n[parameters.modulus_scale]\ninitial "
            "= 1.0\nmin = 0.05\nmax = 20.0\n\n[parameters.strength_scale]\ninitial = 1.0\nmin = "
            "0.05\nmax = 20.0\n\n[targets.ucs_mpa]\nvalue = {}\ntolerance = {}\n\n"
            "[targets.youngs_modulus_gpa]\nvalue = {}\ntolerance = {}\n",
            seeds.front(), spec.stats.grains, kCalibrationBudget, o.jobs,
            report::PaperValues{}.ucs_mpa, kCalibrationTolerance,
            report::PaperValues{}.youngs_modulus_gpa, kCalibrationTolerance));
    fmt::print(
        "arenite reproduce: calibrating the modulus and strength scales on ucs_K2.5 (seed {}) "
        "-> {}\n",
        seeds.front(), cdir.string());
    std::fflush(stdout);
    try {
      const auto in = calibrate::read_calibration(cdir / "calibrate.toml");
      calibrate::run_calibration(in, cdir, exe);
      std::ifstream f(cdir / "calibration.json");
      const auto j = nlohmann::json::parse(f);
      cal.status = j.value("status", std::string("unknown"));
      cal.message = j.value("message", std::string());
      cal.simulations = j.value("simulations", 0);
      for (const auto& p : j["parameters"]) {
        if (!p.contains("best")) continue;
        if (p["name"] == "modulus_scale") cal.modulus_scale = p["best"].get<double>();
        if (p["name"] == "strength_scale") cal.strength_scale = p["best"].get<double>();
      }
      if (j.contains("final_values")) {
        cal.ucs_mpa = opt(j["final_values"], "ucs_mpa");
        cal.youngs_modulus_gpa = opt(j["final_values"], "youngs_modulus_gpa");
      }
    } catch (const std::exception& e) {
      cal.status = "failed";
      cal.message = e.what();
    }
    calibration_wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - tc).count();
    fmt::print(
        "arenite reproduce: calibration {} after {} simulation(s) ({:.0f} s): modulus "
        "scale {}, strength scale {}\n",
        cal.status, cal.simulations, calibration_wall_s,
        cal.modulus_scale ? fmt::format("{:.4f}", *cal.modulus_scale) : "n/a",
        cal.strength_scale ? fmt::format("{:.4f}", *cal.strength_scale) : "n/a");
    std::fflush(stdout);
  }
  const bool calibrated_material = fs::exists(cdir / "material.toml");

  // --- the runs: both sets, every seed
  std::vector<Job> jobs;
  for (const char* set : kSets) {
    if (std::string(set) == "calibrated" && !calibrated_material) continue;
    for (std::size_t si = 0; si < seeds.size(); ++si) {
      const auto add = [&](const std::string& name, const char* kind, double k, double s3) {
        Job j;
        j.set = set;
        j.name = name;
        j.kind = kind;
        j.k = k;
        j.sigma3 = s3;
        j.seed_index = si;
        j.seed = seeds[si];
        j.dir_name = si == 0 ? name : fmt::format("{}_seed{}", name, seeds[si]);
        j.dir = out / set / "runs" / j.dir_name;
        jobs.push_back(j);
      };
      for (const double k : {2.5, 1.0}) {
        add(fmt::format("ucs_K{:g}", k), "ucs", k, 0.0);
        for (const double s3 : {5.0, 10.0, 15.0, 20.0})
          add(fmt::format("triaxial_{:g}MPa_K{:g}", s3, k), "triaxial", k, s3);
      }
      for (const double k : {2.5, 1.0}) add(fmt::format("brazilian_K{:g}", k), "brazilian", k, 0.0);
    }
  }
  // the Brazilian disc of the cylinder's diameter D, thickness D/2 (ISRM: t ≈ R; the paper's
  // 38 mm cylinder gives the 38 x 19 mm disc) at the cylinder's grain size: each run builds it
  // with the same builder keys and its seed (the two K runs of a seed load the same disc)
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
  // a saved specimen (--specimen) may have been built to other targets than the builder's
  // defaults: its disc is built to the porosity and coordination number it has
  const std::string disc_targets =
      o.specimen.empty()
          ? std::string()
          : fmt::format("target_porosity = {:.4f}\ntarget_coordination_number = {:.3f}\n",
                        spec.stats.porosity, spec.stats.coordination_number);
  std::deque<std::size_t> queue;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    auto& j = jobs[i];
    fs::remove_all(j.dir);
    const std::string material =
        j.set == "calibrated"
            ? fmt::format("file = {}\n", io::toml_quote((cdir / "material.toml").string()))
            : "";
    const fs::path cfg = out / j.set / "runs" / (j.dir_name + ".toml");
    if (j.kind == "brazilian") {
      io::write_file_atomic(
          cfg, fmt::format("# generated by arenite reproduce\n[material]\n{}stiffness_ratio = {}\n"
                           "[sample]\ngeometry = \"brazilian\"\npacking = \"random\"\n"
                           "grains = {}\nseed = {}\ndiameter_mm = {}\nthickness_mm = {}\n{}[test]\n"
                           "type = \"brazilian\"\n[output]\nvtk = false\nprogress = \"on\"\n",
                           material, j.k, disc_grains, j.seed, disc.diameter_m * 1e3,
                           disc.thickness_m * 1e3, disc_targets));
    } else {
      const bool vtk = j.set == "as_stated" && j.seed_index == 0 && j.name == "ucs_K2.5";
      std::string text =
          j.kind == "ucs"
              ? ucs_config(j.k, spec_dirs[j.seed_index], material, vtk)
              : fmt::format(
                    "# generated by arenite reproduce\n[material]\n{}stiffness_ratio = {}\n[test]"
                    "\ntype = \"triaxial\"\nconfining_pressure_mpa = {}\npost_peak_axial_strain = "
                    "0.004\nspecimen_dir = {}\n[output]\nvtk = false\nprogress = \"on\"\n",
                    material, j.k, j.sigma3, io::toml_quote(spec_dirs[j.seed_index].string()));
      io::write_file_atomic(cfg, text);
    }
    queue.push_back(i);
  }
  // longest first, so that no core idles at the end while one long run finishes: the
  // triaxial runs take more steps the higher σ3 (the K = 1 ones the most: a smaller time
  // step), the UCS runs the fewest (docs/lab-tests.md, the --quick run's wall times)
  std::stable_sort(queue.begin(), queue.end(), [&](std::size_t a, std::size_t b) {
    const auto key = [&](const Job& j) { return std::pair{-j.sigma3, j.k}; };
    return key(jobs[a]) < key(jobs[b]);
  });
  // the one process pool (calibrate/simulation_runner): `arenite run CONFIG --out DIR
  // --threads 1`, one OpenMP thread per process, at most --jobs at once
  std::vector<calibrate::SimulationJob> pool_jobs;
  for (const std::size_t i : queue) {
    const auto& j = jobs[i];
    std::vector<std::string> jsets;  // the disc: the study's builder keys but its own grains
    if (j.kind == "brazilian")
      for (const auto& kv : o.overrides)
        if (kv.rfind("sample.grains=", 0) != 0 && kv.rfind("sample.seed=", 0) != 0 &&
            kv.rfind("sample.geometry=", 0) != 0 && kv.rfind("sample.height_mm=", 0) != 0 &&
            kv.rfind("sample.diameter_mm=", 0) != 0 && kv.rfind("sample.thickness_mm=", 0) != 0)
          jsets.push_back(kv);
    const fs::path runs = out / j.set / "runs";
    pool_jobs.push_back({j.set + "/" + j.dir_name, runs / (j.dir_name + ".toml"), jsets, j.dir,
                         runs / (j.dir_name + ".log")});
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
      exe, pool_jobs, o.jobs,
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

  // --- collect: per set, per run name, per seed
  std::map<std::string, report::StudySet> study;
  std::map<std::string, io::CsvTable> curves;  // "<set>/<run>" of the first seed
  for (const char* set : kSets) {
    study[set].name = set;
    study[set].seeds = seeds;
  }
  for (const auto& j : jobs) {
    report::ReproduceRun r;
    r.name = j.name;
    r.kind = j.kind;
    r.stiffness_ratio = j.k;
    r.confining_pressure_mpa = j.sigma3;
    r.seed = j.seed;
    r.dir = j.set + "/runs/" + j.dir_name;
    r.status = j.rc == 0
                   ? "ok"
                   : fmt::format("failed (exit {}, see {}/runs/{}.log)", j.rc, j.set, j.dir_name);
    if (j.rc == 0 && j.summary.is_object()) {
      const auto& s = j.summary;
      const auto& res = s["results"];
      r.peak_axial_stress_mpa = opt(res, "peak_axial_stress_mpa");
      r.peak_deviator_stress_mpa = opt(res, "peak_deviator_stress_mpa");
      r.youngs_modulus_gpa = opt(res, "youngs_modulus_gpa");
      r.poisson_ratio = opt(res, "poisson_ratio");
      r.axial_strain_at_peak = opt(res, "axial_strain_at_peak");
      r.failure_plane_angle_deg = opt(res, "failure_plane_angle_deg");
      r.failure_plane_localisation_angle_deg = opt(res, "failure_plane_localisation_angle_deg");
      if (res.contains("failure_mode") && res["failure_mode"].is_string())
        r.failure_mode = res["failure_mode"].get<std::string>();
      r.dilation_onset_stress_mpa = opt(res, "volumetric_reversal_stress_mpa");
      r.tensile_strength_mpa = opt(res, "tensile_strength_mpa");
      r.central_diametral_crack = res.value("central_diametral_crack", false);
      if (s.contains("specimen") && s["specimen"].is_object())
        r.grains = s["specimen"].value("grains", 0L);
      r.cracks_tensile = res.value("cracks_tensile", 0L);
      r.cracks_shear = res.value("cracks_shear", 0L);
      r.wall_s = s["performance"].value("wall_s", 0.0);
      r.cpu_s = s["performance"].value("cpu_s", 0.0);
      r.peak_reached = res.value("peak_reached", true);
      r.stop_reason = res.value("stop_reason", std::string());
      if (j.seed_index == 0 && j.kind != "brazilian")
        curves.emplace(
            j.set + "/" + j.name,
            io::read_numeric_csv(j.dir / "curve.csv", {"axial_strain", "axial_stress_mpa"}, 1));
    }
    study[j.set].runs[j.name].push_back(r);
  }
  // Mohr–Coulomb per set, per K, per seed (runs without a peak are left out: their σ1 is a
  // lower bound, not a strength)
  for (auto& [set_name, set] : study)
    for (const double k : {2.5, 1.0})
      for (const long seed : seeds) {
        report::MohrCoulombSeed m;
        m.seed = seed;
        std::vector<double> s3, s1;
        std::string left_out;
        for (const auto& [name, runs] : set.runs)
          for (const auto& r : runs) {
            if (r.seed != seed || r.stiffness_ratio != k || r.kind == "brazilian" ||
                r.status != "ok" || !r.peak_axial_stress_mpa)
              continue;
            if (!r.peak_reached) {
              left_out +=
                  fmt::format("{}{:g} MPa", left_out.empty() ? "" : ", ", r.confining_pressure_mpa);
              continue;
            }
            s3.push_back(r.confining_pressure_mpa * 1e6);
            s1.push_back(*r.peak_axial_stress_mpa * 1e6);
          }
        if (s3.size() >= 2) {
          const auto mc = lab::fit_mohr_coulomb(s3, s1);
          m.valid = mc.valid;
          m.uniaxial_strength_mpa = mc.uniaxial_strength_pa * 1e-6;
          m.friction_angle_deg = mc.friction_angle_deg;
          m.cohesion_mpa = mc.cohesion_pa * 1e-6;
          m.r_squared = mc.r_squared;
          m.points = static_cast<int>(mc.n);
          if (!mc.valid) m.note = mc.note;
        } else {
          m.note = "fewer than two peaks to fit";
        }
        if (!left_out.empty())
          m.note +=
              fmt::format("{}left out, no peak: σ3 = {}", m.note.empty() ? "" : "; ", left_out);
        if (s3.empty() && left_out.empty() && set.runs.empty()) continue;
        set.mohr_coulomb[k].push_back(m);
      }
  report::ReproduceContext ctx;
  ctx.quick = o.quick;
  for (const auto& sp : specs)
    ctx.specimens.push_back(fmt::format(
        "seed {}: {} grains ({} spheres: random clumped packing of the {}, docs/specimen.md), "
        "porosity {:.3f}, coordination number {:.2f}, {} bonds, grain radius ratio {:.2f}, mean "
        "grain diameter {:.2f} mm",
        sp.stats.seed, sp.stats.grains, sp.stats.spheres,
        sp.geometry ? sp.geometry->describe() : "specimen", sp.stats.porosity,
        sp.stats.coordination_number, sp.stats.bonds, sp.stats.radius_ratio,
        2e3 * sp.stats.mean_grain_radius_m));
  for (const auto& n : spec.stats.notes) ctx.notes.push_back("specimen: " + n);
  ctx.notes.push_back(fmt::format(
      "the calibration took {:.0f} s wall ({} simulation(s), `calibrated/runs/sim_*`); its "
      "inputs are `calibrated/calibrate.toml`, `calibrated/table1-material.toml` and "
      "`calibrated/calibration-ucs.toml`, its material `calibrated/material.toml`",
      calibration_wall_s, cal.simulations));
  if (!calibrated_material)
    ctx.notes.push_back("the calibration wrote no material.toml: the calibrated set was not run");
  for (const auto& j : jobs)
    if (j.kind == "brazilian" && j.rc == 0 && j.summary.is_object() &&
        !j.summary["results"].value("peak_reached", true))
      ctx.notes.push_back(
          fmt::format("{}/{}: no peak, the tensile strength is a lower bound", j.set, j.dir_name));
  // figures: the first seed of both sets
  try {
    if (!report::gnuplot_available()) throw std::runtime_error("gnuplot with pngcairo not found");
    const std::map<std::string, std::string> set_label = {{"as_stated", "as stated"},
                                                          {"calibrated", "calibrated"}};
    auto series = [&](const std::string& set, const std::string& name, const char* ycol,
                      const std::string& label, const std::string& style) {
      report::CurveSeries s{label, {}, {}, style};
      auto it = curves.find(set + "/" + name);
      if (it == curves.end()) return s;
      for (double v : it->second.column("axial_strain")) s.x.push_back(100 * v);
      s.y = it->second.column(ycol);
      return s;
    };
    std::vector<report::CurveSeries> f9a;
    for (const char* set : kSets)
      for (const char* k : {"2.5", "1"})
        f9a.push_back(series(set, fmt::format("ucs_K{}", k), "axial_stress_mpa",
                             fmt::format("{} K = {}", set_label.at(set), k),
                             std::string(set) == "as_stated" ? "lines lw 2 dt 3" : "lines lw 2"));
    if (!o.lab_curve.empty()) {
      const auto lab = io::read_numeric_csv(
          o.lab_curve, {"axial_stress_mpa", "axial_strain", "lateral_strain"}, 3);
      report::CurveSeries s{
          "experiment", {}, lab.column("axial_stress_mpa"), "lines lw 2 dt 2 lc rgb 'black'"};
      for (double v : lab.column("axial_strain")) s.x.push_back(100 * v);
      f9a.push_back(s);
    }
    report::plot_curves(out / "fig9a_ucs.png",
                        "Fig. 9a: UCS test (seed " + std::to_string(seeds.front()) + ")",
                        "axial strain (%)", "axial stress (MPa)", f9a);
    ctx.figures.push_back("fig9a_ucs.png");
    std::vector<report::CurveSeries> f9b;
    for (const char* set : kSets) {
      auto it = curves.find(std::string(set) + "/ucs_K2.5");
      if (it == curves.end() || !it->second.has_column("lateral_strain")) continue;
      const auto& t = it->second;
      const std::string l0 = set_label.at(set) + " K = 2.5 ";
      const std::string style = std::string(set) == "as_stated" ? "lines lw 2 dt 3" : "lines lw 2";
      report::CurveSeries a{l0 + "axial", {}, t.column("axial_stress_mpa"), style},
          l{l0 + "lateral", {}, t.column("axial_stress_mpa"), style},
          v{l0 + "volumetric", {}, t.column("axial_stress_mpa"), style};
      for (double x : t.column("axial_strain")) a.x.push_back(100 * x);
      for (double x : t.column("lateral_strain")) l.x.push_back(100 * x);
      for (double x : t.column("volumetric_strain")) v.x.push_back(100 * x);
      f9b.insert(f9b.end(), {a, l, v});
    }
    if (!f9b.empty()) {
      report::plot_curves(out / "fig9b_strains.png",
                          "Fig. 9b: axial, lateral and volumetric strain (UCS, K = 2.5)",
                          "strain (%)", "axial stress (MPa)", f9b);
      ctx.figures.push_back("fig9b_strains.png");
    }
    for (const double s3 : {5.0, 10.0, 15.0, 20.0}) {
      const auto png = fmt::format("fig10_{:g}MPa.png", s3);
      std::vector<report::CurveSeries> f10;
      for (const char* set : kSets)
        for (const char* k : {"2.5", "1"})
          f10.push_back(series(set, fmt::format("triaxial_{:g}MPa_K{}", s3, k),
                               "deviator_stress_mpa",
                               fmt::format("{} K = {}", set_label.at(set), k),
                               std::string(set) == "as_stated" ? "lines lw 2 dt 3" : "lines lw 2"));
      report::plot_curves(out / png, fmt::format("Fig. 10: deviator stress, sigma3 = {:g} MPa", s3),
                          "axial strain (%)", "deviator stress (MPa)", f10);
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
  io::write_file_atomic(
      out / "report.md",
      report::format_study_report(study["as_stated"], study["calibrated"], cal, {}, ctx));
  fmt::print("arenite reproduce: report in {}\n", (out / "report.md").string());
  std::fflush(stdout);
  CommandResult result;
  result.summary = {{"report", (out / "report.md").string()}};
  {
    std::ifstream f(cdir / "calibration.json");
    result.summary["calibration"] = f ? nlohmann::json::parse(f, nullptr, false) : nlohmann::json();
  }
  for (const char* set : kSets) result.summary[set] = nlohmann::json::object();
  for (const auto& j : jobs) {
    nlohmann::json s;  // null when the run wrote none
    if (j.rc == 0 && fs::exists(j.dir / "summary.json")) {
      std::ifstream in(j.dir / "summary.json");
      s = nlohmann::json::parse(in);
    }
    result.summary[j.set][j.dir_name] = s;
  }
  if (cal.status != "converged" || !calibrated_material) result.exit_code = 1;
  for (const auto& j : jobs)
    if (j.rc != 0) result.exit_code = 1;
  return result;
}

}  // namespace arenite::commands
