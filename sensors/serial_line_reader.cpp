// SPDX-License-Identifier: MIT
#include "sensors/serial_line_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include "common/errors.hpp"
#include "common/stop_signal.hpp"

namespace hh::sensors {
namespace {

using Clock = std::chrono::steady_clock;

std::string errno_text() { return std::strerror(errno); }

}  // namespace

unsigned serial_speed(int baud) {
  switch (baud) {
    case 1200:
      return B1200;
    case 2400:
      return B2400;
    case 4800:
      return B4800;
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    default:
      throw InputError(
          fmt::format("baud {}: not a standard serial rate (1200, 2400, 4800, 9600, 19200, 38400, "
                      "57600, 115200, 230400)",
                      baud));
  }
}

SerialLineReader::SerialLineReader(SerialLineSettings settings)
    : settings_(std::move(settings)), splitter_(static_cast<std::size_t>(std::max(0, settings_.max_line_bytes))) {
  const speed_t speed = serial_speed(settings_.baud);
  if (!(settings_.timeout_s > 0)) throw InputError(fmt::format("timeout_s {}: must be > 0", settings_.timeout_s));
  if (settings_.max_line_bytes < 16)
    throw InputError(fmt::format("max_line_bytes {}: must be at least 16", settings_.max_line_bytes));
  fd_ = ::open(settings_.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw HardwareError(fmt::format("{}: cannot open: {}", settings_.device, errno_text()));
  auto fail = [&](const std::string& what) {
    const std::string message = fmt::format("{}: {}: {}", settings_.device, what, errno_text());
    ::close(fd_);
    fd_ = -1;
    throw HardwareError(message);
  };
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    if (errno == EWOULDBLOCK) {
      ::close(fd_);
      fd_ = -1;
      throw HardwareError(fmt::format("{}: in use by another process (locked)", settings_.device));
    }
    fail("cannot lock");
  }
  if (::ioctl(fd_, TIOCEXCL) != 0) fail("cannot open exclusively (TIOCEXCL)");
  termios tio{};
  if (::tcgetattr(fd_, &tio) != 0) fail("not a serial port (tcgetattr)");
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0) fail("cannot set the baud rate");
  if (::tcsetattr(fd_, TCSANOW, &tio) != 0) fail("cannot configure the port (tcsetattr)");
  // Whatever waited in the driver was sent before we looked (at another baud rate, perhaps); what follows
  // until the next line end may be the rest of a line already under way (the splitter starts dropping).
  ::tcflush(fd_, TCIFLUSH);
}

SerialLineReader::~SerialLineReader() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the lock and the exclusive mode
}

bool SerialLineReader::read_available() {
  char chunk[256];
  const ssize_t got = ::read(fd_, chunk, sizeof chunk);
  if (got > 0) {
    if (!splitter_.take(std::string_view(chunk, static_cast<std::size_t>(got)), Clock::now(), lines_))
      throw HardwareError(
          fmt::format("{}: no line end within {} bytes (wrong baud rate, or not a line-oriented instrument?)",
                      settings_.device, settings_.max_line_bytes));
    return true;
  }
  if (got == 0 || errno == EIO)
    throw HardwareError(fmt::format("{}: the device hung up or failed (unplugged?)", settings_.device));
  if (errno != EAGAIN && errno != EINTR)
    throw HardwareError(fmt::format("{}: read: {}", settings_.device, errno_text()));
  return false;
}

void SerialLineReader::discard_pending() {
  // What the driver holds is read off (not flushed: a flush cuts the line under way in two, and its tail would
  // come back as a line), then dropped; a line found half read is dropped up to its end.
  try {
    while (read_available()) {
    }
  } catch (const HardwareError&) {
    // A hang-up is reported by the next read, which waits for a line.
  }
  lines_.clear();
  if (splitter_.mid_line()) splitter_.drop_to_line_end();
}

std::optional<TimedLine> SerialLineReader::next_line(double wait_s, const std::function<bool()>& cancelled) {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(std::max(0.0, wait_s)));
  for (;;) {
    if (!lines_.empty()) {
      TimedLine line = std::move(lines_.front());
      lines_.pop_front();
      return line;
    }
    if (cancelled && cancelled()) return std::nullopt;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left <= 0 && wait_s > 0) return std::nullopt;
    pollfd p{fd_, POLLIN, 0};
    // In slices, so that `cancelled` is asked while an instrument stays silent.
    long long slice_ms = std::max<long long>(left, 0);
    if (cancelled) slice_ms = std::min<long long>(slice_ms, 50);
    const int ready = ::poll(&p, 1, static_cast<int>(slice_ms));
    if (ready < 0) {
      if (errno == EINTR) continue;
      throw HardwareError(fmt::format("{}: poll: {}", settings_.device, errno_text()));
    }
    if (ready == 0) {
      if (wait_s <= 0) return std::nullopt;
      continue;
    }
    if ((p.revents & POLLNVAL) != 0) throw HardwareError(fmt::format("{}: not open", settings_.device));
    if ((p.revents & POLLIN) == 0 && (p.revents & (POLLERR | POLLHUP)) != 0)
      throw HardwareError(fmt::format("{}: the device hung up or failed (unplugged?)", settings_.device));
    if (!read_available() && (p.revents & POLLHUP) != 0)
      throw HardwareError(fmt::format("{}: the device hung up or failed (unplugged?)", settings_.device));
  }
}

std::string SerialLineReader::read_line() {
  auto line = next_line(settings_.timeout_s, [] { return stop_signal::requested(); });
  if (line) return std::move(line->text);
  stop_signal::throw_if_requested();
  throw HardwareError(
      fmt::format("{}: no complete line within {} s at {} baud (instrument off, cable, or baud rate?)",
                  settings_.device, settings_.timeout_s, settings_.baud));
}

}  // namespace hh::sensors
