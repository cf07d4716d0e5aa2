// SPDX-License-Identifier: MIT
#include "store/vocabulary.hpp"

#include <catch2/catch.hpp>

#include "common/errors.hpp"
#include "common/sample_flags.hpp"

using namespace hh::store;

namespace {
template <typename E, typename Parse>
void round_trips(std::initializer_list<E> values, Parse parse) {
  for (const E v : values) {
    INFO(to_string(v));
    CHECK(parse(to_string(v)) == v);
  }
  CHECK(parse("") == std::nullopt);
  CHECK(parse("Fit") == std::nullopt);  // case matters: the stored text is exact
}
}  // namespace

TEST_CASE("every word of the run vocabulary round-trips through its text", "[store][vocabulary]") {
  round_trips(
      {SetpointRole::fit, SetpointRole::holdout, SetpointRole::check, SetpointRole::ambient, SetpointRole::orbit},
      parse_setpoint_role);
  round_trips({StepKind::null_field, StepKind::setpoints, StepKind::sphere_sweep, StepKind::magnitude_steps,
               StepKind::axis_sweeps, StepKind::orbit_replay, StepKind::ambient_check},
              parse_step_kind);
  round_trips({RunStatus::running, RunStatus::complete, RunStatus::interrupted, RunStatus::failed}, parse_run_status);
  round_trips({Verdict::pass, Verdict::fail, Verdict::incomplete, Verdict::no_thresholds}, parse_verdict);
  round_trips(
      {CalibrationKind::diagonal, CalibrationKind::full, CalibrationKind::known_magnitude, CalibrationKind::vector},
      parse_calibration_kind);
}

TEST_CASE("the stored texts are the documented ones", "[store][vocabulary]") {
  CHECK(std::string(to_string(StepKind::null_field)) == "null");
  CHECK(std::string(to_string(StepKind::orbit_replay)) == "orbit_replay");
  CHECK(std::string(to_string(SetpointRole::ambient)) == "ambient");
  CHECK(std::string(to_string(RunStatus::interrupted)) == "interrupted");
  CHECK(std::string(to_string(Verdict::no_thresholds)) == "no thresholds");
  CHECK(std::string(to_string(CalibrationKind::known_magnitude)) == "known_magnitude");
  CHECK(has_absolute_scale(CalibrationKind::vector));
  CHECK(has_absolute_scale(CalibrationKind::known_magnitude));
  CHECK_FALSE(has_absolute_scale(CalibrationKind::diagonal));
  CHECK_FALSE(has_absolute_scale(CalibrationKind::full));
  CHECK(meta_key::sensor_settings("rm3100") == "sensor.rm3100.settings");
}

TEST_CASE("an unknown word is refused with where it came from", "[store][vocabulary]") {
  CHECK(required(parse_setpoint_role("orbit"), "here", "role", "orbit") == SetpointRole::orbit);
  CHECK_THROWS_AS(required(parse_setpoint_role("late"), "run.sqlite: setpoints row 3", "role", "late"),
                  hh::InputError);
  CHECK_THROWS_WITH(required(parse_setpoint_role("late"), "run.sqlite: setpoints row 3", "role", "late"),
                    "run.sqlite: setpoints row 3: unknown role 'late'");
}

TEST_CASE("sample flags have one meaning: 1 saturated, 2 stale, 4 frozen", "[store][flags]") {
  CHECK(hh::kSampleSaturated == 1u);
  CHECK(hh::kSampleStale == 2u);
  CHECK(hh::kSampleFrozen == 4u);
  CHECK(hh::sample_flag_names(0) == "");
  CHECK(hh::sample_flag_names(4) == "frozen");
  CHECK(hh::sample_flag_names(7) == "saturated,stale,frozen");
  CHECK(hh::sample_flag_names(8) == "bit 3");
}
