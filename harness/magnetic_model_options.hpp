// SPDX-License-Identifier: MIT
#pragma once
// --model, --model-dir and --allow-extrapolation, shared by the commands that evaluate a magnetic model.
#include <string>

#include <CLI/CLI.hpp>

#include "scenarios/magnetic_field_model.hpp"

namespace hh::cli {

struct MagneticModelOptions {
  std::string model{scenarios::MagneticFieldModel::default_name};
  std::string model_dir;
  bool allow_extrapolation = false;

  void add_to(CLI::App& command);
  // Throws hh::InputError (exit 2) for an unknown model, listing the models found.
  [[nodiscard]] scenarios::MagneticFieldModel open() const;
  [[nodiscard]] scenarios::Extrapolation extrapolation() const {
    return allow_extrapolation ? scenarios::Extrapolation::allow : scenarios::Extrapolation::refuse;
  }
};

// One stderr line when a query lies outside the model's stated time or height range (then allowed).
void warn_if_extrapolating(const scenarios::MagneticFieldModel& model, double min_height_m, double max_height_m,
                           double first_year, double last_year);

}  // namespace hh::cli
