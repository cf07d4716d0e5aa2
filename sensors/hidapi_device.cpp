// SPDX-License-Identifier: MIT
#include "sensors/hidapi_device.hpp"

#include <algorithm>
#include <cwchar>

#include <fmt/format.h>
#include <hidapi.h>

#include "common/errors.hpp"

namespace hh::sensors {
namespace {

// wchar_t is UTF-32 on Linux; USB strings are short, so encode by hand rather than through locale machinery.
std::string to_utf8(const wchar_t* text) {
  std::string out;
  if (!text) return out;
  for (; *text; ++text) {
    const auto c = static_cast<std::uint32_t>(*text);
    if (c < 0x80) {
      out.push_back(static_cast<char>(c));
    } else if (c < 0x800) {
      out.push_back(static_cast<char>(0xC0 | (c >> 6)));
      out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
    } else if (c < 0x10000) {
      out.push_back(static_cast<char>(0xE0 | (c >> 12)));
      out.push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3F)));
      out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
    } else {
      out.push_back(static_cast<char>(0xF0 | (c >> 18)));
      out.push_back(static_cast<char>(0x80 | ((c >> 12) & 0x3F)));
      out.push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3F)));
      out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
    }
  }
  return out;
}

// hid_init once per process; hid_exit at exit.
void ensure_hidapi() {
  static const bool ok = [] {
    if (hid_init() != 0) return false;
    std::atexit([] { hid_exit(); });
    return true;
  }();
  if (!ok) throw HardwareError(fmt::format("hidapi could not start: {}", to_utf8(hid_error(nullptr))));
}

std::string describe(const HidDeviceInfo& info) {
  return fmt::format("SN {} ({})", info.serial_number.empty() ? "?" : info.serial_number, info.path);
}

class HidapiDevice final : public HidDevice {
 public:
  HidapiDevice(hid_device* handle, HidDeviceInfo info) : handle_(handle), info_(std::move(info)) {}
  ~HidapiDevice() override { hid_close(handle_); }
  HidapiDevice(const HidapiDevice&) = delete;
  HidapiDevice& operator=(const HidapiDevice&) = delete;

  void write_report(const HidReport& report) override {
    const auto buffer = hidapi_output_buffer(report);
    const int written = hid_write(handle_, buffer.data(), buffer.size());
    if (written < 0)
      throw HardwareError(
          fmt::format("MCP2221A {}: USB write failed: {} (unplugged?)", description(), to_utf8(hid_error(handle_))));
  }

  bool read_report(HidReport& report, double timeout_s) override {
    const int timeout_ms = std::max(1, static_cast<int>(timeout_s * 1000.0 + 0.5));
    const int n = hid_read_timeout(handle_, report.data(), report.size(), timeout_ms);
    if (n < 0)
      throw HardwareError(
          fmt::format("MCP2221A {}: USB read failed: {} (unplugged?)", description(), to_utf8(hid_error(handle_))));
    if (n == 0) return false;
    std::fill(report.begin() + n, report.end(), std::uint8_t{0});
    return true;
  }

  [[nodiscard]] std::string description() const override { return describe(info_); }

 private:
  hid_device* handle_;
  HidDeviceInfo info_;
};

}  // namespace

std::array<unsigned char, hid_report_size + 1> hidapi_output_buffer(const HidReport& report) {
  std::array<unsigned char, hid_report_size + 1> buffer{};
  buffer[0] = 0x00;
  std::copy(report.begin(), report.end(), buffer.begin() + 1);
  return buffer;
}

std::vector<HidDeviceInfo> list_mcp2221_bridges() {
  ensure_hidapi();
  std::vector<HidDeviceInfo> out;
  hid_device_info* list = hid_enumerate(mcp2221_vendor_id, mcp2221_product_id);
  for (const hid_device_info* d = list; d; d = d->next) {
    out.push_back(HidDeviceInfo{d->path ? d->path : "", to_utf8(d->serial_number), to_utf8(d->manufacturer_string),
                                to_utf8(d->product_string), d->interface_number});
  }
  hid_free_enumeration(list);
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.path < b.path; });
  return out;
}

HidDeviceInfo choose_mcp2221_bridge(const std::vector<HidDeviceInfo>& bridges,
                                    const std::optional<std::string>& selector) {
  if (bridges.empty())
    throw HardwareError("no MCP2221A bridge attached (USB 04d8:00dd); check the cable, or `harness sensors list`");
  if (selector) {
    for (const auto& b : bridges)
      if (b.serial_number == *selector || b.path == *selector) return b;
    std::vector<std::string> names;
    for (const auto& b : bridges) names.push_back(describe(b));
    throw HardwareError(fmt::format("no MCP2221A bridge with serial number or path '{}'; attached: {}", *selector,
                                    fmt::join(names, ", ")));
  }
  if (bridges.size() > 1) {
    std::vector<std::string> names;
    for (const auto& b : bridges) names.push_back(describe(b));
    throw InputError(fmt::format("{} MCP2221A bridges attached: choose one with --bridge SERIAL|PATH ({})",
                                 bridges.size(), fmt::join(names, ", ")));
  }
  return bridges.front();
}

std::unique_ptr<HidDevice> open_hidapi_device(const HidDeviceInfo& info) {
  ensure_hidapi();
  hid_device* handle = hid_open_path(info.path.c_str());
  if (!handle)
    throw HardwareError(fmt::format(
        "cannot open MCP2221A {}: {} (permission? a udev rule granting access to hidraw 04d8:00dd is needed)",
        describe(info), to_utf8(hid_error(nullptr))));
  return std::make_unique<HidapiDevice>(handle, info);
}

}  // namespace hh::sensors
