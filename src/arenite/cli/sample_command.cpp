// cli/sample_command.cpp — `arenite sample CONFIG.toml --out DIR [--set k=v ...] [--threads N]
// [--force] [--no-skeleton-check]`: builds a specimen and saves it; the body is
// commands::sample (commands/sample.cpp), which the Python module calls too.
#include <memory>

#include "arenite/cli/commands.hpp"
#include "arenite/commands/commands.hpp"

namespace arenite::cli {

void register_sample_command(CLI::App& app, CommandRunner& runner) {
  auto opts = std::make_shared<commands::SampleRequest>();
  auto* sub = app.add_subcommand("sample", "Build a bonded specimen and save it for the lab tests");
  sub->add_option("config", opts->config, "configuration TOML ([material], [sample], [engine])")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--out,-o", opts->out_dir, "output directory (created)")->required();
  sub->add_option("--set", opts->overrides, "override section.key=value (repeatable)");
  sub->add_option("--threads", opts->threads, "OpenMP threads")->check(CLI::Range(1, 1024));
  sub->add_flag("--force", opts->force, "build even if the estimated memory exceeds this machine");
  sub->add_flag("--no-skeleton-check{false}", opts->skeleton_check,
                "skip the uncemented-skeleton check on a 400-grain proxy");
  sub->callback([opts, &runner] {
    runner = [opts] {
      commands::sample(*opts);
      return 0;
    };
  });
}

ARENITE_COMMAND(register_sample_command);

}  // namespace arenite::cli
