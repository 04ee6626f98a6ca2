// cli/run_command.cpp — `arenite run CONFIG.toml --out DIR [--threads N]
// [--set section.key=value ...] [--specimen DIR] [--lab-curve CSV]
// [--force] [--overwrite]`: one virtual lab test (UCS, triaxial or V-notch) end to end;
// `arenite resume DIR [--threads N]` continues a run from its newest valid checkpoint. The
// bodies are commands::run and commands::resume (commands/run.cpp), which the Python module
// calls too.
#include <memory>
#include <string>

#include "arenite/cli/commands.hpp"
#include "arenite/commands/commands.hpp"

namespace arenite::cli {

void register_run_command(CLI::App& app, CommandRunner& runner) {
  auto opts = std::make_shared<commands::RunRequest>();
  auto* sub =
      app.add_subcommand("run", "Run a virtual lab test (UCS or triaxial) from a TOML config");
  sub->add_option("config", opts->config, "run configuration (TOML)")->required();
  sub->add_option("--out", opts->out, "output directory")->required();
  sub->add_option("--threads", opts->threads, "OpenMP threads")->check(CLI::Range(1, 1024));
  sub->add_option("--set", opts->overrides,
                  "override a config key: section.key=value (repeatable)");
  sub->add_option("--specimen", opts->specimen_dir,
                  "use this saved specimen directory instead of building one");
  sub->add_option("--lab-curve", opts->lab_curve,
                  "lab CSV (axial_stress_mpa, axial_strain, lateral_strain) to overlay");
  sub->add_flag("--force", opts->force,
                "run even if the estimated memory or disk exceeds this machine");
  sub->add_flag("--overwrite", opts->overwrite,
                "--out may hold a previous run: remove its files first (else it is refused)");
  sub->callback([opts, &runner] {
    runner = [opts] {
      commands::run(*opts);
      return 0;
    };
  });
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
  sub->callback([dir, threads, &runner] {
    runner = [dir, threads] {
      commands::resume(*dir, *threads);
      return 0;
    };
  });
}

ARENITE_COMMAND(register_run_command);
ARENITE_COMMAND(register_resume_command);

}  // namespace arenite::cli
