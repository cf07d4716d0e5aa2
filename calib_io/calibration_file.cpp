// SPDX-License-Identifier: MIT
#include "calib_io/calibration_file.hpp"

#include <cmath>

#include <Eigen/LU>
#include <fmt/format.h>

#include "calib_io/input_bytes.hpp"
#include "common/eigen_json.hpp"
#include "common/errors.hpp"
#include "common/sha256.hpp"

namespace hh::calib_io {
namespace {

const nlohmann::json& key_at(const nlohmann::json& node, const char* key, const std::string& where) {
  if (!node.contains(key)) throw InputError(fmt::format("{}: missing key '{}'", where, key));
  return node.at(key);
}

Eigen::Matrix3d matrix_at(const nlohmann::json& node, const char* key, const std::string& where) {
  return matrix3_of(key_at(node, key, where), fmt::format("{}: key '{}'", where, key));
}

Eigen::Vector3d vector_at(const nlohmann::json& node, const char* key, const std::string& where) {
  return vector3_of(key_at(node, key, where), fmt::format("{}: key '{}'", where, key));
}

// The node holding Kc and bc in a results.json.
// `sensor` in: the caller's choice ("" for the only one); out: the sensor read.
const nlohmann::json& campaign_node(const nlohmann::json& j, const std::string& path, std::string& sensor,
                                    const std::string& model, std::string& where) {
  const auto& sensors = j.at("sensors");
  if (!sensors.is_object() || sensors.empty()) throw InputError(fmt::format("{}: 'sensors' holds no sensor", path));
  std::vector<std::string> names;
  for (const auto& [name, _] : sensors.items()) names.push_back(name);
  if (sensor.empty()) {
    if (names.size() != 1)
      throw InputError(fmt::format("{}: holds sensors {}: choose one with --sensor", path, fmt::join(names, ", ")));
    sensor = names.front();
  }
  if (!sensors.contains(sensor))
    throw InputError(fmt::format("{}: no sensor '{}' (has: {})", path, sensor, fmt::join(names, ", ")));
  const auto& calibrations = sensors.at(sensor).at("calibration");
  where = fmt::format("{} (sensors.{}.calibration.{})", path, sensor, model);
  if (!calibrations.contains(model)) {
    std::vector<std::string> models;
    for (const auto& [name, _] : calibrations.items()) models.push_back(name);
    throw InputError(
        fmt::format("{}: no model '{}' for sensor '{}' (has: {})", path, model, sensor, fmt::join(models, ", ")));
  }
  const auto& node = calibrations.at(model);
  if (node.contains("refused"))
    throw InputError(
        fmt::format("{}: the campaign refused this calibration: {}", where, node.at("refused").get<std::string>()));
  return node;
}

// "disturbance_columns": [names] and "disturbances": {name: {coupling_uT_per_A, sigma, remanence_uT|null,
// sigma_remanence_uT, zero_tolerance_A}}, as harness calibrate --json writes them.
std::vector<DisturbanceTerm> disturbances_at(const nlohmann::json& node, const std::string& where) {
  std::vector<DisturbanceTerm> out;
  if (!node.contains("disturbance_columns")) return out;
  const auto& names = node.at("disturbance_columns");
  if (!names.is_array() || names.empty() || names.size() > 16)
    throw InputError(fmt::format("{}: key 'disturbance_columns': must be a list of 1 to 16 column names", where));
  const nlohmann::json& all = key_at(node, "disturbances", where);
  if (!all.is_object()) throw InputError(fmt::format("{}: key 'disturbances': must be an object", where));
  for (const auto& n : names) {
    if (!n.is_string()) throw InputError(fmt::format("{}: key 'disturbance_columns': names must be strings", where));
    DisturbanceTerm t;
    t.name = n.get<std::string>();
    const std::string at = fmt::format("{}: key 'disturbances.{}'", where, t.name);
    if (!all.contains(t.name) || !all.at(t.name).is_object())
      throw InputError(fmt::format("{}: missing (disturbance_columns names it)", at));
    const nlohmann::json& d = all.at(t.name);
    const std::string inner = fmt::format("{} (disturbances.{})", where, t.name);
    t.coupling_uT_per_A = vector_at(d, "coupling_uT_per_A", inner);
    if (d.contains("sigma")) t.sigma_uT_per_A = vector_at(d, "sigma", inner);
    if (d.contains("remanence_uT") && !d.at("remanence_uT").is_null()) {
      t.remanence_uT = vector_at(d, "remanence_uT", inner);
      if (d.contains("sigma_remanence_uT")) t.sigma_remanence_uT = vector_at(d, "sigma_remanence_uT", inner);
    }
    if (!d.contains("zero_tolerance_A") || !d.at("zero_tolerance_A").is_number() ||
        !(d.at("zero_tolerance_A").get<double>() >= 0) || !std::isfinite(d.at("zero_tolerance_A").get<double>()))
      throw InputError(fmt::format("{}.zero_tolerance_A: must be a number of amperes, 0 or more", at));
    t.zero_tolerance_A = d.at("zero_tolerance_A").get<double>();
    if (!t.coupling_uT_per_A.allFinite() || (t.remanence_uT && !t.remanence_uT->allFinite()))
      throw InputError(fmt::format("{}: not finite", at));
    out.push_back(t);
  }
  return out;
}

// The "model" of one calibration: absent or "?" (a bare {"Kc", "bc"}, or an export of one) is none.
std::optional<Model> model_of(const nlohmann::json& j, const std::string& path) {
  const std::string text = j.value("model", std::string("?"));
  if (text == "?") return std::nullopt;
  return required(parse_model(text), fmt::format("{}: key 'model'", path), "model", text);
}

}  // namespace

std::vector<std::string> LoadedCalibration::disturbance_names() const {
  std::vector<std::string> out;
  for (const auto& d : disturbances) out.push_back(d.name);
  return out;
}

Eigen::Vector3d LoadedCalibration::undisturbed(const Eigen::Vector3d& raw, const Eigen::VectorXd& current_A,
                                               const Eigen::VectorXd& state) const {
  Eigen::Vector3d out = raw;
  for (std::size_t j = 0; j < disturbances.size(); ++j) {
    const auto k = static_cast<Eigen::Index>(j);
    out -= disturbances[j].coupling_uT_per_A * current_A[k];
    if (disturbances[j].remanence_uT) out -= *disturbances[j].remanence_uT * state[k];
  }
  return out;
}

Eigen::Matrix3d LoadedCalibration::Kc_at(double temperature_C) const {
  return temperature ? Eigen::Matrix3d(Kc + (temperature_C - temperature->reference_C) * temperature->Kc_per_C) : Kc;
}

Eigen::Vector3d LoadedCalibration::bc_at(double temperature_C) const {
  return temperature ? Eigen::Vector3d(bc + (temperature_C - temperature->reference_C) * temperature->bc_per_C) : bc;
}

LoadedCalibration load_calibration(const std::string& path, const std::string& sensor, const std::string& model,
                                   SingleCalibration single) {
  const calib_io::InputBytes bytes(path);
  LoadedCalibration c;
  c.file_sha256 = sha256_hex(bytes.text());
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(bytes.text());
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(fmt::format("{}: not JSON: {}", path, e.what()));
  }
  if (!j.is_object()) throw InputError(fmt::format("{}: not a JSON object", path));
  std::string where = path;
  const nlohmann::json* node = &j;
  try {
    if (j.contains("sensors")) {  // a campaign's results.json
      const std::string m = model.empty() ? to_string(Model::vector) : model;
      c.sensor = sensor;
      node = &campaign_node(j, path, c.sensor, m, where);
      c.model = parse_model(m);  // a key of results.json's calibration: one of kCampaignModels
      const nlohmann::json run = j.value("run", nlohmann::json::object());
      c.provenance = {{"software_version", run.value("software_version", nlohmann::json(nullptr))},
                      {"git_revision", run.value("git_revision", nlohmann::json(nullptr))},
                      {"run_started_utc", run.value("started_utc", nlohmann::json(nullptr))},
                      {"scenario_sha256", run.value("scenario_sha256", nlohmann::json(nullptr))}};
    } else {
      if (single == SingleCalibration::refuse_selection && (!sensor.empty() || !model.empty()))
        throw InputError(
            fmt::format("{}: --sensor and --model are for a campaign's results.json; this is one "
                        "calibration",
                        path));
      if (single == SingleCalibration::belongs_to_sensor) c.sensor = sensor;
      c.model = model_of(j, path);
      const nlohmann::json& from = j.contains("provenance") ? j.at("provenance") : j;  // an export, or calibrate
      for (const char* key : {"software_version", "git_revision", "created_utc", "input"})
        if (from.contains(key)) c.provenance[key] = from.at(key);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: unexpected layout: {}", path, e.what()));
  }
  c.source = where;
  c.Kc = matrix_at(*node, "Kc", where);
  c.bc = vector_at(*node, "bc", where);
  if (node->contains("sigma_Kc")) c.sigma_Kc = matrix_at(*node, "sigma_Kc", where);
  if (node->contains("sigma_bc")) c.sigma_bc = vector_at(*node, "sigma_bc", where);
  if (node->contains("temperature") && node->at("temperature").is_object()) {  // harness calibration export
    const nlohmann::json& t = node->at("temperature");
    TemperatureTerms terms;
    if (!t.contains("reference_C") || !t.at("reference_C").is_number())
      throw InputError(fmt::format("{}: key 'temperature.reference_C': must be a number (°C)", where));
    terms.reference_C = t.at("reference_C").get<double>();
    terms.Kc_per_C = matrix_at(t, "Kc_per_C", where);
    terms.bc_per_C = vector_at(t, "bc_per_C", where);
    if (t.contains("sigma_Kc_per_C")) terms.sigma_Kc_per_C = matrix_at(t, "sigma_Kc_per_C", where);
    if (t.contains("sigma_bc_per_C")) terms.sigma_bc_per_C = vector_at(t, "sigma_bc_per_C", where);
    c.temperature = terms;
  } else if (node->contains("Kc_per_C")) {
    TemperatureTerms t;
    if (!node->contains("reference_temperature_C") || !node->at("reference_temperature_C").is_number())
      throw InputError(fmt::format("{}: key 'reference_temperature_C': must be a number (°C)", where));
    t.reference_C = node->at("reference_temperature_C").get<double>();
    t.Kc_per_C = matrix_at(*node, "Kc_per_C", where);
    t.bc_per_C = vector_at(*node, "bc_per_C", where);
    if (node->contains("sigma_Kc_per_C")) t.sigma_Kc_per_C = matrix_at(*node, "sigma_Kc_per_C", where);
    if (node->contains("sigma_bc_per_C")) t.sigma_bc_per_C = vector_at(*node, "sigma_bc_per_C", where);
    c.temperature = t;
  }
  c.disturbances = disturbances_at(*node, where);
  if (!c.Kc.allFinite() || !c.bc.allFinite()) throw InputError(fmt::format("{}: Kc or bc is not finite", where));
  // Kc maps µT to µT (|det| near 1): one this close to singular cannot be a magnetometer's calibration.
  if (std::abs(c.Kc.determinant()) < 1e-6) throw InputError(fmt::format("{}: Kc is singular", where));
  return c;
}

}  // namespace hh::calib_io
