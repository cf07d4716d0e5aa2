// SPDX-License-Identifier: MIT
#include "sensors/sample_json.hpp"

#include "common/eigen_json.hpp"

namespace hh::sensors {

void to_json(nlohmann::json& j, const Rm3100Settings& s) {
  j = {{"sensor", "rm3100"},
       {"address", s.address},
       {"cycle_count", s.cycle_count},
       {"mode", s.continuous ? "continuous" : "single"},
       {"tmrc", s.tmrc}};
}

void to_json(nlohmann::json& j, const Mmc5983Settings& s) {
  j = {{"sensor", "mmc5983"},
       {"address", s.address},
       {"bandwidth_hz", s.bandwidth_hz},
       {"set_reset", s.set_reset},
       {"continuous_frequency_hz", s.continuous_frequency_hz}};
}

void to_json(nlohmann::json& j, const SensorSettings& s) {
  std::visit([&j](const auto& v) { to_json(j, v); }, s);
}

void to_json(nlohmann::json& j, const SampleFlags& f) {
  j = {{"saturated", f.saturated}, {"stale", f.stale}, {"frozen", f.frozen}};
}

void to_json(nlohmann::json& j, const Sample& s) {
  j = {{"sensor", std::string(to_string(s.sensor))},
       {"t_s", s.t_s},
       {"field_uT", json_of(s.field_uT)},
       {"raw_counts", s.raw_counts},
       {"flags", s.flags},
       {"identical_run", s.identical_run},
       {"settings", s.settings}};
  if (s.raw_set_counts) j["raw_set_counts"] = *s.raw_set_counts;
  if (s.raw_reset_counts) j["raw_reset_counts"] = *s.raw_reset_counts;
  if (s.bridge_offset_uT) j["bridge_offset_uT"] = json_of(*s.bridge_offset_uT);
}

}  // namespace hh::sensors
