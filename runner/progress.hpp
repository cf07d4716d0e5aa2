// SPDX-License-Identifier: MIT
#pragma once
// Campaign progress on standard error: a bar redrawn in place on a terminal (set point i/n, elapsed, ETA),
// plain lines (every 10 % or 10 s) otherwise, so logs stay readable.
#include <chrono>
#include <cstdio>
#include <string>

namespace hh::runner {

class Progress {
 public:
  // `out` nullptr: no bar; warnings still go to `warnings`.
  Progress(int total, int done, std::FILE* out = stderr, std::FILE* warnings = stderr);
  // `done` set points are committed.
  void update(int done);
  // A warning as it happens (a frozen sensor, a retry storm, a settle timeout): printed above the bar, which
  // is redrawn under it; a plain line otherwise. Printed even when the bar is off (--quiet keeps warnings).
  void warn(const std::string& message);
  // Ends the bar line.
  void finish(const std::string& message);

 private:
  std::FILE* out_;
  std::FILE* warn_out_;
  bool tty_;
  std::string bar_;  // the bar as last drawn ("" before the first update)
  int total_, first_;
  std::chrono::steady_clock::time_point start_, last_line_;
  int last_decile_ = -1;
};

// "1:05:09" / "4:07" / "12 s"
[[nodiscard]] std::string format_duration(double seconds);

}  // namespace hh::runner
