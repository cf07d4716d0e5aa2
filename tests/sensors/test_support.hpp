// SPDX-License-Identifier: MIT
#pragma once
// Helpers shared by the sensor tests: a plain RAM target, a HID wrapper that records or breaks the report
// stream, and a bench with noise-free identity physics.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "common/clock.hpp"
#include "sensors/hid_device.hpp"
#include "sensors/magnetometer.hpp"
#include "sensors/sim/i2c_target.hpp"
#include "sensors/sim/sim_bench.hpp"

namespace hh::test {

// 256 bytes of memory with an auto-incrementing pointer, like an EEPROM page: for transport tests.
class RamTarget final : public sensors::sim::I2cTarget {
 public:
  explicit RamTarget(std::uint8_t address) : address_(address) {}
  [[nodiscard]] std::uint8_t address() const override { return address_; }
  bool acknowledge_address() override { return ack; }
  void receive(std::span<const std::uint8_t> data) override {
    if (data.empty()) return;
    pointer_ = data[0];
    for (std::size_t i = 1; i < data.size(); ++i) memory[pointer_++] = data[i];
    ++writes;
  }
  void transmit(std::span<std::uint8_t> out) override {
    for (auto& b : out) b = memory[pointer_++];
  }
  [[nodiscard]] bool holds_sda_low() const override { return sda_low; }

  std::array<std::uint8_t, 256> memory{};
  bool ack = true;
  bool sda_low = false;
  int writes = 0;

 private:
  std::uint8_t address_;
  std::uint8_t pointer_ = 0;
};

// Passes reports to an inner device, recording them; can drop or corrupt one reply.
// A simulated MCP2221A's parameters with this round trip and serial number, the rest as the defaults;
// late_starts false: every transfer starts at once (no 0x21 window).
inline sensors::sim::SimMcp2221Params sim_params(double round_trip_s, std::string serial, bool late_starts = true) {
  sensors::sim::SimMcp2221Params p;
  p.report_round_trip_s = round_trip_s;
  p.serial_number = std::move(serial);
  if (!late_starts) {
    p.start_latency_s = 0;
    p.slow_start_every = 0;
  }
  return p;
}

class RecordingHid final : public sensors::HidDevice {
 public:
  explicit RecordingHid(sensors::HidDevice& inner) : inner_(inner) {}
  void write_report(const sensors::HidReport& report) override {
    sent.push_back(report);
    inner_.write_report(report);
  }
  bool read_report(sensors::HidReport& report, double timeout_s) override {
    if (!inner_.read_report(report, timeout_s)) return false;
    if (drop_next_reply) {
      drop_next_reply = false;
      return false;
    }
    if (corrupt_next_echo) {
      corrupt_next_echo = false;
      report[0] ^= 0xFF;
    }
    received.push_back(report);
    return true;
  }
  [[nodiscard]] std::string description() const override { return inner_.description(); }

  std::vector<sensors::HidReport> sent;
  std::vector<sensors::HidReport> received;
  bool drop_next_reply = false;
  bool corrupt_next_echo = false;

 private:
  sensors::HidDevice& inner_;
};

// Forwards to a device owned elsewhere (so a test can keep the SimMcp2221 and still hand the bridge a
// unique_ptr).
class HidRef final : public sensors::HidDevice {
 public:
  explicit HidRef(sensors::HidDevice& inner) : inner_(inner) {}
  void write_report(const sensors::HidReport& r) override { inner_.write_report(r); }
  bool read_report(sensors::HidReport& r, double t) override { return inner_.read_report(r, t); }
  [[nodiscard]] std::string description() const override { return inner_.description(); }

 private:
  sensors::HidDevice& inner_;
};

// A bench with perfect chips (identity mounting, no hard iron, no noise, no bridge offset) in a fixed field:
// the outputs are exact functions of the field, for decode tests.
inline sensors::sim::SensorSimConfig ideal_config(double round_trip_s = 0.0) {
  sensors::sim::SensorSimConfig c;
  c.mcp2221.report_round_trip_s = round_trip_s;
  // An ideal bridge starts every transfer at once (the busy states of a late start are tested on their own).
  c.mcp2221.start_latency_s = 0;
  c.mcp2221.slow_start_every = 0;
  c.rm3100->mounting = {};
  c.rm3100->noise_nT_at_cc200 = 0;
  c.mmc5983->mounting = {};
  c.mmc5983->noise_nT_at_100Hz = 0;
  c.mmc5983->bridge_offset_counts.setZero();
  c.mmc5983->offset_tempco_counts_per_C.setZero();
  return c;
}

// A simulated bench in a field the test sets, in virtual time.
struct FieldBench {
  explicit FieldBench(const Eigen::Vector3d& field_uT, const sensors::sim::SensorSimConfig& config = ideal_config())
      : field(field_uT), bench(config, clock, [this](double) { return field; }) {}
  VirtualClock clock;
  Eigen::Vector3d field;
  sensors::sim::SimBench bench;
};

// Mean and standard deviation per axis of n blocking reads.
struct FieldStats {
  Eigen::Vector3d mean;
  Eigen::Vector3d sd;
};
inline FieldStats field_stats(sensors::Magnetometer& driver, int n) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d v = driver.read().field_uT;
    sum += v;
    sum2 += v.cwiseProduct(v);
  }
  const Eigen::Vector3d mean = sum / n;
  return {mean, (sum2 / n - mean.cwiseProduct(mean)).cwiseMax(0.0).cwiseSqrt()};
}

}  // namespace hh::test
