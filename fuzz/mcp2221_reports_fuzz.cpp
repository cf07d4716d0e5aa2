// SPDX-License-Identifier: MIT
// libFuzzer target: MCP2221A reports. The host driver (Mcp2221Bridge) talks to a device whose every reply is
// taken from the input — a broken or counterfeit bridge — through start-up, a register read and a write; then
// the simulated MCP2221A (the device side) is sent the same bytes as requests.
#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>

#include "common/clock.hpp"
#include "common/errors.hpp"
#include "fuzz_input.hpp"
#include "sensors/i2c_bus.hpp"
#include "sensors/mcp2221_bridge.hpp"
#include "sensors/mcp2221_protocol.hpp"
#include "sensors/sim/sim_mcp2221.hpp"

namespace {

using hh::sensors::HidReport;

// Replies are the input, 64 bytes at a time; when it runs out the device stays silent (a timeout).
class ScriptedDevice final : public hh::sensors::HidDevice {
 public:
  ScriptedDevice(const std::uint8_t* data, std::size_t size, hh::VirtualClock& clock)
      : data_(data), size_(size), clock_(clock) {}
  void write_report(const HidReport&) override {
    if (++writes_ > 10000) throw hh::HardwareError("scripted device: too many reports");  // bounds a loop
  }
  bool read_report(HidReport& report, double timeout_s) override {
    if (offset_ >= size_) {
      clock_.advance_s(timeout_s);
      return false;
    }
    report.fill(0);
    const std::size_t n = std::min(report.size(), size_ - offset_);
    std::copy(data_ + offset_, data_ + offset_ + n, report.begin());
    offset_ += n;
    clock_.advance_s(1e-3);
    return true;
  }
  [[nodiscard]] std::string description() const override { return "scripted"; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t offset_ = 0;
  int writes_ = 0;
  hh::VirtualClock& clock_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  for (std::size_t at = 0; at + hh::sensors::hid_report_size <= size; at += hh::sensors::hid_report_size) {
    HidReport r{};
    std::copy(data + at, data + at + r.size(), r.begin());
    (void)hh::sensors::mcp2221::decode_status(r);
    const auto chunk = hh::sensors::mcp2221::decode_get_i2c_data(r);
    if (chunk.data.size() > hh::sensors::mcp2221::max_chunk_bytes) __builtin_trap();
  }
  {
    hh::VirtualClock clock;
    try {
      hh::sensors::Mcp2221Bridge bridge(std::make_unique<ScriptedDevice>(data, size, clock), clock);
      std::array<std::uint8_t, 9> out{};
      hh::sensors::read_registers(bridge, 0x20, 0x24, out);
      hh::sensors::write_register(bridge, 0x20, 0x01, 0x70);
    } catch (const hh::HardwareError&) {
    } catch (const hh::InputError&) {
    }
  }
  {
    hh::VirtualClock clock;
    hh::sensors::sim::SimMcp2221 device(clock);
    try {
      for (std::size_t at = 0; at < size; at += hh::sensors::hid_report_size) {
        HidReport r{};
        std::copy(data + at, data + std::min(size, at + r.size()), r.begin());
        device.write_report(r);
        HidReport reply{};
        (void)device.read_report(reply, 0.01);
      }
    } catch (const hh::HardwareError&) {
    }
  }
  return 0;
}
