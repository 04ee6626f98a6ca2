// io/stop_signals.hpp — SIGINT/SIGTERM as a polite request to stop a long run.
//
// Promise: while a StopSignalGuard lives, SIGINT and SIGTERM do not kill the process; they
// set a flag that pending_stop_signal() returns (the signal number, 0 if none), so the run
// loop can finish its current step, write a checkpoint and exit. A second signal of the
// same kind while the first is pending restores the default action and re-raises it (a
// user pressing Ctrl-C twice means "now"). The destructor restores the previous handlers.
// Only async-signal-safe operations happen in the handler.
#pragma once

#include <csignal>

namespace arenite::io {

class StopSignalGuard {
 public:
  StopSignalGuard();
  ~StopSignalGuard();
  StopSignalGuard(const StopSignalGuard&) = delete;
  StopSignalGuard& operator=(const StopSignalGuard&) = delete;

 private:
  struct sigaction previous_int_ {
  }, previous_term_{};
};

/// The signal that asked to stop (SIGINT or SIGTERM), or 0.
int pending_stop_signal();
/// Forgets a pending request (tests).
void clear_stop_signal();

}  // namespace arenite::io
