// SPDX-License-Identifier: MIT
#include "reports/identity_section.hpp"

#include <map>

#include <fmt/format.h>

#include "common/html_escape.hpp"
#include "reports/svg_plot.hpp"
#include "store/vocabulary.hpp"

namespace hh::reports {
namespace {

nlohmann::json parsed(const std::optional<std::string>& text) {
  if (!text) return nullptr;
  // A run store is read as it is: a value that is not JSON is shown as text rather than refused.
  auto j = nlohmann::json::parse(*text, nullptr, false);
  return j.is_discarded() ? nlohmann::json(*text) : j;
}

std::string text_of(const nlohmann::json& v) {
  if (v.is_null()) return "—";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "on" : "off";
  if (v.is_array()) {
    std::string out;
    for (const auto& e : v) out += (out.empty() ? "" : " / ") + text_of(e);
    return out;
  }
  return v.dump();
}

}  // namespace

nlohmann::json sensor_identity_json(const analysis::RunRecord& record, const std::string& sensor) {
  const auto description = record.meta_value(store::meta_key::sensor_description(sensor));
  const nlohmann::json settings = parsed(record.meta_value(store::meta_key::sensor_settings(sensor)));
  nlohmann::json j = {{"description", description ? nlohmann::json(*description) : nlohmann::json(nullptr)},
                      {"chip", nullptr},
                      {"address", nullptr},
                      {"bridge", nullptr},
                      {"settings", settings}};
  if (settings.is_object()) {
    if (settings.contains("sensor")) j["chip"] = settings["sensor"];
    if (settings.contains("address") && settings["address"].is_number_integer())
      j["address"] = fmt::format("0x{:02X}", settings["address"].get<int>());
  }
  if (const auto bridge = record.meta_value(store::meta_key::sensor_bridge(sensor))) {
    j["bridge"] = *bridge;
  } else if (description) {
    // A store recorded before the bridge was kept apart: the drivers describe themselves as "<CHIP> at <address>
    // on <bus>", the bus naming the bridge and its serial.
    if (const auto on = description->find(" on "); on != std::string::npos) j["bridge"] = description->substr(on + 4);
  }
  return j;
}

nlohmann::json supplies_json(const analysis::RunRecord& record) {
  const nlohmann::json j = parsed(record.meta_value(store::meta_key::supplies));
  return j.is_array() ? j : nlohmann::json(nullptr);
}

std::string sensor_identity_table(const analysis::RunRecord& record, const std::string& sensor) {
  const nlohmann::json id = sensor_identity_json(record, sensor);
  std::string s = "<div class=\"wide\"><table class=\"identity\"><tbody>";
  const auto row = [&s](const char* label, const std::string& value) {
    s += fmt::format("<tr><th class=\"l\">{}</th><td class=\"l mono\">{}</td></tr>", label, html_escape(value));
  };
  row("Device", text_of(id["description"]));
  row("Chip", text_of(id["chip"]));
  row("I2C address", text_of(id["address"]));
  row("Bridge", text_of(id["bridge"]));
  const nlohmann::json& settings = id["settings"];
  if (settings.is_object()) {
    // The chip's settings as the driver applied them (sensors/sample_json.cpp writes these keys).
    for (const auto& [k, v] : settings.items()) {
      if (k == "sensor" || k == "address") continue;
      static const std::map<std::string, std::string, std::less<>> labels{
          {"cycle_count", "Cycle count x / y / z"},
          {"set_reset", "SET/RESET"},
          {"bandwidth_hz", "Bandwidth (Hz)"},
          {"continuous_frequency_hz", "Continuous rate (Hz, 0: single)"},
          {"mode", "Mode"},
          {"tmrc", "TMRC (continuous-mode rate code)"}};
      const auto named = labels.find(k);
      const std::string label = named != labels.end() ? named->second : k;
      s += fmt::format("<tr><th class=\"l\">{}</th><td class=\"l mono\">{}</td></tr>", html_escape(label),
                       html_escape(text_of(v)));
    }
  } else {
    row("Settings", settings.is_null() ? "not recorded" : text_of(settings));
  }
  return s + "</tbody></table></div>";
}

std::string supplies_table(const analysis::RunRecord& record) {
  const nlohmann::json supplies = supplies_json(record);
  std::string s = "<h3>Coil supplies</h3>";
  if (supplies.is_null())
    return s +
           "<p class=\"muted\">Not recorded (a run without a cage, or a run store from before the supplies' "
           "identities were recorded).</p>";
  s += "<div class=\"wide\"><table><thead><tr><th class=\"l\">Axis</th><th class=\"l\">Supply</th><th "
       "class=\"l\">Model</th><th>Model code</th><th class=\"l\">Serial, firmware</th></tr></thead><tbody>";
  for (const auto& e : supplies) {
    const auto field = [&e](const char* k) { return e.is_object() && e.contains(k) ? text_of(e[k]) : "—"; };
    s += fmt::format(
        "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td><td "
        "class=\"l mono\">{}</td></tr>",
        html_escape(field("axis")), html_escape(field("name")), html_escape(field("model")),
        html_escape(field("model_code")), html_escape(field("detail")));
  }
  return s + "</tbody></table></div>";
}

}  // namespace hh::reports
