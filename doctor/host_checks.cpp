// SPDX-License-Identifier: MIT
#include "doctor/host_checks.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <iterator>
#include <set>

#include <fmt/format.h>
#include <grp.h>
#include <sys/stat.h>
#include <unistd.h>

namespace hh::doctor {
namespace fs = std::filesystem;
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// "crw-rw---- root:plugdev" style: the group owning a node, for the fix sentence.
std::string group_of(const fs::path& node) {
  struct stat st {};
  if (::stat(node.c_str(), &st) != 0) return "?";
  const group* g = ::getgrgid(st.st_gid);
  return g ? g->gr_name : std::to_string(st.st_gid);
}

bool read_write(const fs::path& node) { return ::access(node.c_str(), R_OK | W_OK) == 0; }

struct Bridge {
  std::string hid_id;  // "0003:04D8:00DD.0005"
  std::vector<std::string> hidraw;
  std::string driver;                     // "hid_mcp2221", "hid-generic", "" unbound
  std::vector<std::string> i2c_adapters;  // "i2c-7" when the kernel driver offers the bus
};

std::vector<Bridge> find_bridges(const HostPaths& paths) {
  std::vector<Bridge> out;
  std::error_code ec;
  const fs::path devices = paths.sys / "bus/hid/devices";
  for (const auto& entry : fs::directory_iterator(devices, ec)) {
    const std::string id = entry.path().filename().string();
    if (lower(id).find(":04d8:00dd.") == std::string::npos) continue;
    Bridge b;
    b.hid_id = id;
    std::error_code e2;
    for (const auto& h : fs::directory_iterator(entry.path() / "hidraw", e2)) b.hidraw.push_back(h.path().filename());
    const fs::path driver = entry.path() / "driver";
    if (fs::is_symlink(driver, e2)) b.driver = fs::read_symlink(driver, e2).filename().string();
    for (const auto& c : fs::directory_iterator(entry.path(), e2)) {
      const std::string n = c.path().filename().string();
      if (n.rfind("i2c-", 0) == 0) b.i2c_adapters.push_back(n);
    }
    std::sort(b.hidraw.begin(), b.hidraw.end());
    out.push_back(std::move(b));
  }
  std::sort(out.begin(), out.end(), [](const Bridge& a, const Bridge& b) { return a.hid_id < b.hid_id; });
  return out;
}

bool udev_rule_installed(const HostPaths& paths, std::string& where) {
  for (const auto& dir : paths.udev_rule_dirs) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      std::ifstream in(entry.path());
      const std::string text = lower(std::string(std::istreambuf_iterator<char>(in), {}));
      if (text.find("04d8") != std::string::npos && text.find("00dd") != std::string::npos &&
          text.find("hidraw") != std::string::npos) {
        where = entry.path().string();
        return true;
      }
    }
  }
  return false;
}

}  // namespace

