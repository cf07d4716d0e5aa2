// SPDX-License-Identifier: MIT
#pragma once
// The harness's documented exit codes (README.md, "Exit codes"). Other tools depend on them: never renumber.
namespace hh::exit_code {

inline constexpr int ok = 0;
inline constexpr int failure = 1;         // anything not listed below (a bug, an unexpected system error)
inline constexpr int bad_input = 2;       // usage, or an input file/key/value missing or malformed
inline constexpr int undetermined = 3;    // the data do not determine a calibration (calibrate, analysis)
inline constexpr int hardware = 4;        // a device or bus failed; the safe stop has run
inline constexpr int verdict_failed = 5;  // a campaign finished and its report was written, but a check failed
// Interrupted by a signal after the safe stop: 128 + signal number (130 SIGINT, 143 SIGTERM), as shells do.
inline constexpr int signal_base = 128;

}  // namespace hh::exit_code
