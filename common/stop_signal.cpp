#include "common/stop_signal.hpp"

#include <csignal>

#include "common/errors.hpp"

namespace hh::stop_signal {
namespace {
volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_signal(int sig) { g_signal = sig; }
}  // namespace

void install() {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: blocking waits return EINTR so the flag is seen promptly
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool requested() { return g_signal != 0; }
int signal_number() { return g_signal; }
void request(int signal) { g_signal = signal; }
void reset() { g_signal = 0; }

void throw_if_requested() {
  if (g_signal != 0) throw StopRequested(g_signal);
}

}  // namespace hh::stop_signal
