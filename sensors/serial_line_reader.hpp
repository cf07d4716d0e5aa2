// SPDX-License-Identifier: MIT
#pragma once
// Lines of text from a serial instrument (a total-field magnetometer's one-reading-per-line output): the port
// opened exclusively (TIOCEXCL and an advisory lock, so a second harness cannot steal readings), raw 8N1 at the
// given baud, each line read with a timeout. Failures are hh::HardwareError naming the device and what failed.
#include <string>

namespace hh::sensors {

struct SerialLineSettings {
  std::string device;    // "/dev/ttyUSB1"
  int baud = 9600;       // one of the standard rates 1200 .. 230400
  double timeout_s = 3;  // for one whole line
  int max_line_bytes = 4096;
};

class SerialLineReader {
 public:
  explicit SerialLineReader(SerialLineSettings settings);
  ~SerialLineReader();
  SerialLineReader(const SerialLineReader&) = delete;
  SerialLineReader& operator=(const SerialLineReader&) = delete;

  // The next line without its "\r\n" (or "\n"). Blank lines are skipped.
  [[nodiscard]] std::string read_line();
  // Drops what the instrument sent before now (readings taken before a set point settled).
  void discard_pending();
  [[nodiscard]] const SerialLineSettings& settings() const { return settings_; }

 private:
  SerialLineSettings settings_;
  int fd_ = -1;
  std::string buffer_;
};

// The termios speed constant of a baud rate; hh::InputError for a rate that is not a standard one.
[[nodiscard]] unsigned serial_speed(int baud);

}  // namespace hh::sensors
