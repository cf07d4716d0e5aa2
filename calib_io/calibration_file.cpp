// SPDX-License-Identifier: MIT
#include "calib_io/calibration_file.hpp"

#include <algorithm>
#include <cmath>
#include <string_view>
#include <vector>

#include <Eigen/LU>
#include <fmt/format.h>

#include "calib_io/calibration_json.hpp"
#include "calib_io/input_bytes.hpp"
#include "calib_io/samples_csv.hpp"
#include "common/echo.hpp"
#include "common/eigen_json.hpp"
#include "common/errors.hpp"
#include "common/sha256.hpp"

namespace hh::calib_io {
namespace {

namespace key = calibration_key;

// Where nlohmann's parser stopped, for the message: the key path of the value it was reading ("Kc[0][2]") and the
// error. A number beyond a double (1e999) is no parse error to nlohmann but an out_of_range, whose message names
// neither the file nor the key.
class ErrorLocator final : public nlohmann::json_sax<nlohmann::json> {
 public:
  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override { return open(""); }
  bool key(string_t& k) override {
    frames_.back().name = k;
    return true;
  }
  bool end_object() override { return close(); }
  bool start_array(std::size_t) override { return open("0"); }
  bool end_array() override { return close(); }
  bool parse_error(std::size_t position, const std::string& token, const nlohmann::detail::exception& e) override {
    position_ = position;
    token_ = token;
    out_of_range_ = e.id >= 400 && e.id < 500;
    return false;
  }
  [[nodiscard]] std::string key_path() const {
    std::string out;
    for (const auto& f : frames_) {
      if (f.array) {
        out += fmt::format("[{}]", f.index);
      } else if (!f.name.empty()) {
        if (!out.empty()) out += '.';
        out += f.name;
      }
    }
    return out;
  }
  std::size_t position_ = 0;
  std::string token_;
  bool out_of_range_ = false;

 private:
  struct Frame {
    bool array = false;
    std::size_t index = 0;
    std::string name;
  };
  bool open(const char* kind) {
    frames_.push_back({kind[0] == '0', 0, {}});
    return true;
  }
  bool close() {
    frames_.pop_back();
    return value();
  }
  bool value() {  // a value ended: the next one in an array has the next index
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
    return true;
  }
  std::vector<Frame> frames_;
};

// The document, or hh::InputError naming the file, the line and, where the parser got that far, the key.
nlohmann::json parse_json(std::string_view text, const std::string& path) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    ErrorLocator where;
    (void)nlohmann::json::sax_parse(text, &where);
    const auto before = text.substr(0, std::min(where.position_, text.size()));
    const auto line = 1 + std::count(before.begin(), before.end(), '\n');
    const std::string key = where.key_path();
    if (where.out_of_range_)
      throw InputError(fmt::format("{}:{}: key '{}': {} is beyond the range of a number (a double)", path, line, key,
                                   echo(where.token_)));
    throw InputError(
        fmt::format("{}:{}: not JSON{}: {}", path, line, key.empty() ? "" : " (in key '" + key + "')", e.what()));
  }
}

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
  const auto& sensors = j.at(key::results_sensors);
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
  const auto& calibrations = sensors.at(sensor).at(key::results_calibration);
  where = fmt::format("{} (sensors.{}.calibration.{})", path, sensor, model);
  if (!calibrations.contains(model)) {
    std::vector<std::string> models;
    for (const auto& [name, _] : calibrations.items()) models.push_back(name);
    throw InputError(
        fmt::format("{}: no model '{}' for sensor '{}' (has: {})", path, model, sensor, fmt::join(models, ", ")));
  }
  const auto& node = calibrations.at(model);
  if (node.contains(key::refused))
    throw InputError(fmt::format("{}: the campaign refused this calibration: {}", where,
                                 node.at(key::refused).get<std::string>()));
  return node;
}

