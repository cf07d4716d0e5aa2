// SPDX-License-Identifier: MIT
#include "store/sim_truth.hpp"

#include <Eigen/LU>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/eigen_json.hpp"
#include "common/errors.hpp"

namespace hh::store {
namespace {

using nlohmann::json;

// The typed keys, then the details the typed fields do not hold.
json with_details(json typed, const json& details) {
  for (const auto& [k, v] : details.items())
    if (!typed.contains(k)) typed[k] = v;
  return typed;
}

// Reads one document; every failure names the sim_truth key and the JSON key.
class Reader {
 public:
  Reader(std::string key, const std::string& text) : key_(std::move(key)) {
    try {
      j_ = json::parse(text);
    } catch (const json::exception& e) {
      throw InputError(fmt::format("run.sqlite sim_truth '{}': not JSON: {}", key_, e.what()));
    }
    if (!j_.is_object()) throw InputError(fmt::format("run.sqlite sim_truth '{}': not a JSON object", key_));
  }
  [[nodiscard]] bool has(const char* name) const { return j_.contains(name) && !j_.at(name).is_null(); }
  template <typename T>
  T get(const char* name) const {
    if (!j_.contains(name)) fail(name, "missing");
    try {
      return j_.at(name).get<T>();
    } catch (const json::exception& e) {
      fail(name, e.what());
    }
  }
  [[nodiscard]] Eigen::Vector3d vec(const char* name) const {
    const auto v = get<std::vector<double>>(name);
    if (v.size() != 3) fail(name, "not 3 numbers");
    return {v[0], v[1], v[2]};
  }
  [[nodiscard]] Eigen::Matrix3d mat(const char* name) const {
    const auto rows = get<std::vector<std::vector<double>>>(name);
    Eigen::Matrix3d m;
    if (rows.size() != 3) fail(name, "not 3 rows");
    for (int r = 0; r < 3; ++r) {
      if (rows[static_cast<std::size_t>(r)].size() != 3) fail(name, "not 3 columns");
      for (int c = 0; c < 3; ++c) m(r, c) = rows[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
    }
    return m;
  }
  template <typename T>
  std::optional<T> optional(const char* name, T (Reader::*read)(const char*) const) const {
    return has(name) ? std::optional<T>((this->*read)(name)) : std::nullopt;
  }
  [[nodiscard]] double number(const char* name) const { return get<double>(name); }
  // Every key the typed reader did not take, given the keys the typed writer produces.
  [[nodiscard]] json rest(const json& typed) const {
    json out = json::object();
    for (const auto& [k, v] : j_.items())
      if (!typed.contains(k)) out[k] = v;
    return out;
  }

 private:
  [[noreturn]] void fail(const char* name, const std::string& why) const {
    throw InputError(fmt::format("run.sqlite sim_truth '{}': key '{}': {}", key_, name, why));
  }
  std::string key_;
  json j_;
};

json typed_cage_json(const CageTruth& t) {
  json j = {{"seed", t.seed},
            {"coil_matrix_uT_per_A", json_of(t.coil_matrix_uT_per_A)},
            {"ambient_base_uT", json_of(t.ambient_base_uT)},
            {"ambient_offset_uT", json_of(t.ambient_offset_uT)},
            {"ambient_drift_amplitude_uT", t.ambient_drift_amplitude_uT},
            {"ambient_drift_period_s", t.ambient_drift_period_s},
            {"supply_gain", json_of(t.supply_gain)}};
  if (t.configured_coil_matrix_uT_per_A)
    j["configured_coil_matrix_uT_per_A"] = json_of(*t.configured_coil_matrix_uT_per_A);
  if (t.configured_ambient_uT) j["configured_ambient_uT"] = json_of(*t.configured_ambient_uT);
  return j;
}

CageTruth read_cage(const Reader& r) {
  CageTruth t;
  t.seed = r.get<std::uint64_t>("seed");
  t.coil_matrix_uT_per_A = r.mat("coil_matrix_uT_per_A");
  t.ambient_base_uT = r.vec("ambient_base_uT");
  t.ambient_offset_uT = r.vec("ambient_offset_uT");
  t.ambient_drift_amplitude_uT = r.number("ambient_drift_amplitude_uT");
  t.ambient_drift_period_s = r.number("ambient_drift_period_s");
  t.supply_gain = r.vec("supply_gain");
  t.configured_coil_matrix_uT_per_A = r.optional("configured_coil_matrix_uT_per_A", &Reader::mat);
  t.configured_ambient_uT = r.optional("configured_ambient_uT", &Reader::vec);
  t.details = r.rest(typed_cage_json(t));
  return t;
}

json cage_json(const CageTruth& t) { return with_details(typed_cage_json(t), t.details); }

json typed_sensor_json(const SensorTruth& t) {
  json j = {{"sensor", t.name},
            {"address", t.address},
            {"seed", t.seed},
            {"sensor_from_cage", json_of(t.sensor_from_cage)},
            {"rotation", json_of(t.sensor_from_cage)},
            {"soft_iron", json_of(t.soft_iron)},
            {"hard_iron_uT", json_of(t.hard_iron_uT)},
            {"K", json_of(t.K)},
            {"b_uT", json_of(t.b_uT)},
            {"noise_uT_rms", json_of(t.noise_uT_rms)},
            {"lsb_uT", json_of(t.lsb_uT)},
            {"saturation_uT", t.saturation_uT},
            {"fault", t.fault},
            {"fault_from_s", t.fault_from_s}};
  if (t.noise_uT) j["noise_uT"] = *t.noise_uT;
  if (t.bridge_offset_uT) j["bridge_offset_uT"] = json_of(*t.bridge_offset_uT);
  if (t.offset_tempco_uT_per_C) j["offset_tempco_uT_per_C"] = json_of(*t.offset_tempco_uT_per_C);
  if (t.temperature_C) j["temperature_C"] = *t.temperature_C;
  return j;
}

SensorTruth read_sensor(const Reader& r, std::string name) {
  SensorTruth t;
  t.name = std::move(name);
  t.address = r.get<int>("address");
  t.seed = r.get<std::uint64_t>("seed");
  t.sensor_from_cage = r.mat("sensor_from_cage");
  t.soft_iron = r.mat("soft_iron");
  t.hard_iron_uT = r.vec("hard_iron_uT");
  t.K = r.mat("K");
  t.b_uT = r.vec("b_uT");
  t.noise_uT_rms = r.vec("noise_uT_rms");
  t.lsb_uT = r.vec("lsb_uT");
  t.saturation_uT = r.number("saturation_uT");
  t.noise_uT = r.optional("noise_uT", &Reader::number);
  t.bridge_offset_uT = r.optional("bridge_offset_uT", &Reader::vec);
  t.offset_tempco_uT_per_C = r.optional("offset_tempco_uT_per_C", &Reader::vec);
  t.temperature_C = r.optional("temperature_C", &Reader::number);
  t.fault = r.get<std::string>("fault");
  t.fault_from_s = r.number("fault_from_s");
  t.details = r.rest(typed_sensor_json(t));
  return t;
}

json sensor_json(const SensorTruth& t) { return with_details(typed_sensor_json(t), t.details); }

}  // namespace

IdealCalibration ideal_calibration(const Eigen::Matrix3d& K, const Eigen::Vector3d& b) {
  IdealCalibration c;
  c.Kc = K.inverse();
  c.bc = -c.Kc * b;
  return c;
}

const SensorTruth* SimTruth::sensor(std::string_view name) const {
  for (const auto& s : sensors)
    if (s.name == name) return &s;
  return nullptr;
}

std::map<std::string, std::string> to_entries(const SimTruth& truth) {
  std::map<std::string, std::string> out;
  if (truth.cage) out.emplace(kCageTruthKey, cage_json(*truth.cage).dump());
  for (const auto& s : truth.sensors) out.emplace(std::string(kSensorTruthPrefix) + s.name, sensor_json(s).dump());
  return out;
}

SimTruth from_entries(const std::map<std::string, std::string>& entries) {
  SimTruth truth;
  for (const auto& [key, text] : entries) {
    if (key == kCageTruthKey) {
      truth.cage = read_cage(Reader(key, text));
    } else if (key.starts_with(kSensorTruthPrefix)) {
      truth.sensors.push_back(read_sensor(Reader(key, text), key.substr(kSensorTruthPrefix.size())));
    }
  }
  return truth;
}

}  // namespace hh::store
