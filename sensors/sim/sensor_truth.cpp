// SPDX-License-Identifier: MIT
#include "sensors/sim/sensor_truth.hpp"

#include "common/eigen_json.hpp"

namespace hh::sensors::sim {

void to_json(nlohmann::json& j, const SensorTruth& t) {
  j = {{"sensor", std::string(to_string(t.sensor))},
       {"address", t.address},
       {"seed", t.seed},
       {"sensor_from_cage", json_of(t.sensor_from_cage)},
       {"soft_iron", json_of(t.soft_iron)},
       {"hard_iron_uT", json_of(t.hard_iron_uT)},
       {"K", json_of(t.K)},
       {"b_uT", json_of(t.b_uT)},
       {"noise_uT_rms", json_of(t.noise_uT_rms)},
       {"lsb_uT", json_of(t.lsb_uT)},
       {"saturation_uT", t.saturation_uT},
       {"fault", t.fault},
       {"fault_from_s", t.fault_from_s}};
  if (t.bridge_offset_uT) j["bridge_offset_uT"] = json_of(*t.bridge_offset_uT);
  if (t.offset_tempco_uT_per_C) j["offset_tempco_uT_per_C"] = json_of(*t.offset_tempco_uT_per_C);
  if (t.temperature_C) j["temperature_C"] = *t.temperature_C;
  j["position_m"] = json_of(t.position_m);
  j["quadratic_per_uT"] = json_of(t.quadratic_per_uT);
  j["cubic_per_uT2"] = json_of(t.cubic_per_uT2);
  j["sensitivity_tempco_per_C"] = json_of(t.sensitivity_tempco_per_C);
  j["board_offset_tempco_uT_per_C"] = json_of(t.board_offset_tempco_uT_per_C);
  j["flicker_corner_hz"] = t.flicker_corner_hz;
  j["sample_jitter_s"] = t.sample_jitter_s;
  j["board_temperature_C"] = t.board_temperature_C;
  const auto& p = t.temperature_profile;
  j["temperature_profile"] = {{"start_C", p[0]},      {"drift_C_per_h", p[1]}, {"warmup_C", p[2]},
                              {"warmup_tau_s", p[3]}, {"swing_C", p[4]},       {"swing_period_s", p[5]}};
  if (t.hysteresis_threshold_uT) j["hysteresis_threshold_uT"] = *t.hysteresis_threshold_uT;
  if (t.hysteresis_offset_uT) j["hysteresis_offset_uT"] = *t.hysteresis_offset_uT;
}

}  // namespace hh::sensors::sim
