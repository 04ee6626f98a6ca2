// commands/run.cpp — `arenite run` and `arenite resume` (commands.hpp): one virtual lab test
// (UCS, triaxial or V-notch) end to end (lab_tests/run_driver.hpp). --out is checked
// first, then the whole configuration is validated: a bad --out, config or override is an
// InputError and no output directory is created. A directory that holds a previous run is
// refused unless overwrite (which removes that run's files first); one process at a time
// per directory. Prints the headline results and where the outputs are.
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "arenite/commands/commands.hpp"
#include "arenite/io/config.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/io/output_dir.hpp"
#include "arenite/lab_tests/run_driver.hpp"

namespace arenite::commands {
namespace {

std::string num(const nlohmann::json& j, const char* key, const char* fmtspec) {
  if (!j.contains(key) || j[key].is_null()) return "n/a";
  return fmt::format(fmt::runtime(fmtspec), j[key].get<double>());
}

void print_headline(const nlohmann::json& summary, const std::string& out) {
  const auto& r = summary["results"];
  fmt::print("arenite run: {} ({} grains) — {}\n", summary["test"]["type"].get<std::string>(),
             summary["specimen"]["grains"].get<std::size_t>(), r["stop_reason"].get<std::string>());
  if (summary["test"]["type"] == "vnotch") {  // lab_tests/vnotch.hpp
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
  std::fflush(stdout);
}

}  // namespace

nlohmann::json run(const RunRequest& o) {
  io::check_output_dir(o.out, "--out");  // before any work: a bad --out is found at once
  // one process per run directory, from the start: a second one is refused before it reads
  // its configuration (the lock removes the directory again if the run is refused early)
  const io::DirectoryLock lock(o.out, "run");
  auto overrides = o.overrides;
  if (!o.specimen_dir.empty())
    overrides.push_back("test.specimen_dir=" +
                        io::toml_quote(std::filesystem::absolute(o.specimen_dir).string()));
  if (!o.lab_curve.empty())
    overrides.push_back("test.lab_curve=" +
                        io::toml_quote(std::filesystem::absolute(o.lab_curve).string()));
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
  ro.specimen = o.specimen;
  auto summary = lab_tests::run_lab_test(inputs, ro);
  print_headline(summary, o.out);
  return summary;
}

nlohmann::json resume(const std::string& dir, int threads) {
  auto summary = lab_tests::resume_lab_test(dir, threads);
  print_headline(summary, dir);
  return summary;
}

}  // namespace arenite::commands
