// SPDX-License-Identifier: MIT
#pragma once
// A simulated MCP2221A behind the HidDevice interface. It parses the 64-byte command reports the real
// driver writes (docs/hardware.md, "MCP2221A") and answers each with one 64-byte reply as the chip does: I2C engine
// states, busy replies while bytes are still on the wire (9 bit times per byte at the set speed), 60-byte
// read chunks, the NACK bit, SCL/SDA levels, cancel, speed setting, and the pitfalls — a cancel on an
// engine never used stalls it, a plain write or read after a no-stop write is refused. Transfers go to the
// attached I2cTargets. Each report takes half the USB round trip each way on the Clock.
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "common/clock.hpp"
#include "sensors/hid_device.hpp"
#include "sensors/sim/i2c_target.hpp"

namespace hh::sensors::sim {

struct SimMcp2221Params {
  // Command + reply over full-speed USB HID interrupt endpoints (1 ms frames): ~1 ms; uncertain (§5.1).
  double report_round_trip_s = 1e-3;
  std::string serial_number = "SIM0000001";
  double unplug_at_s = -1;  // >= 0: the device disappears at this Clock time
  // The firmware serves USB and the I2C engine from one loop, so a transfer starts a little after its command
  // is taken, showing 0x21 (address waiting to be sent) meanwhile, and a NACKed address shows 0x24 (STOP
  // pending) before 0x25. Most transfers start at once; every slow_start_every-th waits slow_start_latency_s,
  // longer than a report round trip, so the driver's next command sees the busy states in ordinary timing.
  // The figures are assumptions (not measured), chosen so CI exercises the polling (docs/hardware.md).
  double start_latency_s = 1e-4;
  double slow_start_latency_s = 1.5e-3;
  int slow_start_every = 4;  // 0: never slow
  double nack_stop_pending_s = 1.2e-3;
};

class SimMcp2221 final : public HidDevice {
 public:
  SimMcp2221(Clock& clock, SimMcp2221Params params = {});

  // Puts a target on the bus (addresses must be distinct); returns it.
  I2cTarget& attach(std::unique_ptr<I2cTarget> target);

  void write_report(const HidReport& report) override;
  bool read_report(HidReport& report, double timeout_s) override;
  [[nodiscard]] std::string description() const override;

  // For tests and figures.
  [[nodiscard]] std::uint8_t engine_state() const { return state_; }
  [[nodiscard]] std::uint8_t divider() const { return divider_; }
  [[nodiscard]] std::uint64_t reports_handled() const { return reports_; }
  [[nodiscard]] bool sda_high() const;
  [[nodiscard]] const SimMcp2221Params& params() const { return params_; }
  void set_unplug_at_s(double t_s) { params_.unplug_at_s = t_s; }

 private:
  [[nodiscard]] HidReport handle(const HidReport& request);
  [[nodiscard]] HidReport status_reply(const HidReport& request);
  [[nodiscard]] HidReport write_reply(const HidReport& request);
  [[nodiscard]] HidReport read_reply(const HidReport& request);
  [[nodiscard]] HidReport get_data_reply();
  // The address phase of a new transfer: the target if it acknowledged, else nullptr with the engine in
  // START timeout (SDA held low) or address NACK.
  I2cTarget* start_transfer(const HidReport& request, std::uint16_t length, bool reading);
  [[nodiscard]] bool busy() const;
  [[nodiscard]] bool stop_pending() const;
  [[nodiscard]] std::uint8_t visible_state() const;
  [[nodiscard]] double byte_time_s() const;
  [[nodiscard]] I2cTarget* find(std::uint8_t address);
  [[nodiscard]] bool unplugged() const;
  void reset_engine();

  Clock& clock_;
  SimMcp2221Params params_;
  std::vector<std::unique_ptr<I2cTarget>> targets_;
  std::deque<HidReport> replies_;
  std::uint64_t reports_ = 0;
  // I2C engine.
  std::uint8_t state_ = 0x00;
  std::uint8_t divider_ = 117;  // 100 kHz at power-on
  bool used_ = false;           // a transfer has been started since power-on
  bool nack_ = false;
  double busy_until_s_ = 0;
  double address_sent_at_s_ = 0;  // before: 0x21, the address byte not yet out
  double nack_stop_at_s_ = 0;     // a NACKed address shows 0x24 until then, 0x25 after
  std::uint64_t transfers_ = 0;
  bool reading_ = false;  // the bytes in flight belong to a read (state shown while busy)
  std::uint16_t address_byte_ = 0;
  std::uint16_t requested_length_ = 0;
  std::uint16_t transferred_length_ = 0;
  // A write being assembled from chunks.
  bool write_open_ = false;
  std::uint8_t write_command_ = 0;
  std::vector<std::uint8_t> write_buffer_;
  // Read data waiting to be collected with Get I2C Data.
  std::vector<std::uint8_t> read_buffer_;
  std::size_t read_offset_ = 0;
  bool read_pending_ = false;
};

}  // namespace hh::sensors::sim
