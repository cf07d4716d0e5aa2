// SPDX-License-Identifier: MIT
#pragma once
// The checks a sensor is judged by: the scenario's thresholds (keys of [campaign.thresholds.SENSOR]), the data
// checks every judged sensor gets, and the cage against a scalar reference. The text is the threshold's key and
// results.json's sensors.NAME.checks[].name.
#include <optional>
#include <string_view>

namespace hh {

enum class CheckName {
  // thresholds a scenario may set, in the order the checks are reported
  magnitude_rms_uT,
  magnitude_p95_uT,
  vector_rms_uT,
  vector_p95_uT,
  angle_rms_deg,
  coverage_min,
  drift_max_uT,
  orbit_rms_uT,
  vector_U95_uT,
  linearity_max_deviation_uT,
  zero_field_offset_uT,
  // what a judged sensor's data must hold (analysis/checks.hpp)
  clean_fit_samples,
  clean_holdout_samples,
  clean_share,
  // the configured cage against the campaign's scalar reference
  cage_consistency,
};
// The thresholds a scenario may set, in report order.
inline constexpr CheckName kThresholdChecks[] = {
    CheckName::magnitude_rms_uT,    CheckName::magnitude_p95_uT,
    CheckName::vector_rms_uT,       CheckName::vector_p95_uT,
    CheckName::angle_rms_deg,       CheckName::coverage_min,
    CheckName::drift_max_uT,        CheckName::orbit_rms_uT,
    CheckName::vector_U95_uT,       CheckName::linearity_max_deviation_uT,
    CheckName::zero_field_offset_uT};
[[nodiscard]] const char* to_string(CheckName name);
[[nodiscard]] std::optional<CheckName> parse_check_name(std::string_view text);
// A threshold a scenario may set (one of kThresholdChecks), by its key.
[[nodiscard]] std::optional<CheckName> parse_threshold_check(std::string_view text);
// Whether the check passes at or above its threshold (coverage_min, the data checks, cage_consistency's p) rather
// than at or below it.
[[nodiscard]] bool higher_is_better(CheckName name);

}  // namespace hh
