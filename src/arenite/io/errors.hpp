// io/errors.hpp — the error kinds every stage throws, and the exit codes the CLI maps them to.
//   InputError       bad user input (config, CSV, checkpoint, CLI value): exit code 2,
//                    raised before any work starts or any output file is created.
//   InstabilityError the simulation became numerically unstable: exit code 3.
//   std::invalid_argument  a library function was called with an impossible value
//                    (negative radius, zero mass): a programming error, exit code 1.
#pragma once

#include <stdexcept>
#include <string>

namespace arenite {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitUnstable = 3;
inline constexpr int kExitInterrupted = 130;

/// Bad input from the user. The message names the file, line/row and column where it can,
/// and the allowed values.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The time integration became unstable; the message names the cause and the remedy.
class InstabilityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace arenite