// The model as the campaign scored it, from its calibration node and its budget list (null: no budget).
std::optional<CampaignParameters> campaign_parameters(const nlohmann::json& sensor_node, const nlohmann::json& node,
                                                      const std::string& model, const std::string& where) {
  CampaignParameters p;
  p.symmetric_gauge = node.contains("symmetric_Kc");
  const char* Kc = p.symmetric_gauge ? "symmetric_Kc" : key::Kc;
  const char* bc = p.symmetric_gauge ? "symmetric_bc" : key::bc;
  const char* sKc = p.symmetric_gauge ? "sigma_total_Kc_symmetric" : "sigma_total_Kc";
  const char* sbc = p.symmetric_gauge ? "sigma_total_bc_symmetric" : "sigma_total_bc";
  if (!node.contains(sKc) || node.at(sKc).is_null()) return std::nullopt;
  p.Kc = matrix_at(node, Kc, where);
  p.bc = vector_at(node, bc, where);
  p.sigma_total_Kc = matrix_at(node, sKc, where);
  p.sigma_total_bc = vector_at(node, sbc, where);
  const nlohmann::json budget = sensor_node.value("budget", nlohmann::json::object()).value(model, nlohmann::json());
  if (budget.is_array()) {
    const std::string at = fmt::format("{} (budget.{})", where, model);
    const char* lKc = p.symmetric_gauge ? "sigma_Kc_symmetric" : "sigma_Kc";
    const char* lbc = p.symmetric_gauge ? "sigma_bc_symmetric" : "sigma_bc";
    for (const auto& l : budget) {
      if (!l.is_object() || !l.contains("source") || !l.at("source").is_string())
        throw InputError(fmt::format("{}: a line without a 'source'", at));
      CampaignParameters::Line line;
      line.source = l.at("source").get<std::string>();
      if (line.source == "total") continue;
      line.stated = l.contains(lKc) && l.contains(lbc);
      if (line.stated) {
        line.sigma_Kc = matrix_at(l, lKc, at + "." + line.source);
        line.sigma_bc = vector_at(l, lbc, at + "." + line.source);
      }
      p.lines.push_back(std::move(line));
    }
  }
  if (!p.Kc.allFinite() || !p.bc.allFinite() || !p.sigma_total_Kc.allFinite() || !p.sigma_total_bc.allFinite())
    throw InputError(fmt::format("{}: a parameter or its σ is not finite", where));
  return p;
}

// Whether a channel name can be what it is, a column of a samples CSV: not empty, no blank at either end, no comma,
// double quote or control byte (the CSV export writes it as a field; the C header escapes it in its comments).
bool is_channel_name(const std::string& name) {
  if (name.empty() || name.size() > 200 || name.front() == ' ' || name.back() == ' ') return false;
  return std::none_of(name.begin(), name.end(), [](char ch) {
    const auto u = static_cast<unsigned char>(ch);
    return u < 0x20 || u == 0x7F || ch == ',' || ch == '"';
  });
}

