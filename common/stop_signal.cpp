// SPDX-License-Identifier: MIT
#include "common/stop_signal.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <ctime>
#include <mutex>

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include "common/errors.hpp"

namespace hh::stop_signal {
namespace {
// An atomic, not a volatile sig_atomic_t: the signal may be handled on any thread of the process (the
// simulator's server thread, the CSV reader's), and request() is called from other threads; a volatile gives
// no ordering between threads (ThreadSanitizer reported the race). A lock-free atomic is safe in a handler.
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);
// The self-pipe: once a stop is requested its read end stays readable (nobody drains it but reset()), so every
// waiter in every thread wakes, also one that starts waiting after the signal arrived.
int g_pipe[2] = {-1, -1};
std::once_flag g_pipe_once;

void ensure_pipe() {
  std::call_once(g_pipe_once, [] {
    if (pipe2(g_pipe, O_NONBLOCK | O_CLOEXEC) != 0) g_pipe[0] = g_pipe[1] = -1;  // waits then poll the flag
  });
}

void wake_waiters() {
  const int saved = errno;
  if (g_pipe[1] >= 0) {
    const char byte = 1;
    [[maybe_unused]] const ssize_t n = write(g_pipe[1], &byte, 1);  // a full pipe is already readable
  }
  errno = saved;
}

extern "C" void on_signal(int sig) {
  g_signal = sig;
  wake_waiters();
}

double steady_now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

void install() {
  ensure_pipe();
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: blocking calls return EINTR so the flag is seen promptly
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &action, nullptr);
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  sigaction(SIGPIPE, &ignore, nullptr);
}

bool requested() { return g_signal != 0; }
int signal_number() { return g_signal; }

void request(int signal) {
  ensure_pipe();
  g_signal = signal;
  wake_waiters();
}

void reset() {
  ensure_pipe();
  g_signal = 0;
  char buffer[64];
  if (g_pipe[0] >= 0)
    while (read(g_pipe[0], buffer, sizeof buffer) > 0) {
    }
}

void throw_if_requested() {
  if (g_signal != 0) throw StopRequested(g_signal);
}

bool wait_for_s(double dt_s) {
  if (requested()) return false;
  if (!(dt_s > 0)) return true;
  ensure_pipe();
  const double deadline = steady_now_s() + dt_s;
  for (;;) {
    if (requested()) return false;
    const double left = deadline - steady_now_s();
    if (!(left > 0)) return true;
    // At most an hour per call: any dt_s fits a timespec, and a huge one simply waits for the stop request.
    const double chunk = std::min(left, 3600.0);
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(chunk);
    ts.tv_nsec = static_cast<long>((chunk - static_cast<double>(ts.tv_sec)) * 1e9);
    pollfd fd{g_pipe[0], POLLIN, 0};
    // EINTR (a signal) and a readable pipe (a stop request) both end the call; the loop decides what it meant.
    if (g_pipe[0] >= 0)
      (void)ppoll(&fd, 1, &ts, nullptr);
    else
      (void)nanosleep(&ts, nullptr);
  }
}

}  // namespace hh::stop_signal
