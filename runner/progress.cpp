// SPDX-License-Identifier: MIT
#include "runner/progress.hpp"

#include <cmath>

#include <fmt/format.h>
#include <unistd.h>

#include "common/diagnostic_output.hpp"

namespace hh::runner {

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const auto total = static_cast<long>(std::lround(s));
  if (total < 60) return fmt::format("{} s", total);
  if (total < 3600) return fmt::format("{}:{:02}", total / 60, total % 60);
  return fmt::format("{}:{:02}:{:02}", total / 3600, total / 60 % 60, total % 60);
}

Progress::Progress(int total, int done, std::FILE* out, std::FILE* warnings)
    : out_(out),
      warn_out_(warnings),
      tty_(out && isatty(fileno(out)) != 0),
      total_(total),
      first_(done),
      start_(std::chrono::steady_clock::now()),
      last_line_(start_) {}

void Progress::update(int done) {
  if (!out_) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const int fresh = done - first_;
  const double eta = fresh > 0 ? elapsed / fresh * (total_ - done) : NAN;
  const double fraction = total_ > 0 ? static_cast<double>(done) / total_ : 1.0;
  if (tty_) {
    constexpr int width = 30;
    const int filled = static_cast<int>(fraction * width);
    bar_ = fmt::format("[{}{}] set point {}/{}  elapsed {}  ETA {}   ",
                       std::string(static_cast<std::size_t>(filled), '#'),
                       std::string(static_cast<std::size_t>(width - filled), '.'), done, total_,
                       format_duration(elapsed), format_duration(eta));
    diag::print(out_, "\r{}", bar_);
    return;
  }
  const int decile = static_cast<int>(fraction * 10);
  if (decile != last_decile_ || now - last_line_ > std::chrono::seconds(10) || done == total_) {
    diag::print(out_, "set point {}/{} ({:.0f} %), elapsed {}, ETA {}\n", done, total_, 100 * fraction,
                format_duration(elapsed), format_duration(eta));
    last_decile_ = decile;
    last_line_ = now;
  }
}

void Progress::warn(const std::string& message) {
  if (!warn_out_) return;
  // On a terminal: clear the bar's line, print the warning, draw the bar again below it.
  const bool redraw = tty_ && warn_out_ == out_ && !bar_.empty();
  diag::print(warn_out_, "{}warning: {}\n{}", redraw ? "\r\033[K" : "", message, redraw ? bar_ : "");
}

void Progress::finish(const std::string& message) {
  if (!out_) return;
  diag::print(out_, "{}{}\n", tty_ ? "\n" : "", message);
}

}  // namespace hh::runner
