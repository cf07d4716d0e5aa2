// SPDX-License-Identifier: MIT
#include "harness/magnetic_model_options.hpp"

#include <cstdio>

#include <fmt/core.h>

#include "common/diagnostic_output.hpp"

namespace hh::cli {

void MagneticModelOptions::add_to(CLI::App& command) {
  command.add_option(
      "--model", model,
      fmt::format("GeographicLib magnetic model by name (default {0}, bundled; others installed "
                  "on this machine also work, e.g. igrf14, emm2017). Looked for in "
                  "$GEOGRAPHICLIB_MAGNETIC_PATH, then the bundled directory ({1}), then "
                  "GeographicLib's default directory",
                  scenarios::MagneticFieldModel::default_name, scenarios::bundled_magnetic_dir().string()));
  command.add_option("--model-dir", model_dir, "Read NAME.wmm and NAME.wmm.cof from DIR only")->type_name("DIR");
  command.add_flag("--allow-extrapolation", allow_extrapolation,
                   "Evaluate times and heights outside the model's stated validity (WMM2025: 2025.0 to 2030.0, "
                   "-1 km to 850 km) instead of refusing them (exit 2); a warning is printed");
}

scenarios::MagneticFieldModel MagneticModelOptions::open() const {
  if (model_dir.empty()) return scenarios::MagneticFieldModel::open(model);
  return scenarios::MagneticFieldModel::open(model, std::filesystem::path(model_dir));
}

void warn_if_extrapolating(const scenarios::MagneticFieldModel& model, double min_height_m, double max_height_m,
                           double first_year, double last_year) {
  auto span = [](double a, double b, const char* format) {
    return a == b ? fmt::format(fmt::runtime(format), a)
                  : fmt::format(fmt::runtime(format), a) + " to " + fmt::format(fmt::runtime(format), b);
  };
  if (!model.time_in_range(first_year) || !model.time_in_range(last_year))
    diag::print(stderr, "harness: warning: time {} is outside the validity of {} ({} to {}): extrapolating\n",
                span(first_year, last_year, "{:.6f}"), model.name(), model.min_time_year(), model.max_time_year());
  if (!model.height_in_range(min_height_m) || !model.height_in_range(max_height_m))
    diag::print(stderr, "harness: warning: height {} m is outside the range of {} ({} to {} m): extrapolating\n",
                span(min_height_m, max_height_m, "{:.0f}"), model.name(), model.min_height_m(), model.max_height_m());
}

}  // namespace hh::cli
