// SPDX-License-Identifier: MIT
// The host checks against a fake /dev and /sys tree: bridges found by their HID id, hidraw access, the udev
// rule, the kernel driver bound or not, i2c-dev nodes, and the serial ports a cage file names.
#include "doctor/host_checks.hpp"

#include <filesystem>
#include <fstream>

#include <catch2/catch.hpp>
#include <unistd.h>

#include "cage/cage_config.hpp"
#include "run_process.hpp"

using namespace hh::doctor;
namespace fs = std::filesystem;

namespace {

const Finding& named(const std::vector<Finding>& checks, const std::string& name) {
  for (const auto& c : checks)
    if (c.name == name) return c;
  FAIL("no check " << name);
  throw 0;
}

struct FakeHost {
  hh::test::TempDir dir;
  HostPaths paths;
  FakeHost() {
    paths.dev = fs::path(dir.path()) / "dev";
    paths.sys = fs::path(dir.path()) / "sys";
    paths.udev_rule_dirs = {fs::path(dir.path()) / "rules.d"};
    fs::create_directories(paths.dev);
    fs::create_directories(paths.sys / "bus/hid/devices");
    fs::create_directories(paths.udev_rule_dirs[0]);
  }
  // One bridge with hidraw node `node`, bound to `driver`.
  void add_bridge(const std::string& id, const std::string& node, const std::string& driver, bool accessible) {
    const fs::path dev = paths.sys / "bus/hid/devices" / id;
    fs::create_directories(dev / "hidraw" / node);
    if (!driver.empty()) {
      fs::create_directories(paths.sys / "bus/hid/drivers" / driver);
      fs::create_directory_symlink(paths.sys / "bus/hid/drivers" / driver, dev / "driver");
    }
    if (driver == "hid_mcp2221") fs::create_directories(dev / "i2c-7");
    std::ofstream(paths.dev / node) << "";
    fs::permissions(paths.dev / node, accessible ? fs::perms::owner_read | fs::perms::owner_write : fs::perms::none);
  }
};

}  // namespace

TEST_CASE("no bridge plugged in is a fail with the fix", "[doctor][host]") {
  FakeHost host;
  const auto checks = bridge_checks(host.paths);
  const Finding& c = named(checks, "MCP2221A bridges");
  CHECK(c.status == Status::fail);
  CHECK_THAT(c.fix, Catch::Contains("lsusb"));
}

TEST_CASE("a bridge with its hidraw node, the rule and no kernel driver passes", "[doctor][host]") {
  FakeHost host;
  host.add_bridge("0003:04D8:00DD.0004", "hidraw3", "hid-generic", true);
  std::ofstream(host.paths.udev_rule_dirs[0] / "60-mcp2221a.rules")
      << "SUBSYSTEM==\"hidraw\", ATTRS{idVendor}==\"04d8\", ATTRS{idProduct}==\"00dd\", GROUP=\"plugdev\"\n";
  const auto checks = bridge_checks(host.paths);
  CHECK(named(checks, "MCP2221A bridges").status == Status::pass);
  CHECK(named(checks, "hidraw access").status == Status::pass);
  CHECK(named(checks, "udev rule").status == Status::pass);
  CHECK(named(checks, "kernel driver").status == Status::pass);
}

TEST_CASE("hidraw without access, no rule, hid_mcp2221 bound: fail and warnings, each with its fix",
          "[doctor][host]") {
  if (::geteuid() == 0) {
    WARN("running as root, who reads every node: the access check cannot fail here");
    return;
  }
  FakeHost host;
  host.add_bridge("0003:04D8:00DD.0005", "hidraw5", "hid_mcp2221", false);
  const auto checks = bridge_checks(host.paths);
  CHECK(named(checks, "hidraw access").status == Status::fail);
  CHECK_THAT(named(checks, "hidraw access").fix, Catch::Contains("60-mcp2221a.rules"));
  CHECK(named(checks, "udev rule").status == Status::warn);
  const Finding& k = named(checks, "kernel driver");
  CHECK(k.status == Status::warn);
  CHECK_THAT(k.detail, Catch::Contains("i2c-7"));
  CHECK_THAT(k.fix, Catch::Contains("unbind"));
}

TEST_CASE("the kernel driver bound is a warning even for root", "[doctor][host]") {
  FakeHost host;
  host.add_bridge("0003:04D8:00DD.0006", "hidraw6", "hid_mcp2221", true);
  CHECK(named(bridge_checks(host.paths), "kernel driver").status == Status::warn);
}

TEST_CASE("i2c-dev nodes and the cage file's serial ports", "[doctor][host]") {
  FakeHost host;
  CHECK(named(i2c_dev_checks(host.paths), "i2c-dev buses").status == Status::pass);  // none: not needed
  std::ofstream(host.paths.dev / "i2c-1") << "";
  CHECK(named(i2c_dev_checks(host.paths), "i2c-dev buses").status == Status::pass);

  hh::cage::CageConfig config;
  config.file = "lab.toml";
  const std::string port = (host.paths.dev / "ttyUSB0").string();
  for (auto& a : config.axes) {
    a.endpoint.transport = hh::cage::ModbusEndpoint::Transport::rtu;
    a.endpoint.device = port;
  }
  auto checks = serial_port_checks(config);
  REQUIRE(checks.size() == 1);  // one port for the three supplies
  CHECK(checks[0].status == Status::fail);
  CHECK_THAT(checks[0].detail, Catch::Contains("does not exist"));
  std::ofstream(port) << "";
  checks = serial_port_checks(config);
  CHECK(checks[0].status == Status::pass);
}
