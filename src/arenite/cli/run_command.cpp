// cli/run_command.cpp — `arenite run CONFIG.toml --out DIR [--threads N]
// [--set section.key=value ...] [--specimen DIR] [--lab-curve CSV]`: one virtual lab test
// (UCS or triaxial) end to end (lab_tests/run_lab_test.hpp). --out is checked first, then
// the whole configuration is validated: a bad --out, config or override exits 2 and no
// output directory is created. A directory that holds a previous run is refused unless
// --overwrite (which removes that run's files first); one process at a time per directory.
// Prints the headline results and where the outputs are. `arenite resume DIR [--threads N]`
// continues a run from its newest valid checkpoint (lab_tests::resume_lab_test).
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "arenite/cli/commands.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/io/output_dir.hpp"
#include "arenite/lab_tests/run_lab_test.hpp"

namespace arenite::cli {
namespace {

struct RunCommandOptions {
  std::string config;
  std::string out;
  int threads = 1;
  std::vector<std::string> overrides;
  std::string specimen;
  std::string lab_curve;
  bool force = false;
  bool overwrite = false;
};

std::string num(const nlohmann::json& j, const char* key, const char* fmtspec) {
  if (!j.contains(key) || j[key].is_null()) return "n/a";
  return fmt::format(fmt::runtime(fmtspec), j[key].get<double>());
}

void print_headline(const nlohmann::json& summary, const std::string& out);

int run_run(const RunCommandOptions& o) {
  io::check_output_dir(o.out, "--out");  // before any work: a bad --out is found at once
  // one process per run directory, from the start: a second one is refused before it reads
  // its configuration (the lock removes the directory again if the run is refused early)
  const io::DirectoryLock lock(o.out, "run");
  auto overrides = o.overrides;
  if (!o.specimen.empty())
    overrides.push_back("test.specimen_dir=\"" + std::filesystem::absolute(o.specimen).string() +
                        "\"");
  if (!o.lab_curve.empty())
    overrides.push_back("test.lab_curve=\"" + std::filesystem::absolute(o.lab_curve).string() +
                        "\"");
  const auto inputs = lab_tests::parse_run_config(o.config, overrides);
  if (!inputs.specimen_dir.empty() && !std::filesystem::is_directory(inputs.specimen_dir)) {
    throw InputError(fmt::format("specimen directory '{}' does not exist", inputs.specimen_dir));
  }
  lab_tests::RunOptions ro;
  ro.out_dir = o.out;
  ro.threads = o.threads;
  ro.force = o.force;
  ro.overwrite = o.overwrite;
  ro.out_dir_locked = true;
  print_headline(lab_tests::run_lab_test(inputs, ro), o.out);
  return 0;
}

int run_resume(const std::string& dir, int threads) {
  print_headline(lab_tests::resume_lab_test(dir, threads), dir);
  return 0;
}

void print_headline(const nlohmann::json& summary, const std::string& out) {
  const auto& r = summary["results"];
  fmt::print("arenite run: {} ({} grains) — {}\n", summary["test"]["type"].get<std::string>(),
             summary["specimen"]["grains"].get<std::size_t>(), r["stop_reason"].get<std::string>());
  if (summary["test"]["type"] == "vnotch") {  // lab_tests/vnotch_test.hpp
    const auto& k0 = r["psa"]["k0"];
    fmt::print(
        "  peak load {} kN at indenter displacement {} mm; PSA K0 = {} (K = {}); crack path to "
        "max-shear ridge {} d\n",
        num(r, "peak_load_kn", "{:.3f}"), num(r, "displacement_at_peak_mm", "{:.4f}"),
        num(k0, "k0", "{:.3f}"), num(r["psa"], "stiffness_ratio_input", "{:.3g}"),
        r["psa"].contains("crack_path_vs_max_shear")
            ? num(r["psa"]["crack_path_vs_max_shear"], "mean_distance_crack_to_ridge_diameters",
                  "{:.2f}")
            : std::string("n/a"));
  } else
    fmt::print(
        "  peak axial stress {} MPa, deviator {} MPa at axial strain {}, E {} GPa, nu {}, failure "
        "plane {} deg\n",
        num(r, "peak_axial_stress_mpa", "{:.2f}"), num(r, "peak_deviator_stress_mpa", "{:.2f}"),
        num(r, "axial_strain_at_peak", "{:.5f}"), num(r, "youngs_modulus_gpa", "{:.2f}"),
        num(r, "poisson_ratio", "{:.3f}"), num(r, "failure_plane_angle_deg", "{:.1f}"));
  fmt::print(
      "  cracks {} tensile, {} shear; rate {:.3g} /s, inertial number {:.2g}; {:.1f} s wall\n",
      r["cracks_tensile"].get<std::uint64_t>(), r["cracks_shear"].get<std::uint64_t>(),
      summary["numerics"]["axial_strain_rate_per_s"].get<double>(),
      summary["numerics"]["inertial_number"].get<double>(),
      summary["performance"]["wall_s"].get<double>());
  for (const auto& n : summary["notes"]) fmt::print("  note: {}\n", n.get<std::string>());
  fmt::print("  outputs in {}\n", out);
}

}  // namespace

void register_run_command(CLI::App& app, CommandRunner& runner) {
  auto opts = std::make_shared<RunCommandOptions>();
  auto* sub =
      app.add_subcommand("run", "Run a virtual lab test (UCS or triaxial) from a TOML config");
  sub->add_option("config", opts->config, "run configuration (TOML)")->required();
  sub->add_option("--out", opts->out, "output directory")->required();
  sub->add_option("--threads", opts->threads, "OpenMP threads")->check(CLI::Range(1, 1024));
  sub->add_option("--set", opts->overrides,
                  "override a config key: section.key=value (repeatable)");
  sub->add_option("--specimen", opts->specimen,
                  "use this saved specimen directory instead of building one");
  sub->add_option("--lab-curve", opts->lab_curve,
                  "lab CSV (axial_stress_mpa, axial_strain, lateral_strain) to overlay");
  sub->add_flag("--force", opts->force,
                "run even if the estimated memory or disk exceeds this machine");
  sub->add_flag("--overwrite", opts->overwrite,
                "--out may hold a previous run: remove its files first (else it is refused)");
  sub->callback([opts, &runner] { runner = [opts] { return run_run(*opts); }; });
}

void register_resume_command(CLI::App& app, CommandRunner& runner) {
  auto dir = std::make_shared<std::string>();
  auto threads = std::make_shared<int>(0);
  auto* sub = app.add_subcommand(
      "resume", "Continue a run from the newest valid checkpoint in DIR/checkpoints");
  sub->add_option("dir", *dir, "the run's output directory (as given to arenite run --out)")
      ->required();
  sub->add_option("--threads", *threads,
                  "OpenMP threads (default: as the run had; results do not depend on it)")
      ->check(CLI::Range(1, 1024));
  sub->callback(
      [dir, threads, &runner] { runner = [dir, threads] { return run_resume(*dir, *threads); }; });
}

ARENITE_COMMAND(register_run_command);
ARENITE_COMMAND(register_resume_command);

}  // namespace arenite::cli
