#include "runner/magnetometer_reference.hpp"

#include <fstream>

#include <Eigen/LU>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/errors.hpp"

namespace hh::runner {
namespace {

Eigen::Matrix3d matrix_of(const nlohmann::json& j, const std::string& where) {
  Eigen::Matrix3d m;
  if (!j.is_array() || j.size() != 3) throw InputError(where + ": Kc must be 3 rows of 3 numbers");
  for (int r = 0; r < 3; ++r) {
    const auto& row = j[static_cast<std::size_t>(r)];
    if (!row.is_array() || row.size() != 3) throw InputError(where + ": Kc must be 3 rows of 3 numbers");
    for (int c = 0; c < 3; ++c) {
      if (!row[static_cast<std::size_t>(c)].is_number()) throw InputError(where + ": Kc holds a non-number");
      m(r, c) = row[static_cast<std::size_t>(c)].get<double>();
    }
  }
  return m;
}

Eigen::Vector3d vector_of(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number())
    throw InputError(where + ": bc must be 3 numbers (µT)");
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

}  // namespace

ReferenceCalibration load_reference_calibration(const std::filesystem::path& file, const std::string& sensor) {
  std::ifstream in(file);
  if (!in) throw InputError(fmt::format("{}: cannot open the reference calibration", file.string()));
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(fmt::format("{}: not JSON: {}", file.string(), e.what()));
  }
  ReferenceCalibration c;
  const nlohmann::json* node = &j;
  c.source = file.string();
  if (!j.contains("Kc")) {
    const auto p = nlohmann::json::json_pointer("/sensors/" + sensor + "/calibration/vector");
    if (!j.contains(p))
      throw InputError(
          fmt::format("{}: neither \"Kc\"/\"bc\" nor a vector calibration of {} (sensors.{}.calibration."
                      "vector)",
                      file.string(), sensor, sensor));
    node = &j.at(p);
    c.source = fmt::format("{} (sensors.{}.calibration.vector)", file.string(), sensor);
  }
  const std::string where = file.string();
  if (!node->contains("Kc") || !node->contains("bc")) throw InputError(where + ": needs both \"Kc\" and \"bc\"");
  c.Kc = matrix_of(node->at("Kc"), where);
  c.bc = vector_of(node->at("bc"), where);
  if (!c.Kc.allFinite() || std::abs(c.Kc.determinant()) < 1e-6) throw InputError(where + ": Kc is singular");
  return c;
}

std::string MagnetometerReference::name() const {
  return fmt::format("{} calibrated by {}", sensor_.description(), calibration_.source);
}

Eigen::Vector3d MagnetometerReference::sample_uT() {
  for (int attempt = 0; attempt < 5; ++attempt) {
    const sensors::Sample s = sensor_.read();
    if (s.flags.good()) return calibration_.Kc * s.field_uT + calibration_.bc;
  }
  throw HardwareError(
      fmt::format("{}: five samples in a row were flagged (saturated, stale or frozen): not a "
                  "usable reference",
                  sensor_.description()));
}

}  // namespace hh::runner
