// SPDX-License-Identifier: MIT
#pragma once
// Linux i2c-dev (/dev/i2c-N) as an I2C master, for labs that read the sensors from a single-board computer.
// A write-then-read is one I2C_RDWR ioctl with two messages, so the kernel issues the repeated start.
// The system calls sit behind I2cDevIo so tests can check the messages the bus builds.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <linux/i2c.h>

#include "sensors/i2c_bus.hpp"

namespace hh::sensors {

// The four system calls the bus makes. Each returns what the syscall returns (-1 with errno set on failure).
class I2cDevIo {
 public:
  virtual ~I2cDevIo() = default;
  virtual int open(const std::string& path) = 0;
  virtual int close(int fd) = 0;
  virtual int transfer(int fd, std::span<i2c_msg> messages) = 0;  // ioctl(fd, I2C_RDWR, ...)
  virtual int set_timeout_10ms(int fd, int ticks) = 0;            // ioctl(fd, I2C_TIMEOUT, ticks)
};

// The real system calls.
[[nodiscard]] std::unique_ptr<I2cDevIo> make_system_i2c_dev_io();

class I2cDevBus final : public I2cBus {
 public:
  // Opens `path` (e.g. "/dev/i2c-1"). Throws hh::HardwareError naming the path and errno.
  explicit I2cDevBus(std::string path, std::unique_ptr<I2cDevIo> io = make_system_i2c_dev_io());
  ~I2cDevBus() override;
  I2cDevBus(const I2cDevBus&) = delete;
  I2cDevBus& operator=(const I2cDevBus&) = delete;

  void write(std::uint8_t address, std::span<const std::uint8_t> data) override;
  void read(std::uint8_t address, std::span<std::uint8_t> data) override;
  void write_read(std::uint8_t address, std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) override;
  [[nodiscard]] std::string description() const override { return path_; }
  void set_timeout_s(double timeout_s) override;

 private:
  void transfer(std::uint8_t address, std::span<i2c_msg> messages, const char* what);
  std::string path_;
  std::unique_ptr<I2cDevIo> io_;
  int fd_ = -1;
};

struct I2cDevInfo {
  std::string path;  // "/dev/i2c-1"
  std::string name;  // adapter name from sysfs, e.g. "bcm2835 (i2c@7e804000)" ("" if unknown)
};
// /dev/i2c-* in numeric order, with the adapter names from /sys/class/i2c-dev/i2c-N/name.
[[nodiscard]] std::vector<I2cDevInfo> list_i2c_dev_buses(const std::filesystem::path& dev_dir = "/dev",
                                                         const std::filesystem::path& sys_dir = "/sys/class/i2c-dev");

}  // namespace hh::sensors
