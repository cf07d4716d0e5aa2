// SPDX-License-Identifier: MIT
#pragma once
// A USB-HID device that exchanges fixed 64-byte reports, as the MCP2221A does. The real one is hidapi
// (hidapi_device.hpp); the simulated MCP2221A (sensors/sim) implements the same interface and parses the same
// bytes, so the bridge driver above it is the code that runs in the lab.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace hh::sensors {

inline constexpr std::size_t hid_report_size = 64;
using HidReport = std::array<std::uint8_t, hid_report_size>;

class HidDevice {
 public:
  virtual ~HidDevice() = default;
  // Sends one output report. Throws hh::HardwareError when the device is gone.
  virtual void write_report(const HidReport& report) = 0;
  // Waits up to timeout_s for one input report; false on timeout. Throws hh::HardwareError on a device error.
  virtual bool read_report(HidReport& report, double timeout_s) = 0;
  // e.g. "SN 0001234567 (/dev/hidraw3)".
  [[nodiscard]] virtual std::string description() const = 0;
};

}  // namespace hh::sensors
