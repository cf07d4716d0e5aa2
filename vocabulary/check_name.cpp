// SPDX-License-Identifier: MIT
#include "vocabulary/check_name.hpp"

#include <algorithm>
#include <iterator>

#include "vocabulary/word_table.hpp"

namespace hh {
namespace {
constexpr vocabulary_detail::WordTable<CheckName, 15> kCheckNames{
    {{CheckName::magnitude_rms_uT, "magnitude_rms_uT"},
     {CheckName::magnitude_p95_uT, "magnitude_p95_uT"},
     {CheckName::vector_rms_uT, "vector_rms_uT"},
     {CheckName::vector_p95_uT, "vector_p95_uT"},
     {CheckName::angle_rms_deg, "angle_rms_deg"},
     {CheckName::coverage_min, "coverage_min"},
     {CheckName::drift_max_uT, "drift_max_uT"},
     {CheckName::orbit_rms_uT, "orbit_rms_uT"},
     {CheckName::vector_U95_uT, "vector_U95_uT"},
     {CheckName::linearity_max_deviation_uT, "linearity_max_deviation_uT"},
     {CheckName::zero_field_offset_uT, "zero_field_offset_uT"},
     {CheckName::clean_fit_samples, "clean_fit_samples"},
     {CheckName::clean_holdout_samples, "clean_holdout_samples"},
     {CheckName::clean_share, "clean_share"},
     {CheckName::cage_consistency, "cage_consistency"}}};
}  // namespace

const char* to_string(CheckName name) { return vocabulary_detail::text_of(kCheckNames, name); }
std::optional<CheckName> parse_check_name(std::string_view text) {
  return vocabulary_detail::word_of(kCheckNames, text);
}
std::optional<CheckName> parse_threshold_check(std::string_view text) {
  const std::optional<CheckName> name = parse_check_name(text);
  if (name &&
      std::find(std::begin(kThresholdChecks), std::end(kThresholdChecks), *name) != std::end(kThresholdChecks))
    return name;
  return std::nullopt;
}
bool higher_is_better(CheckName name) {
  switch (name) {
    case CheckName::coverage_min:
    case CheckName::clean_fit_samples:
    case CheckName::clean_holdout_samples:
    case CheckName::clean_share:
    case CheckName::cage_consistency:
      return true;
    default:
      return false;
  }
}

}  // namespace hh
