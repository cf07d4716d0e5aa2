// SPDX-License-Identifier: MIT
#include "runner/model_ambient.hpp"

#include "scenarios/magnetic_field_model.hpp"
#include "scenarios/model_time.hpp"

namespace hh::runner {

cage::NedFieldSource earth_field_source() {
  return [](const cage::AmbientModelSpec& spec) -> Eigen::Vector3d {
    const auto model = scenarios::MagneticFieldModel::open(spec.model);
    const double year = scenarios::parse_time(spec.date).decimal_year;
    return model.field_ned_nT(spec.latitude_deg, spec.longitude_deg, spec.height_m, year).ned_uT();
  };
}

void resolve_ambient(cage::CageConfig& config) { cage::resolve_model_ambient(config, earth_field_source()); }

cage::CageConfig load_cage_with_ambient(const std::filesystem::path& file) {
  cage::CageConfig config = cage::load_cage_config(file);
  resolve_ambient(config);
  return config;
}

}  // namespace hh::runner
