// io/errors.hpp — the error kinds every stage throws, and the exit codes the CLI maps them to.
//   InputError       bad user input (config, CSV, checkpoint, CLI value): exit code 2,
//                    raised before any work starts or any output file is created.
//   InstabilityError the simulation became numerically unstable: exit code 3.
//   InterruptedError a run stopped on SIGINT/SIGTERM after writing a checkpoint:
//                    exit code 128 + signal (130 for SIGINT, 143 for SIGTERM).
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

/// A run stopped on request (SIGINT/SIGTERM) after saving its state; the message says
/// where the checkpoint is and how to resume.
class InterruptedError : public std::runtime_error {
 public:
  InterruptedError(int signal_number, const std::string& what)
      : std::runtime_error(what), signal_(signal_number) {}
  int signal_number() const { return signal_; }
  int exit_code() const { return 128 + signal_; }

 private:
  int signal_;
};

}  // namespace arenite
