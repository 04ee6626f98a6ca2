// cli/commands.hpp — the `arenite` subcommands. Each command lives in its own file
// cli/<name>_command.cpp and registers itself with ARENITE_COMMAND(register_fn): the
// function adds one subcommand to the app; when the user picks it, its parse callback
// stores in `runner` the work to do, which main() runs inside the error-to-exit-code
// mapping (io/errors.hpp). Adding a command never touches main.cpp.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <vector>

namespace arenite::cli {

using CommandRunner = std::function<int()>;
using CommandRegistrar = void (*)(CLI::App& app, CommandRunner& runner);

/// Every registered command, in link order.
std::vector<CommandRegistrar>& command_registry();

struct CommandRegistration {
  explicit CommandRegistration(CommandRegistrar fn) { command_registry().push_back(fn); }
};

}  // namespace arenite::cli

#define ARENITE_COMMAND(fn)                                                            \
  static const ::arenite::cli::CommandRegistration arenite_command_registration_##fn { \
    fn                                                                                 \
  }
