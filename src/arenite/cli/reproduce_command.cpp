// cli/reproduce_command.cpp — `arenite reproduce [--quick] --out DIR [--jobs N] [--seeds N]
// [--grains N]
// [--specimen DIR] [--set sample.KEY=V ...] [--lab-curve CSV]`: the paper's study; the body
// is commands::reproduce (commands/reproduce.cpp), which the Python module calls too.
#include <memory>

#include "arenite/cli/commands.hpp"
#include "arenite/commands/commands.hpp"

namespace arenite::cli {

void register_reproduce_command(CLI::App& app, CommandRunner& runner) {
  auto opts = std::make_shared<commands::ReproduceRequest>();
  auto* sub = app.add_subcommand("reproduce",
                                 "The paper's study, as stated and calibrated: UCS, triaxial (5-20 "
                                 "MPa), Brazilian, K = 2.5 and K = 1");
  sub->add_flag("--quick", opts->quick, "coarse specimen (1000 grains; the default is 4000)");
  sub->add_option("--out", opts->out, "output directory")->required();
  sub->add_option("--jobs", opts->jobs, "runs at a time (separate processes, one thread each)")
      ->check(CLI::Range(1, 64));
  sub->add_option("--seeds", opts->seeds,
                  "specimens per run (seeds S, S+1, ... from sample.seed; default 3, 1 with "
                  "--quick): mean and SD")
      ->check(CLI::Range(1, 1000));
  sub->add_option("--grains", opts->grains, "specimen grain count (overrides --quick)")
      ->check(CLI::Range(50, 100000000));
  sub->add_option("--specimen", opts->specimen,
                  "use this saved specimen (arenite sample ... --out DIR) instead of building one")
      ->check(CLI::ExistingDirectory);
  sub->add_option("--set", opts->overrides,
                  "sample.KEY=VALUE for the specimen builder (repeatable)");
  sub->add_option("--lab-curve", opts->lab_curve,
                  "lab UCS CSV (axial_stress_mpa, axial_strain, lateral_strain) to overlay");
  sub->callback(
      [opts, &runner] { runner = [opts] { return commands::reproduce(*opts).exit_code; }; });
}

ARENITE_COMMAND(register_reproduce_command);

}  // namespace arenite::cli
