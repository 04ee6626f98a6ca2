// cli/main.cpp — the `arenite` command: parses the subcommand, runs it, and maps errors
// to exit codes (io/errors.hpp): 2 bad input, 3 numerical instability, 128 + signal when
// interrupted (after a checkpoint), 1 anything else. It chooses the OpenMP wait policy
// before the OpenMP runtime starts (see choose_omp_wait_policy).
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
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

namespace {

/// The OpenMP wait policy of every arenite process: idle threads sleep at once
/// (`passive`) instead of spinning between parallel loops. Measured (docs/performance.md,
/// "Two threads on real runs"; clumped bench, 4 000 grains, two threads): on an idle
/// 2-core machine it costs 2–5 % against spinning (2.11–2.15 s against 2.05 s); with one
/// other job running, the two threads take 3.94 s passive — as long as one thread alone —,
/// 5.41 s spinning 10 000 rounds (GOMP_SPINCOUNT) and 6.87 s spinning always (active). GNU
/// OpenMP reads OMP_WAIT_POLICY once, when it loads, so the process sets it and executes
/// itself again; a policy the user set (OMP_WAIT_POLICY or GOMP_SPINCOUNT) is kept, and
/// summary.json reports it (performance.omp_wait_policy).
constexpr const char* kOmpWaitPolicy = "passive";

void choose_omp_wait_policy(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr || std::getenv("GOMP_SPINCOUNT") != nullptr) return;
  if (setenv("OMP_WAIT_POLICY", kOmpWaitPolicy, 1) != 0) return;
  execv("/proc/self/exe", argv);
  // not executable again (no /proc): the runtime's default policy, same results
}

}  // namespace

int main(int argc, char** argv) {
  choose_omp_wait_policy(argv);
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
