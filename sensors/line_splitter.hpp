// SPDX-License-Identifier: MIT
#pragma once
// An instrument's byte stream cut into lines, as SerialLineReader receives it: "\n" ends a line, a trailing "\r"
// and blanks are dropped, blank lines skipped; the bytes before the first line end after a (re)start may be the
// tail of a line whose head was never seen and are dropped with that line end; a line longer than the bound is
// refused. Pure (no I/O), so that it can be fuzzed (fuzz/scalar_line_fuzz.cpp).
#include <chrono>
#include <cstddef>
#include <deque>
#include <string>
#include <string_view>

namespace hh::sensors {

struct TimedLine {
  std::string text;                           // without its "\r\n" (or "\n") and trailing blanks
  std::chrono::steady_clock::time_point end;  // when its line end arrived
};

class LineSplitter {
 public:
  explicit LineSplitter(std::size_t max_line_bytes) : max_line_bytes_(max_line_bytes) {}
  // Takes `bytes` received at `when`; complete lines go to `lines`. False when a line (or a tail) grew past
  // max_line_bytes without a line end: the bytes after it are not taken.
  bool take(std::string_view bytes, std::chrono::steady_clock::time_point when, std::deque<TimedLine>& lines);
  // The bytes up to the next line end are a tail: dropped (when a line was found half received, or at open).
  void drop_to_line_end() {
    dropping_ = true;
    partial_.clear();
  }
  // Whether a line has begun and not ended.
  [[nodiscard]] bool mid_line() const { return !partial_.empty(); }
  [[nodiscard]] std::size_t max_line_bytes() const { return max_line_bytes_; }

 private:
  std::size_t max_line_bytes_;
  std::string partial_;
  bool dropping_ = true;
};

}  // namespace hh::sensors
