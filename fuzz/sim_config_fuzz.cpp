// SPDX-License-Identifier: MIT
// libFuzzer target: a simulation configuration ([cage], [rm3100], [mmc5983], [mcp2221], [field]) as `harness
// run --sim-config` reads it.
#include <cstdint>
#include <string>

#include "common/errors.hpp"
#include "fuzz_input.hpp"
#include "runner/campaign_sim_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(hh::fuzz::text_of(data, size));
  try {
    (void)hh::runner::parse_campaign_sim_config(text, "sim.toml");
  } catch (const hh::InputError&) {
  }
  return 0;
}
