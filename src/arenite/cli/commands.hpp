// cli/commands.hpp — the `arenite` subcommands. Each register_* function adds one
// subcommand to the app; when the user picks it, its parse callback stores in `runner`
// the work to do, which main() runs inside the error-to-exit-code mapping.
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace arenite::cli {

using CommandRunner = std::function<int()>;

void register_bench_command(CLI::App& app, CommandRunner& runner);
void register_lab_command(CLI::App& app, CommandRunner& runner);

}  // namespace arenite::cli
