// cli/main.cpp — the `arenite` command: parses the subcommand, runs it, and maps errors
// to exit codes (io/errors.hpp): 2 bad input, 3 numerical instability, 128 + signal when
// interrupted (after a checkpoint), 1 anything else.
#include <cstdio>
#include <exception>
#include <iostream>
#include <new>

#include "arenite/cli/commands.hpp"
#include "arenite/io/errors.hpp"

namespace arenite::cli {
std::vector<CommandRegistrar>& command_registry() {
  static std::vector<CommandRegistrar> registry;
  return registry;
}
}  // namespace arenite::cli

int main(int argc, char** argv) {
  CLI::App app{"Arenite — bonded-particle DEM laboratory for cemented granular rock"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("arenite ") + ARENITE_VERSION);

  arenite::cli::CommandRunner runner;
  for (auto registrar : arenite::cli::command_registry()) registrar(app, runner);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return arenite::kExitBadInput;
  } catch (const arenite::InputError& e) {
    std::cerr << "arenite: error: " << e.what() << '\n';
    return arenite::kExitBadInput;
  }
  if (!runner) return arenite::kExitFailure;
  try {
    return runner();
  } catch (const arenite::InputError& e) {
    std::cerr << "arenite: error: " << e.what() << '\n';
    return arenite::kExitBadInput;
  } catch (const arenite::InstabilityError& e) {
    std::cerr << "arenite: simulation unstable: " << e.what() << '\n';
    return arenite::kExitUnstable;
  } catch (const arenite::InterruptedError& e) {
    std::cerr << "\narenite: " << e.what() << '\n';
    return e.exit_code();
  } catch (const std::bad_alloc&) {
    std::cerr << "arenite: failed: out of memory: this needs more memory than the machine "
                 "could give (fewer grains, fewer threads, or a machine with more memory)\n";
    return arenite::kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << "arenite: failed: " << e.what() << '\n';
    return arenite::kExitFailure;
  }
}
