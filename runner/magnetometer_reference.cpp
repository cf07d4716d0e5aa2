#include "runner/magnetometer_reference.hpp"

#include <Eigen/LU>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/eigen_json.hpp"
#include "common/errors.hpp"
#include "common/file_text.hpp"

namespace hh::runner {
namespace {

Eigen::Matrix3d matrix_of(const nlohmann::json& j, const std::string& where) { return matrix3_of(j, where + ": Kc"); }

Eigen::Vector3d vector_of(const nlohmann::json& j, const std::string& where) {
  return vector3_of(j, where + ": bc (µT)");
}

}  // namespace

ReferenceCalibration load_reference_calibration(const std::filesystem::path& file, const std::string& sensor) {
  const std::string text = read_text_file(file, "the reference calibration");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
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
