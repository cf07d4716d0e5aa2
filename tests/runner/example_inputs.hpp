// SPDX-License-Identifier: MIT
#pragma once
// The example files of the source tree as the in-process campaign tests vary them: the simulated cage with its
// [uncertainty] section replaced, the realistic simulation profile with its coil constants scaled.
#include <string>

#include <catch2/catch.hpp>

#include "common/file_text.hpp"

namespace hh::test {

// A file of the source tree (RELATIVE to its root), read whole.
inline std::string source_file(const std::string& relative) {
  return hh::read_text_file(std::string(HARNESS_SOURCE_DIR) + "/" + relative);
}

// cage/examples/sim.toml with everything from "[uncertainty]" up to "[limits]" replaced by `uncertainty`.
inline std::string example_cage_stating(const std::string& uncertainty) {
  const std::string text = source_file("cage/examples/sim.toml");
  const auto from = text.find("[uncertainty]");
  const auto to = text.find("[limits]");
  REQUIRE(from != std::string::npos);
  REQUIRE(to != std::string::npos);
  return text.substr(0, from) + uncertainty + text.substr(to);
}

// scenarios/sim/realistic.toml with `truth_scale = TRUTH_SCALE` in its [cage] table: the simulated cage's true
// coil constants scaled (1: the cage file's statement is honest).
inline std::string realistic_with_truth_scale(const std::string& truth_scale) {
  std::string text = source_file("scenarios/sim/realistic.toml");
  const auto at = text.find("[cage]\n");
  REQUIRE(at != std::string::npos);
  return text.insert(at + 7, "truth_scale = " + truth_scale + "\n");
}

}  // namespace hh::test
