// SPDX-License-Identifier: MIT
#pragma once
// The calibration models, one vocabulary for the command line, the calibration files, the scenario thresholds,
// results.json and the analysis. The text forms are the documented ones (docs/calibrate.md, docs/file-formats.md).
#include <optional>
#include <string_view>

namespace hh {

enum class Model {
  diagonal,         // "diagonal": the axis-aligned ellipsoid of Hu et al. 2019
  full,             // "full": the ellipsoid with cross terms
  automatic,        // "auto": diagonal or full, chosen by BIC (harness calibrate)
  known_magnitude,  // "known_magnitude": an ellipsoid with H0 held at the known |B| (a campaign's fit)
  vector,           // "vector": raw = K·B + b against known field vectors
  joint,            // "joint": the cage and every sensor fitted together against a scalar reference (runs with one)
};
[[nodiscard]] const char* to_string(Model model);
[[nodiscard]] std::optional<Model> parse_model(std::string_view text);

// The models a campaign fits per sensor, in the order results.json lists them (joint only in a run with a scalar
// reference); a scenario's thresholds judge one.
inline constexpr Model kCampaignModels[] = {Model::diagonal, Model::full, Model::known_magnitude, Model::vector,
                                            Model::joint};
[[nodiscard]] bool is_campaign_model(Model model);
// The ellipsoid fits of calib::calibrate (diagonal, full, auto); the others are fitted by other means.
[[nodiscard]] bool is_ellipsoid_model(Model model);
// Models with an absolute scale (known_magnitude, vector, joint); the others know only the shape.
[[nodiscard]] bool has_absolute_scale(Model model);

}  // namespace hh
