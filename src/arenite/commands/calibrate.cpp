// commands/calibrate.cpp — `arenite calibrate CALIB.toml --out DIR [--set section.key=value
// ...]`: calibrates the free material parameters to lab targets (calibrate/calibration.hpp).
// CALIB.toml, the material file and the base run configs are validated first: bad input
// exits 2 and DIR is not created. The runs are `arenite run` processes of
// request.executable (this executable when empty). Exit 0 converged, 4 conflicting targets (named
// on stderr), 5 not converged.
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "arenite/calibrate/calibration.hpp"
#include "arenite/calibrate/simulation_runner.hpp"
#include "arenite/commands/commands.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/io/output_dir.hpp"

namespace arenite::commands {

CommandResult calibrate(const CalibrateRequest& o) {
  namespace fs = std::filesystem;
  io::check_output_dir(o.out, "--out");                              // before any work
  const auto in = calibrate::read_calibration(o.file, o.overrides);  // throws before DIR exists
  const int code = calibrate::run_calibration(
      in, o.out, o.executable.empty() ? calibrate::self_executable() : o.executable);
  std::ifstream f(fs::path(o.out) / "calibration.json");
  const auto j = nlohmann::json::parse(f);
  fmt::print("arenite calibrate: {} after {} simulation(s) — {}\n", j["status"].get<std::string>(),
             j["simulations"].get<std::size_t>(), j["message"].get<std::string>());
  if (j.contains("final_errors"))
    for (const auto& [k, v] : j["final_errors"].items())
      fmt::print("  {}: {} ({})\n", k,
                 j["final_values"][k].is_null()
                     ? "n/a"
                     : fmt::format("{:.4g}", j["final_values"][k].get<double>()),
                 v.is_null() ? "n/a" : fmt::format("{:+.2f} %", 100 * v.get<double>()));
  if (code == calibrate::kExitConflictingTargets)
    std::fprintf(stderr, "arenite calibrate: conflicting targets: %s\n",
                 j["linear_analysis"]["description"].get<std::string>().c_str());
  for (const auto& v : j["verification"])
    fmt::print("  re-run of material.toml: {} = {} ({})\n", v["target"].get<std::string>(),
               v["value"].is_null() ? "n/a" : fmt::format("{:.4g}", v["value"].get<double>()),
               v["relative_error"].is_null()
                   ? "n/a"
                   : fmt::format("{:+.2f} %", 100 * v["relative_error"].get<double>()));
  fmt::print(
      "  outputs in {} (material.toml, calibration.json, iterations.csv, report.md, plots/)\n",
      o.out);
  std::fflush(stdout);
  return {code, j};
}

}  // namespace arenite::commands
