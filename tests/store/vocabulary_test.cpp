// SPDX-License-Identifier: MIT
#include "store/vocabulary.hpp"

#include <catch2/catch.hpp>

#include "common/errors.hpp"
#include "common/sample_flags.hpp"

using namespace hh::store;

TEST_CASE("the run_meta keys of one sensor", "[store][vocabulary]") {
  CHECK(meta_key::sensor_settings("rm3100") == "sensor.rm3100.settings");
  CHECK(meta_key::sensor_description("mmc5983") == "sensor.mmc5983.description");
}

TEST_CASE("an unknown word is refused with where it came from", "[store][vocabulary]") {
  CHECK(hh::required(hh::parse_setpoint_role("orbit"), "here", "role", "orbit") == SetpointRole::orbit);
  CHECK_THROWS_AS(hh::required(hh::parse_setpoint_role("late"), "run.sqlite: setpoints row 3", "role", "late"),
                  hh::InputError);
  CHECK_THROWS_WITH(hh::required(hh::parse_setpoint_role("late"), "run.sqlite: setpoints row 3", "role", "late"),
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
