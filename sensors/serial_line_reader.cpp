// SPDX-License-Identifier: MIT
#include "sensors/serial_line_reader.hpp"

#include <cerrno>
#include <chrono>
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

namespace hh::sensors {
namespace {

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

SerialLineReader::SerialLineReader(SerialLineSettings settings) : settings_(std::move(settings)) {
  const speed_t speed = serial_speed(settings_.baud);
  if (!(settings_.timeout_s > 0)) throw InputError(fmt::format("timeout_s {}: must be > 0", settings_.timeout_s));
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
}

SerialLineReader::~SerialLineReader() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the lock and the exclusive mode
}

void SerialLineReader::discard_pending() {
  ::tcflush(fd_, TCIFLUSH);
  buffer_.clear();
  // Bytes already in the pty/driver buffer beyond the line discipline: read them off without waiting.
  char chunk[256];
  while (::read(fd_, chunk, sizeof chunk) > 0) {
  }
}

std::string SerialLineReader::read_line() {
  using clock = std::chrono::steady_clock;
  const auto deadline =
      clock::now() + std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(settings_.timeout_s));
  for (;;) {
    for (auto end = buffer_.find('\n'); end != std::string::npos; end = buffer_.find('\n')) {
      std::string line = buffer_.substr(0, end);
      buffer_.erase(0, end + 1);
      while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.pop_back();
      if (line.find_first_not_of(" \t\r") != std::string::npos) return line;
    }
    if (static_cast<int>(buffer_.size()) > settings_.max_line_bytes)
      throw HardwareError(
          fmt::format("{}: no line end within {} bytes (wrong baud rate, or not a line-oriented "
                      "instrument?)",
                      settings_.device, settings_.max_line_bytes));
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - clock::now()).count();
    if (left <= 0)
      throw HardwareError(
          fmt::format("{}: no complete line within {} s at {} baud (instrument off, cable, or "
                      "baud rate?)",
                      settings_.device, settings_.timeout_s, settings_.baud));
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(left));
    if (ready < 0) {
      if (errno == EINTR) continue;
      throw HardwareError(fmt::format("{}: poll: {}", settings_.device, errno_text()));
    }
    if (ready == 0) continue;
    if ((p.revents & POLLNVAL) != 0) throw HardwareError(fmt::format("{}: not open", settings_.device));
    if ((p.revents & POLLIN) == 0 && (p.revents & (POLLERR | POLLHUP)) != 0)
      throw HardwareError(fmt::format("{}: the device hung up or failed (unplugged?)", settings_.device));
    char chunk[256];
    const ssize_t got = ::read(fd_, chunk, sizeof chunk);
    if (got > 0) {
      buffer_.append(chunk, static_cast<std::size_t>(got));
    } else if (got == 0 || errno == EIO || (p.revents & POLLHUP) != 0) {
      throw HardwareError(fmt::format("{}: the device hung up or failed (unplugged?)", settings_.device));
    } else if (errno != EAGAIN && errno != EINTR) {
      throw HardwareError(fmt::format("{}: read: {}", settings_.device, errno_text()));
    }
  }
}

}  // namespace hh::sensors
