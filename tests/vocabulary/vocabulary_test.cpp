// SPDX-License-Identifier: MIT
#include <string>

#include <catch2/catch.hpp>

#include "vocabulary/axis.hpp"
#include "vocabulary/check_name.hpp"
#include "vocabulary/model.hpp"
#include "vocabulary/readback.hpp"
#include "vocabulary/run_words.hpp"
#include "vocabulary/sensor_kind.hpp"
#include "vocabulary/severity.hpp"
#include "vocabulary/verdict.hpp"

using namespace hh;

namespace {
// Every enumerator from 0 to `last` has a text of its own that parses back to it; unknown texts do not parse.
template <typename E, typename Parse>
void round_trips(E last, Parse parse) {
  for (int i = 0; i <= static_cast<int>(last); ++i) {
    const E v = static_cast<E>(i);
    INFO(to_string(v));
    CHECK(std::string(to_string(v)) != "?");
    CHECK(parse(to_string(v)) == v);
  }
  CHECK(parse("") == std::nullopt);
  CHECK(parse("Fit") == std::nullopt);  // case matters: the stored text is exact
  CHECK(parse("vector ") == std::nullopt);
}
}  // namespace

TEST_CASE("every word of every vocabulary round-trips through its text", "[vocabulary]") {
  round_trips(SetpointRole::orbit, parse_setpoint_role);
  round_trips(StepKind::ambient_check, parse_step_kind);
  round_trips(RunStatus::failed, parse_run_status);
  round_trips(RunMode::lab, parse_run_mode);
  round_trips(Verdict::no_thresholds, parse_verdict);
  round_trips(Model::vector, parse_model);
  round_trips(SensorKind::mmc5983, parse_sensor_kind);
  round_trips(Axis::z, parse_axis);
  round_trips(Severity::error, parse_severity);
  round_trips(Regulation::cc, parse_regulation);
  round_trips(Protection::other, parse_protection);
  round_trips(CheckName::cage_consistency, parse_check_name);
}

TEST_CASE("the texts are the documented ones (run.sqlite, results.json, the command line)", "[vocabulary]") {
  CHECK(std::string(to_string(StepKind::null_field)) == "null");
  CHECK(std::string(to_string(StepKind::orbit_replay)) == "orbit_replay");
  CHECK(std::string(to_string(SetpointRole::ambient)) == "ambient");
  CHECK(std::string(to_string(RunStatus::interrupted)) == "interrupted");
  CHECK(std::string(to_string(RunMode::sim)) == "sim");
  CHECK(std::string(to_string(Verdict::no_thresholds)) == "no thresholds");
  CHECK(std::string(to_string(Model::automatic)) == "auto");
  CHECK(std::string(to_string(Model::known_magnitude)) == "known_magnitude");
  CHECK(std::string(to_string(SensorKind::mmc5983)) == "mmc5983");
  CHECK(std::string(to_string(Axis::y)) == "y");
  CHECK(std::string(to_string(Severity::warning)) == "warning");
  CHECK(std::string(to_string(Regulation::cv)) == "CV");
  CHECK(std::string(to_string(Regulation::unknown)) == "unknown");
  CHECK(std::string(to_string(Protection::ocp)) == "OCP");
  CHECK(std::string(to_string(CheckName::vector_U95_uT)) == "vector_U95_uT");
}

TEST_CASE("the model vocabulary's subsets: what a campaign fits, what calibrate fits, what has a scale",
          "[vocabulary]") {
  CHECK(is_campaign_model(Model::known_magnitude));
  CHECK_FALSE(is_campaign_model(Model::automatic));
  CHECK(is_ellipsoid_model(Model::automatic));
  CHECK_FALSE(is_ellipsoid_model(Model::vector));
  CHECK_FALSE(is_ellipsoid_model(Model::known_magnitude));
  CHECK(has_absolute_scale(Model::vector));
  CHECK(has_absolute_scale(Model::known_magnitude));
  CHECK_FALSE(has_absolute_scale(Model::diagonal));
  CHECK_FALSE(has_absolute_scale(Model::full));
  for (const Model m : kCampaignModels) CHECK(is_campaign_model(m));
}

TEST_CASE("thresholds are the checks a scenario may set; the direction of each check", "[vocabulary]") {
  CHECK(parse_threshold_check("vector_rms_uT") == CheckName::vector_rms_uT);
  CHECK(parse_threshold_check("zero_field_offset_uT") == CheckName::zero_field_offset_uT);
  CHECK(parse_threshold_check("clean_share") == std::nullopt);  // a data check, never a scenario's threshold
  CHECK(parse_threshold_check("cage_consistency") == std::nullopt);
  CHECK(higher_is_better(CheckName::coverage_min));
  CHECK(higher_is_better(CheckName::cage_consistency));
  CHECK_FALSE(higher_is_better(CheckName::vector_rms_uT));
  CHECK(std::size(kThresholdChecks) == 11);
}

TEST_CASE("an axis is the component of a cage-frame vector", "[vocabulary]") {
  CHECK(index_of(Axis::x) == 0);
  CHECK(index_of(Axis::z) == 2);
  CHECK(kAxes[1] == Axis::y);
}
