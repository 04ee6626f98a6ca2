// cli/check_command.cpp — `arenite check CONFIG.toml [--kind KIND] [--set k=v ...] [--print]`:
// validates a configuration exactly as the command that reads it would, without running
// anything or writing any file; the body is commands::check (commands/check.cpp), which the
// Python module calls too. Exit 0 and a one-line description when valid; exit 2 with every
// problem (file:line:col, allowed values) otherwise.
#include <memory>

#include "arenite/cli/commands.hpp"
#include "arenite/commands/commands.hpp"
#include "arenite/io/errors.hpp"

namespace arenite::cli {

void register_check_command(CLI::App& app, CommandRunner& runner) {
  auto opts = std::make_shared<commands::CheckRequest>();
  auto* sub = app.add_subcommand(
      "check", "Validate a configuration (run, sample or lab) without running anything");
  sub->add_option("config", opts->config, "configuration TOML")->required();
  sub->add_option("--kind", opts->kind,
                  "which command's configuration (default: told by its sections)")
      ->check(CLI::IsMember({"auto", "run", "sample", "lab", "material", "calibrate"}));
  sub->add_option("--set", opts->overrides,
                  "override section.key=value (repeatable), validated the same way");
  sub->add_flag("--print", opts->print, "also print the effective configuration");
  sub->callback([opts, &runner] {
    runner = [opts] {
      commands::check(*opts);
      return kExitOk;
    };
  });
}

ARENITE_COMMAND(register_check_command);

}  // namespace arenite::cli
