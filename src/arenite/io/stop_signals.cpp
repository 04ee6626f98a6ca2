// io/stop_signals.cpp — see stop_signals.hpp.
#include "arenite/io/stop_signals.hpp"

namespace arenite::io {
namespace {

volatile std::sig_atomic_t g_pending = 0;

extern "C" void on_stop_signal(int sig) {
  if (g_pending == sig) {  // second time: do what the user asked for, now
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_pending = sig;
}

}  // namespace

StopSignalGuard::StopSignalGuard() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, &previous_int_);
  sigaction(SIGTERM, &sa, &previous_term_);
}

StopSignalGuard::~StopSignalGuard() {
  sigaction(SIGINT, &previous_int_, nullptr);
  sigaction(SIGTERM, &previous_term_, nullptr);
}

int pending_stop_signal() {
  return static_cast<int>(g_pending);
}
void clear_stop_signal() {
  g_pending = 0;
}

}  // namespace arenite::io
