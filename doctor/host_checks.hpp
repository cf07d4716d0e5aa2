// SPDX-License-Identifier: MIT
#pragma once
// The host's side of a lab set-up, read from /dev and /sys: MCP2221A bridges and their hidraw nodes, the udev
// rule, the kernel's hid_mcp2221 driver, i2c-dev buses, and the serial ports a cage file names. Nothing here
// talks to a device.
#include <filesystem>
#include <optional>
#include <vector>

#include "cage/cage_config.hpp"
#include "doctor/check.hpp"

namespace hh::doctor {

// Where to look (tests point these at a fake tree).
struct HostPaths {
  std::filesystem::path dev = "/dev";
  std::filesystem::path sys = "/sys";
  std::vector<std::filesystem::path> udev_rule_dirs = {"/etc/udev/rules.d", "/lib/udev/rules.d",
                                                       "/usr/lib/udev/rules.d"};
};

[[nodiscard]] std::vector<Finding> bridge_checks(const HostPaths& paths = {});
[[nodiscard]] std::vector<Finding> i2c_dev_checks(const HostPaths& paths = {});
// One check per RTU serial port of the cage file (none for a cage driven over TCP).
[[nodiscard]] std::vector<Finding> serial_port_checks(const cage::CageConfig& config);

}  // namespace hh::doctor
