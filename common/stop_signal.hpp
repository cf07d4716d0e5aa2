#pragma once
// One process-wide "please stop" flag, set by SIGINT/SIGTERM. Long operations poll it and unwind through
// the cage's safe stop; nothing is done inside the signal handler but setting the flag.
namespace hh::stop_signal {

// Installs the SIGINT and SIGTERM handlers (idempotent).
void install();
// True once a signal arrived (or request() was called).
[[nodiscard]] bool requested();
// The signal that arrived (SIGINT, SIGTERM), or 0.
[[nodiscard]] int signal_number();
// For tests and for programmatic aborts: behave as if `signal` had arrived.
void request(int signal);
// Clears the flag (tests only).
void reset();
// Throws hh::StopRequested if a stop was requested.
void throw_if_requested();

}  // namespace hh::stop_signal