// "disturbance_columns": [names] and "disturbances": {name: {coupling_uT_per_A, sigma, remanence_uT|null,
// sigma_remanence_uT, zero_tolerance_A}}, as calibration_json writes them.
std::vector<DisturbanceTerm> disturbances_at(const nlohmann::json& node, const std::string& where) {
  std::vector<DisturbanceTerm> out;
  if (!node.contains(key::disturbance_columns)) return out;
  const auto& names = node.at(key::disturbance_columns);
  if (!names.is_array() || names.empty() || names.size() > kMaxDisturbanceColumns)
    throw InputError(fmt::format("{}: key '{}': must be a list of 1 to {} column names", where,
                                 key::disturbance_columns, kMaxDisturbanceColumns));
  const nlohmann::json& all = key_at(node, key::disturbances, where);
  if (!all.is_object()) throw InputError(fmt::format("{}: key '{}': must be an object", where, key::disturbances));
  for (const auto& n : names) {
    if (!n.is_string() || !is_channel_name(n.get<std::string>()))
      throw InputError(
          fmt::format("{}: key '{}': {} is not a column name (a string, not empty, without a comma, "
                      "double quote, control byte or blank at either end)",
                      where, key::disturbance_columns, echo(n.dump(), 80)));
    DisturbanceTerm t;
    t.name = n.get<std::string>();
    for (const auto& before : out)
      if (before.name == t.name)
        throw InputError(fmt::format("{}: key '{}': '{}' is named twice", where, key::disturbance_columns, t.name));
    const std::string at = fmt::format("{}: key '{}.{}'", where, key::disturbances, t.name);
    if (!all.contains(t.name) || !all.at(t.name).is_object())
      throw InputError(fmt::format("{}: missing ({} names it)", at, key::disturbance_columns));
    const nlohmann::json& d = all.at(t.name);
    const std::string inner = fmt::format("{} ({}.{})", where, key::disturbances, t.name);
    t.coupling_uT_per_A = vector_at(d, key::coupling_uT_per_A, inner);
    if (d.contains(key::sigma)) t.sigma_uT_per_A = vector_at(d, key::sigma, inner);
    if (d.contains(key::remanence_uT) && !d.at(key::remanence_uT).is_null()) {
      t.remanence_uT = vector_at(d, key::remanence_uT, inner);
      if (d.contains(key::sigma_remanence_uT) && !d.at(key::sigma_remanence_uT).is_null())
        t.sigma_remanence_uT = vector_at(d, key::sigma_remanence_uT, inner);
    }
    if (!d.contains(key::zero_tolerance_A) || !d.at(key::zero_tolerance_A).is_number() ||
        !(d.at(key::zero_tolerance_A).get<double>() >= 0) ||
        !std::isfinite(d.at(key::zero_tolerance_A).get<double>()))
      throw InputError(fmt::format("{}.{}: must be a number of amperes, 0 or more", at, key::zero_tolerance_A));
    t.zero_tolerance_A = d.at(key::zero_tolerance_A).get<double>();
    if (!t.coupling_uT_per_A.allFinite() || !t.sigma_uT_per_A.allFinite() ||
        (t.remanence_uT && !t.remanence_uT->allFinite()) || !t.sigma_remanence_uT.allFinite())
      throw InputError(fmt::format("{}: not finite", at));
    out.push_back(t);
  }
  return out;
}

