// SPDX-License-Identifier: MIT
#pragma once
// Lines of text from a serial instrument (a total-field magnetometer's one-reading-per-line output): the port
// opened exclusively (TIOCEXCL and an advisory lock, so a second harness cannot steal readings), raw 8N1 at the
// given baud, each line read with a timeout and stamped with the moment its end arrived. Failures are
// hh::HardwareError naming the device and what failed.
//
// Whole lines only: what arrives before the first line end after the port is opened, and after a
// discard_pending() that found a line half read, may be the tail of a line whose head was never seen (at 5 Hz a
// quality field "99" came back as a line, and was averaged as 99 nT); it is dropped up to the next line end.
// A line longer than max_line_bytes is refused (a wrong baud rate gives noise without line ends).
#include <chrono>
#include <deque>
#include <functional>
#include <optional>
#include <string>

#include "sensors/line_splitter.hpp"

namespace hh::sensors {

struct SerialLineSettings {
  std::string device;    // "/dev/ttyUSB1"
  int baud = 9600;       // one of the standard rates 1200 .. 230400
  double timeout_s = 3;  // for one whole line
  int max_line_bytes = 512;
};

class SerialLineReader {
 public:
  explicit SerialLineReader(SerialLineSettings settings);
  ~SerialLineReader();
  SerialLineReader(const SerialLineReader&) = delete;
  SerialLineReader& operator=(const SerialLineReader&) = delete;

  // The next non-blank line, or std::nullopt when `wait_s` passes first or `cancelled` (asked every 50 ms at
  // most) returns true. hh::HardwareError for a hang-up, a read error or a line over max_line_bytes.
  [[nodiscard]] std::optional<TimedLine> next_line(double wait_s, const std::function<bool()>& cancelled = {});
  // The next non-blank line within timeout_s: hh::HardwareError when none comes, hh::StopRequested when a stop
  // is requested (common/stop_signal) while it waits.
  [[nodiscard]] std::string read_line();
  // Drops what the instrument sent before now (readings taken before a set point settled), and the rest of a
  // line it finds half read.
  void discard_pending();
  [[nodiscard]] const SerialLineSettings& settings() const { return settings_; }

 private:
  // Reads what is there without waiting; false at once when nothing was.
  bool read_available();

  SerialLineSettings settings_;
  int fd_ = -1;
  LineSplitter splitter_;        // starts dropping: what precedes the first line end may be a tail
  std::deque<TimedLine> lines_;  // complete lines not yet returned
};

// The termios speed constant of a baud rate; hh::InputError for a rate that is not a standard one.
[[nodiscard]] unsigned serial_speed(int baud);

}  // namespace hh::sensors
