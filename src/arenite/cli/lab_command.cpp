// cli/lab_command.cpp — `arenite lab LAB.toml --out DIR [--set section.key=value ...]`:
// reduces lab data into lab-summary.json, lab-report.md and material.toml; the body is
// commands::lab (commands/lab.cpp), which the Python module calls too.
#include <memory>

#include "arenite/cli/commands.hpp"
#include "arenite/commands/commands.hpp"
#include "arenite/io/errors.hpp"

namespace arenite::cli {

void register_lab_command(CLI::App& app, CommandRunner& runner) {
  auto opts = std::make_shared<commands::LabRequest>();
  CLI::App* cmd = app.add_subcommand(
      "lab",
      "Reduce lab data (ultrasound, photo-stress, petrophysics, ISRM curves, Mohr-Coulomb) into "
      "lab-summary.json, lab-report.md and a material.toml for `arenite run`");
  cmd->add_option("lab_file", opts->lab_file,
                  "lab-data file (LAB.toml); CSV paths in it are relative to it")
      ->required();
  cmd->add_option("--out,-o", opts->out_dir, "output directory (created)")->required();
  cmd->add_option("--set", opts->overrides,
                  "override a LAB.toml value, e.g. --set photo_stress.fit_intercept=false "
                  "(repeat for several)")
      ->allow_extra_args(false);
  cmd->callback([opts, &runner] {
    runner = [opts] {
      commands::lab(*opts);
      return kExitOk;
    };
  });
}

ARENITE_COMMAND(register_lab_command);

}  // namespace arenite::cli
