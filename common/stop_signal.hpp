// SPDX-License-Identifier: MIT
#pragma once
// One process-wide "please stop" flag, set by SIGINT, SIGTERM and SIGHUP (a closed terminal or a dropped ssh
// session is a request to stop, not a reason to die with the coils on). Long operations poll it and unwind
// through the cage's safe stop; the signal handler only sets the flag and writes one byte to a self-pipe, so
// that a wait in progress (wait_for_s) wakes at once instead of sleeping out its interval. SIGPIPE is ignored:
// a reader that went away (`harness ... | head`) makes the write fail with EPIPE instead of killing us.
namespace hh::stop_signal {

// Installs the SIGINT, SIGTERM and SIGHUP handlers and ignores SIGPIPE (idempotent).
void install();
// True once a signal arrived (or request() was called).
[[nodiscard]] bool requested();
// The signal that arrived (SIGINT, SIGTERM, SIGHUP), or 0.
[[nodiscard]] int signal_number();
// For tests and for programmatic aborts: behave as if `signal` had arrived (wakes every wait_for_s).
void request(int signal);
// Clears the flag (tests only).
void reset();
// Throws hh::StopRequested if a stop was requested.
void throw_if_requested();
// Waits dt_s seconds of steady time, or less when a stop is requested before or during the wait. Returns
// false when the wait ended because of a stop request. Any dt_s is safe (1e300 waits until a stop request).
bool wait_for_s(double dt_s);

}  // namespace hh::stop_signal
