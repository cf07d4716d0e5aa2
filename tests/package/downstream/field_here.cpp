// SPDX-License-Identifier: MIT
// A user's program of the installed scenarios library and bundled model: the field at La Plata on 2025-08-01
// from the installed WMM2025 (NOAA's calculator gives F ≈ 22.6 µT there: the South Atlantic Anomaly).
#include <cstdio>

#include "scenarios/magnetic_field_model.hpp"
#include "scenarios/model_time.hpp"

int main() {
  const auto model = hh::scenarios::MagneticFieldModel::open("wmm2025", std::filesystem::path(MAGNETIC_DIR));
  const double year = hh::scenarios::parse_time("2025-08-01").decimal_year;
  const double F = model.total_field_uT(-34.92, -57.95, 0, year);
  std::printf("%s from %s: F = %.3f uT\n", model.name().c_str(), model.directory().c_str(), F);
  return F > 20 && F < 25 ? 0 : 1;
}
