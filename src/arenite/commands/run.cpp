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

void print_headline(const nlohmann::json& summary, const std::string& out) {
  const auto& r = summary["results"];
  fmt::print("arenite run: {} ({} grains) — {}\n", summary["test"]["type"].get<std::string>(),
             summary["specimen"]["grains"].get<std::size_t>(), r["stop_reason"].get<std::string>());
  // the test's own headline (LabTestReport::headline, lab_tests/lab_test.hpp)
  if (const auto h = summary.value("headline", std::string()); !h.empty()) fmt::print("  {}\n", h);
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
