// SPDX-License-Identifier: MIT
#pragma once
// The MCP2221A through hidapi (Debian libhidapi-dev, hidraw backend): enumeration by VID/PID, choice by serial
// number or path, and 64-byte report exchange. This file is the only part of the sensor stack that CI cannot
// run; everything above it is exercised against the simulated MCP2221A.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sensors/hid_device.hpp"

namespace hh::sensors {

inline constexpr unsigned short mcp2221_vendor_id = 0x04D8;
inline constexpr unsigned short mcp2221_product_id = 0x00DD;

struct HidDeviceInfo {
  std::string path;           // platform path, e.g. "/dev/hidraw3"
  std::string serial_number;  // USB iSerial ("" if the device reports none)
  std::string manufacturer;
  std::string product;
  int interface_number = -1;
};

// Every attached MCP2221/MCP2221A HID interface (an empty list if none). Throws hh::HardwareError if hidapi
// cannot start.
[[nodiscard]] std::vector<HidDeviceInfo> list_mcp2221_bridges();

// Chooses one bridge: by serial number or path when `selector` is given, else the only one attached.
// Throws hh::HardwareError when none matches or none is attached, hh::InputError when several are attached
// and no selector was given (the message lists them).
[[nodiscard]] HidDeviceInfo choose_mcp2221_bridge(const std::vector<HidDeviceInfo>& bridges,
                                                  const std::optional<std::string>& selector);

// Opens a HID device by path. Throws hh::HardwareError (with a hint about hidraw permissions) on failure.
[[nodiscard]] std::unique_ptr<HidDevice> open_hidapi_device(const HidDeviceInfo& info);

// hidapi wants a leading report-ID byte (0: the MCP2221A has no numbered reports) before the 64 bytes.
[[nodiscard]] std::array<unsigned char, hid_report_size + 1> hidapi_output_buffer(const HidReport& report);

}  // namespace hh::sensors
