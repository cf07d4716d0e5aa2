// SPDX-License-Identifier: MIT
#include "sensors/i2c_dev_bus.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include <fcntl.h>
#include <fmt/format.h>
#include <linux/i2c-dev.h>
#include <sys/ioctl.h>
#include <unistd.h>

namespace hh::sensors {
namespace {

class SystemI2cDevIo final : public I2cDevIo {
 public:
  int open(const std::string& path) override { return ::open(path.c_str(), O_RDWR | O_CLOEXEC); }
  int close(int fd) override { return ::close(fd); }
  int transfer(int fd, std::span<i2c_msg> messages) override {
    i2c_rdwr_ioctl_data data{messages.data(), static_cast<__u32>(messages.size())};
    return ::ioctl(fd, I2C_RDWR, &data);
  }
  int set_timeout_10ms(int fd, int ticks) override { return ::ioctl(fd, I2C_TIMEOUT, ticks); }
};

}  // namespace

std::unique_ptr<I2cDevIo> make_system_i2c_dev_io() { return std::make_unique<SystemI2cDevIo>(); }

I2cDevBus::I2cDevBus(std::string path, std::unique_ptr<I2cDevIo> io) : path_(std::move(path)), io_(std::move(io)) {
  fd_ = io_->open(path_);
  if (fd_ < 0) {
    const int e = errno;
    throw HardwareError(fmt::format("cannot open {}: {}{}", path_, std::strerror(e),
                                    e == EACCES   ? " (add yourself to the i2c group)"
                                    : e == ENOENT ? " (is the i2c-dev module loaded? `harness sensors list`)"
                                                  : ""));
  }
  set_timeout_s(timeout_s_);
}

I2cDevBus::~I2cDevBus() {
  if (fd_ >= 0) io_->close(fd_);
}

void I2cDevBus::set_timeout_s(double timeout_s) {
  I2cBus::set_timeout_s(timeout_s);
  // The kernel counts in 10 ms ticks; round up so a short timeout never becomes zero ("adapter default").
  const int ticks = std::max(1, static_cast<int>(std::ceil(timeout_s / 0.01)));
  io_->set_timeout_10ms(fd_, ticks);  // not every adapter honours it; failure is harmless
}

void I2cDevBus::transfer(std::uint8_t address, std::span<i2c_msg> messages, const char* what) {
  for (const auto& m : messages)
    if (m.len == 0) throw std::invalid_argument("I2C transfer of zero bytes");
  const int rc = io_->transfer(fd_, messages);
  if (rc == static_cast<int>(messages.size())) return;
  const int e = rc < 0 ? errno : EIO;
  // Documentation/i2c/fault-codes.rst: ENXIO/EREMOTEIO no ACK, ETIMEDOUT, EAGAIN arbitration lost, EBUSY.
  I2cError::Kind kind = I2cError::Kind::transport;
  std::string why = rc < 0 ? std::strerror(e) : fmt::format("{} of {} messages done", rc, messages.size());
  if (e == ENXIO || e == EREMOTEIO) {
    kind = I2cError::Kind::nack;
    why = "no ACK (not connected, wrong address, or powered off)";
  } else if (e == ETIMEDOUT) {
    kind = I2cError::Kind::timeout;
    why = "timed out (a target may be holding the bus)";
  }
  throw I2cError(kind, address, fmt::format("{}: I2C {} {}: {}", path_, what, format_address(address), why));
}

void I2cDevBus::write(std::uint8_t address, std::span<const std::uint8_t> data) {
  std::array<i2c_msg, 1> msgs{};
  msgs[0].addr = address;
  msgs[0].flags = 0;
  msgs[0].len = static_cast<__u16>(data.size());
  msgs[0].buf = const_cast<__u8*>(data.data());  // the kernel only reads a write buffer
  transfer(address, msgs, "write to");
}

void I2cDevBus::read(std::uint8_t address, std::span<std::uint8_t> data) {
  std::array<i2c_msg, 1> msgs{};
  msgs[0].addr = address;
  msgs[0].flags = I2C_M_RD;
  msgs[0].len = static_cast<__u16>(data.size());
  msgs[0].buf = data.data();
  transfer(address, msgs, "read from");
}

void I2cDevBus::write_read(std::uint8_t address, std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) {
  std::array<i2c_msg, 2> msgs{};
  msgs[0].addr = address;
  msgs[0].flags = 0;
  msgs[0].len = static_cast<__u16>(tx.size());
  msgs[0].buf = const_cast<__u8*>(tx.data());
  msgs[1].addr = address;
  msgs[1].flags = I2C_M_RD;
  msgs[1].len = static_cast<__u16>(rx.size());
  msgs[1].buf = rx.data();
  transfer(address, msgs, "register read from");
}

std::vector<I2cDevInfo> list_i2c_dev_buses(const std::filesystem::path& dev_dir,
                                           const std::filesystem::path& sys_dir) {
  std::vector<std::pair<int, I2cDevInfo>> found;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dev_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("i2c-", 0) != 0) continue;
    int number = 0;
    const char* first = name.data() + 4;
    const char* last = name.data() + name.size();
    const auto [ptr, err] = std::from_chars(first, last, number);
    if (err != std::errc{} || ptr != last || first == last) continue;
    I2cDevInfo info{entry.path().string(), ""};
    std::ifstream in(sys_dir / name / "name");
    if (in) std::getline(in, info.name);
    found.emplace_back(number, std::move(info));
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<I2cDevInfo> out;
  for (auto& [n, info] : found) out.push_back(std::move(info));
  return out;
}

}  // namespace hh::sensors
