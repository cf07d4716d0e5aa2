// SPDX-License-Identifier: MIT
#pragma once
// The MCP2221A as an I2C master: one command report, one reply, never a second command before the reply
// (replies cannot be matched to requests). Transfers are chunked to 60 bytes; every failure is decoded from
// the engine state and the NACK bit, followed by cancel-and-recover, and a bus held low is refused with a
// message saying what to do. Timing goes through the Clock so the same code runs in virtual time.
#include <cstdint>
#include <memory>
#include <string>

#include "common/clock.hpp"
#include "sensors/hid_device.hpp"
#include "sensors/i2c_bus.hpp"
#include "sensors/mcp2221_protocol.hpp"

namespace hh::sensors {

struct Mcp2221Options {
  int i2c_speed_hz = 400000;      // both magnetometers run at 400 kHz
  double reply_timeout_s = 0.5;   // per HID reply (Linux waits 4 s; a healthy chip answers in ~1 ms)
  double poll_interval_s = 2e-4;  // between engine-state polls while a transfer is in flight
  double transfer_timeout_s = 0.05;
};

class Mcp2221Bridge final : public I2cBus {
 public:
  // Reads the status, recovers an engine left busy, refuses a stuck bus, sets the I2C speed.
  Mcp2221Bridge(std::unique_ptr<HidDevice> device, Clock& clock, Mcp2221Options options = {});

  void write(std::uint8_t address, std::span<const std::uint8_t> data) override;
  void read(std::uint8_t address, std::span<std::uint8_t> data) override;
  void write_read(std::uint8_t address, std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) override;
  [[nodiscard]] std::string description() const override;

  [[nodiscard]] mcp2221::Status status();
  void set_speed_hz(int scl_hz);
  [[nodiscard]] double speed_hz() const { return mcp2221::speed_hz(divider_); }

  // Command/reply pairs exchanged so far (for throughput figures).
  [[nodiscard]] std::uint64_t reports_exchanged() const { return reports_; }
  [[nodiscard]] HidDevice& device() { return *device_; }

 private:
  [[nodiscard]] HidReport exchange(const HidReport& request);
  // Timeouts count from the completion of the request they wait on, and a wait fails only when a poll *sent*
  // after its deadline still finds the engine busy: a host descheduled between two polls (a loaded machine, a
  // real-time simulation) has not made the chip late, and the first poll after it says what the chip did.
  //
  // Sends a write chunk or a read request until the engine takes it (it ignores commands while busy); returns
  // the Clock time the accepting reply came back.
  double submit(const HidReport& request, std::uint8_t address, const char* what);
  // Returns the time the last chunk was accepted.
  double send_write(std::uint8_t command, std::uint8_t address, std::span<const std::uint8_t> data);
  void wait_engine(std::uint8_t address, std::uint8_t wanted_state, double since_s);
  void receive(std::uint8_t command, std::uint8_t address, std::span<std::uint8_t> out);
  [[noreturn]] void fail_state(std::uint8_t address, std::uint8_t state, const char* during);
  [[noreturn]] void fail(I2cError::Kind kind, std::uint8_t address, const std::string& message);
  void recover();
  void ensure_usable();

  std::unique_ptr<HidDevice> device_;
  Clock& clock_;
  Mcp2221Options options_;
  std::uint8_t divider_ = 0;
  std::uint64_t reports_ = 0;
  std::string stuck_;  // non-empty: why the bus is refused
};

}  // namespace hh::sensors
