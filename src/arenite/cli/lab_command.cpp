// cli/lab_command.cpp — `arenite lab LAB.toml --out DIR [--set section.key=value ...]`.
//
// Promise: reads and validates the lab-data file and every CSV it names, runs every
// reduction, and only then writes DIR/lab-summary.json, DIR/lab-report.md (with PNG plots),
// DIR/psa-steps.csv and DIR/material.toml (ready for `arenite run`). Any bad input is an
// InputError (exit code 2) raised before DIR is created, so nothing is left behind.
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "arenite/cli/commands.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/io/output_dir.hpp"
#include "arenite/lab/lab_config.hpp"
#include "arenite/lab/lab_reduction.hpp"
#include "arenite/lab/lab_report.hpp"

namespace arenite::cli {

void register_lab_command(CLI::App& app, CommandRunner& runner) {
  struct Options {
    std::string lab_file;
    std::string out_dir;
    std::vector<std::string> overrides;
  };
  auto opts = std::make_shared<Options>();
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
      io::check_output_dir(opts->out_dir, "--out");  // before any work
      // Everything is read, validated and reduced in memory first ...
      const lab::LabInput input = lab::read_lab_input(opts->lab_file, opts->overrides);
      const lab::LabResults results = lab::reduce_lab(input);
      // ... and only then written.
      lab::write_lab_outputs(results, opts->out_dir);
      std::cout << fmt::format(
          "arenite lab: wrote {}/{{lab-summary.json, lab-report.md, "
          "material.toml}}; material stiffness ratio K = {:.3f} ({})\n",
          opts->out_dir, results.stiffness_ratio.value, results.stiffness_ratio.description);
      for (const auto& n : results.notes) std::cout << "note: " << n << '\n';
      return kExitOk;
    };
  });
}

ARENITE_COMMAND(register_lab_command);

}  // namespace arenite::cli