// The "model" of one calibration: absent or "?" (a bare {"Kc", "bc"}, or an export of one) is none.
std::optional<Model> model_of(const nlohmann::json& j, const std::string& path) {
  const std::string text = j.value(key::model, std::string("?"));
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
  const nlohmann::json j = parse_json(bytes.text(), path);
  if (!j.is_object()) throw InputError(fmt::format("{}: not a JSON object", path));
  std::string where = path;
  const nlohmann::json* node = &j;
  try {
    if (j.contains(key::results_sensors)) {  // a campaign's results.json
      const std::string m = model.empty() ? to_string(Model::vector) : model;
      c.sensor = sensor;
      node = &campaign_node(j, path, c.sensor, m, where);
      c.model = parse_model(m);  // a key of results.json's calibration: one of kCampaignModels
      c.campaign = campaign_parameters(j.at("sensors").at(c.sensor), *node, m, where);
      const nlohmann::json run = j.value("run", nlohmann::json::object());
      c.run = run;
      c.provenance = {{key::software_version, run.value(key::software_version, nlohmann::json(nullptr))},
                      {key::git_revision, run.value(key::git_revision, nlohmann::json(nullptr))},
                      {key::run_started_utc, run.value("started_utc", nlohmann::json(nullptr))},
                      {"scenario_sha256", run.value("scenario_sha256", nlohmann::json(nullptr))}};
    } else {
      if (single == SingleCalibration::refuse_selection && (!sensor.empty() || !model.empty()))
        throw InputError(
            fmt::format("{}: --sensor and --model are for a campaign's results.json; this is one "
                        "calibration",
                        path));
      if (single == SingleCalibration::belongs_to_sensor) c.sensor = sensor;
      c.model = model_of(j, path);
      const nlohmann::json& from =
          j.contains(key::provenance) ? j.at(key::provenance) : j;  // an export, or calibrate
      for (const char* k : {key::software_version, key::git_revision, key::created_utc, key::input})
        if (from.contains(k)) c.provenance[k] = from.at(k);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: unexpected layout: {}", path, e.what()));
  }
  c.source = where;
  c.Kc = matrix_at(*node, key::Kc, where);
  c.bc = vector_at(*node, key::bc, where);
  if (node->contains(key::sigma_Kc)) c.sigma_Kc = matrix_at(*node, key::sigma_Kc, where);
  if (node->contains(key::sigma_bc)) c.sigma_bc = vector_at(*node, key::sigma_bc, where);
  if (node->contains(key::temperature) && node->at(key::temperature).is_object()) {  // harness calibration export
    const nlohmann::json& t = node->at(key::temperature);
    TemperatureTerms terms;
    if (!t.contains(key::reference_C) || !t.at(key::reference_C).is_number())
      throw InputError(fmt::format("{}: key 'temperature.reference_C': must be a number (°C)", where));
    terms.reference_C = t.at(key::reference_C).get<double>();
    terms.Kc_per_C = matrix_at(t, key::Kc_per_C, where);
    terms.bc_per_C = vector_at(t, key::bc_per_C, where);
    if (t.contains(key::sigma_Kc_per_C)) terms.sigma_Kc_per_C = matrix_at(t, key::sigma_Kc_per_C, where);
    if (t.contains(key::sigma_bc_per_C)) terms.sigma_bc_per_C = vector_at(t, key::sigma_bc_per_C, where);
    c.temperature = terms;
  } else if (node->contains(key::Kc_per_C)) {
    TemperatureTerms t;
    if (!node->contains(key::reference_temperature_C) || !node->at(key::reference_temperature_C).is_number())
      throw InputError(fmt::format("{}: key 'reference_temperature_C': must be a number (°C)", where));
    t.reference_C = node->at(key::reference_temperature_C).get<double>();
    t.Kc_per_C = matrix_at(*node, key::Kc_per_C, where);
    t.bc_per_C = vector_at(*node, key::bc_per_C, where);
    if (node->contains(key::sigma_Kc_per_C)) t.sigma_Kc_per_C = matrix_at(*node, key::sigma_Kc_per_C, where);
    if (node->contains(key::sigma_bc_per_C)) t.sigma_bc_per_C = vector_at(*node, key::sigma_bc_per_C, where);
    c.temperature = t;
  }
  c.disturbances = disturbances_at(*node, where);
  if (!c.Kc.allFinite() || !c.bc.allFinite()) throw InputError(fmt::format("{}: Kc or bc is not finite", where));
  // Kc maps µT to µT (|det| near 1): one this close to singular cannot be a magnetometer's calibration.
  if (std::abs(c.Kc.determinant()) < 1e-6) throw InputError(fmt::format("{}: Kc is singular", where));
  return c;
}

nlohmann::json campaign_document(const std::string& path) {
  const calib_io::InputBytes bytes(path);
  nlohmann::json j = parse_json(bytes.text(), path);
  if (!j.is_object() || !j.contains("sensors") || !j.at("sensors").is_object())
    throw InputError(fmt::format("{}: missing key 'sensors' (not a campaign's results.json)", path));
  return j;
}

std::vector<std::string> campaign_sensors(const std::string& path) {
  const nlohmann::json j = campaign_document(path);
  std::vector<std::string> names;
  for (const auto& [name, _] : j.at("sensors").items()) names.push_back(name);
  return names;
}

}  // namespace hh::calib_io
