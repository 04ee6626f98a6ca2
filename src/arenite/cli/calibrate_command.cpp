// cli/calibrate_command.cpp — `arenite calibrate CALIB.toml --out DIR [--set section.key=value
// ...]`: calibrates the free material parameters to lab targets; the body is
// commands::calibrate (commands/calibrate.cpp), which the Python module calls too. Exit 0
// converged, 4 conflicting targets (named on stderr), 5 not converged.
#include <memory>

#include "arenite/cli/commands.hpp"
#include "arenite/commands/commands.hpp"

namespace arenite::cli {

void register_calibrate_command(CLI::App& app, CommandRunner& runner) {
  auto opts = std::make_shared<commands::CalibrateRequest>();
  auto* sub = app.add_subcommand(
      "calibrate",
      "Calibrate the unmeasurable material parameters to lab targets (UCS, E, nu, triaxial peaks)");
  sub->add_option("config", opts->file, "calibration file (CALIB.toml)")->required();
  sub->add_option("--out", opts->out, "output directory")->required();
  sub->add_option("--set", opts->overrides,
                  "override a CALIB.toml key: section.key=value (repeatable)");
  sub->callback(
      [opts, &runner] { runner = [opts] { return commands::calibrate(*opts).exit_code; }; });
}

ARENITE_COMMAND(register_calibrate_command);

}  // namespace arenite::cli
