#include "sensors/sim/sensor_truth.hpp"

namespace hh::sensors::sim {
namespace {
nlohmann::json vec(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }
nlohmann::json mat(const Eigen::Matrix3d& m) {
  auto rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(nlohmann::json::array({m(r, 0), m(r, 1), m(r, 2)}));
  return rows;
}
}  // namespace

void to_json(nlohmann::json& j, const SensorTruth& t) {
  j = {{"sensor", std::string(sensor_name(t.sensor))},
       {"address", t.address},
       {"seed", t.seed},
       {"sensor_from_cage", mat(t.sensor_from_cage)},
       {"soft_iron", mat(t.soft_iron)},
       {"hard_iron_uT", vec(t.hard_iron_uT)},
       {"K", mat(t.K)},
       {"b_uT", vec(t.b_uT)},
       {"noise_uT_rms", vec(t.noise_uT_rms)},
       {"lsb_uT", vec(t.lsb_uT)},
       {"saturation_uT", t.saturation_uT},
       {"fault", t.fault},
       {"fault_from_s", t.fault_from_s}};
  if (t.bridge_offset_uT) j["bridge_offset_uT"] = vec(*t.bridge_offset_uT);
  if (t.offset_tempco_uT_per_C) j["offset_tempco_uT_per_C"] = vec(*t.offset_tempco_uT_per_C);
  if (t.temperature_C) j["temperature_C"] = *t.temperature_C;
  j["position_m"] = vec(t.position_m);
  j["quadratic_per_uT"] = vec(t.quadratic_per_uT);
  j["cubic_per_uT2"] = vec(t.cubic_per_uT2);
  j["sensitivity_tempco_per_C"] = vec(t.sensitivity_tempco_per_C);
  j["board_offset_tempco_uT_per_C"] = vec(t.board_offset_tempco_uT_per_C);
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
