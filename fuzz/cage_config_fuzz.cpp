// SPDX-License-Identifier: MIT
// libFuzzer target: a cage configuration file (TOML), with the model ambient resolved by a fixed stand-in
// field (the magnetic model itself is scenarios' business and has its own target through the scenario file).
#include <cstdint>
#include <string>

#include "cage/cage_config.hpp"
#include "common/errors.hpp"
#include "common/toml_config.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(hh::fuzz::text_of(data, size));
  try {
    const hh::TomlDocument doc = hh::TomlDocument::parse(text, "cage.toml");
    hh::cage::CageConfig config = hh::cage::parse_cage_config(doc);
    hh::cage::resolve_model_ambient(
        config, [](const hh::cage::AmbientModelSpec&) { return Eigen::Vector3d(20.0, -5.0, 40.0); });
  } catch (const hh::InputError&) {
  }
  return 0;
}