std::vector<Finding> bridge_checks(const HostPaths& paths) {
  std::vector<Finding> out;
  const std::vector<Bridge> bridges = find_bridges(paths);
  if (bridges.empty()) {
    out.push_back(
        fail("MCP2221A bridges", "none found (USB 04d8:00dd)",
             "Plug the sensor board's MCP2221A in; `lsusb` must list 04d8:00dd (try another cable or port)."));
  } else {
    std::vector<std::string> ids;
    for (const auto& b : bridges) ids.push_back(b.hid_id);
    out.push_back(pass("MCP2221A bridges", fmt::format("{} found: {}", bridges.size(), fmt::join(ids, ", "))));
  }
  std::string rule;
  const bool have_rule = udev_rule_installed(paths, rule);
  for (const auto& b : bridges) {
    if (b.hidraw.empty()) {
      out.push_back(fail("hidraw access", fmt::format("{} has no hidraw node", b.hid_id),
                         "Load the hidraw module (`sudo modprobe hidraw`) and replug the bridge."));
      continue;
    }
    for (const auto& h : b.hidraw) {
      const fs::path node = paths.dev / h;
      if (read_write(node))
        out.push_back(pass("hidraw access", fmt::format("{} read/write for this user", node.string())));
      else
        out.push_back(fail(
            "hidraw access",
            fmt::format("{} not readable and writable by this user (group {})", node.string(), group_of(node)),
            have_rule ? fmt::format("The rule {} is installed: add yourself to its group (`sudo usermod -aG plugdev "
                                    "$USER`), log in again and replug the bridge.",
                                    rule)
                      : "Install packaging/udev/60-mcp2221a.rules (docs/lab-setup.md, \"Permissions\"), add yourself "
                        "to group plugdev, log in again and replug the bridge."));
    }
  }
  if (!bridges.empty()) {
    if (have_rule)
      out.push_back(pass("udev rule", rule));
    else
      out.push_back(warn("udev rule", "no rule for 04d8:00dd hidraw nodes installed",
                         "Copy packaging/udev/60-mcp2221a.rules to /etc/udev/rules.d/ and run `sudo udevadm control "
                         "--reload && sudo udevadm trigger`."));
  }
  for (const auto& b : bridges) {
    if (b.driver == "hid_mcp2221")
      out.push_back(warn(
          "kernel driver",
          fmt::format(
              "hid_mcp2221 is bound to {}{}", b.hid_id,
              b.i2c_adapters.empty() ? std::string() : fmt::format(" (offers {})", fmt::join(b.i2c_adapters, ", "))),
          fmt::format("The harness drives the bridge through hidraw, so nothing else may use the kernel's I2C bus "
                      "at the same time: unbind it (`echo {} | sudo tee /sys/bus/hid/drivers/hid_mcp2221/unbind`) or "
                      "drive that bus with --i2c-dev instead.",
                      b.hid_id)));
    else
      out.push_back(pass("kernel driver", fmt::format("{} on {}: the harness has the bridge to itself",
                                                      b.driver.empty() ? "no driver" : b.driver, b.hid_id)));
  }
  return out;
}

std::vector<Finding> i2c_dev_checks(const HostPaths& paths) {
  std::vector<fs::path> nodes;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(paths.dev, ec))
    if (entry.path().filename().string().rfind("i2c-", 0) == 0) nodes.push_back(entry.path());
  std::sort(nodes.begin(), nodes.end());
  if (nodes.empty()) return {pass("i2c-dev buses", "none (not needed with the MCP2221A over hidraw)")};
  std::vector<std::string> usable, refused;
  std::string group;
  for (const auto& n : nodes) {
    if (read_write(n))
      usable.push_back(n.string());
    else {
      refused.push_back(n.string());
      group = group_of(n);
    }
  }
  if (refused.empty()) return {pass("i2c-dev buses", fmt::format("{} (read/write)", fmt::join(usable, ", ")))};
  return {
      warn("i2c-dev buses",
           fmt::format("{} not accessible{}", fmt::join(refused, ", "),
                       usable.empty() ? std::string() : fmt::format("; {} usable", fmt::join(usable, ", "))),
           fmt::format("Only needed for --i2c-dev: add yourself to group {} (`sudo usermod -aG {} $USER`) and log "
                       "in again.",
                       group, group))};
}

std::vector<Finding> serial_port_checks(const cage::CageConfig& config) {
  std::vector<Finding> out;
  std::set<std::string> seen;
  std::vector<const cage::ModbusEndpoint*> endpoints;
  for (const auto& a : config.axes) endpoints.push_back(&a.endpoint);
  for (const auto& b : config.relay_boards) endpoints.push_back(&b.endpoint);
  for (const auto* e : endpoints) {
    if (e->transport != cage::ModbusEndpoint::Transport::rtu || !seen.insert(e->device).second) continue;
    const fs::path node = e->device;
    const std::string name = "serial port " + e->device;
    std::error_code ec;
    if (!fs::exists(node, ec))
      out.push_back(fail(name, "does not exist",
                         "Plug the USB-RS485 adapter (or the supply's USB cable) in, or fix `connection` in " +
                             config.file + " (`ls -l /dev/serial/by-id/` names the adapters)."));
    else if (!read_write(node))
      out.push_back(fail(name, fmt::format("not readable and writable by this user (group {})", group_of(node)),
                         fmt::format("Add yourself to group {} (`sudo usermod -aG {} $USER`) and log in again.",
                                     group_of(node), group_of(node))));
    else
      out.push_back(pass(name, fmt::format("read/write at {} Bd", e->baud)));
  }
  return out;
}

}  // namespace hh::doctor
