// SPDX-License-Identifier: MIT
#include "sensors/line_splitter.hpp"

namespace hh::sensors {

bool LineSplitter::take(std::string_view bytes, std::chrono::steady_clock::time_point when,
                        std::deque<TimedLine>& lines) {
  for (const char c : bytes) {
    if (c != '\n') {
      // A tail counts against the bound too: noise at the wrong baud rate has no line ends at all.
      if (partial_.size() >= max_line_bytes_) return false;
      partial_ += c;
      continue;
    }
    std::string line;
    line.swap(partial_);
    if (dropping_) {  // the tail ends here: the next byte begins a line
      dropping_ = false;
      continue;
    }
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.pop_back();
    if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back({std::move(line), when});
  }
  return true;
}

}  // namespace hh::sensors
