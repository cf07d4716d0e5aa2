// SPDX-License-Identifier: MIT
// libFuzzer target: a scenario file (TOML) parsed and expanded into set points.
#include <cmath>
#include <cstdint>
#include <string>

#include "common/errors.hpp"
#include "fuzz_input.hpp"
#include "scenarios/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(hh::fuzz::text_of(data, size));
  try {
    const hh::scenarios::Scenario s = hh::scenarios::parse_scenario(text, "fuzz.toml");
    // An accepted scenario is one the runner can execute: finite fields, sane timing, a bounded length.
    for (const auto& p : s.setpoints) {
      if (!p.field_uT.allFinite() || !(p.settle_s >= 0) || !(p.dwell_s > 0) || p.samples < 1) __builtin_trap();
    }
    if (!(s.planned_s() <= hh::scenarios::kMaxCampaign_s)) __builtin_trap();
  } catch (const hh::InputError&) {
  }
  return 0;
}
