// SPDX-License-Identifier: MIT
#pragma once
// `harness characterize --reference scalar:SPEC`: the cage's coil constants and axis angles from a total-field
// magnetometer's |B| (cage/scalar_characterization.hpp), written as the [coil] model and its [uncertainty].
#include <cstdint>
#include <optional>
#include <string>

namespace hh::cli {

struct ScalarCharacterizeArgs {
  std::string cage_file;
  std::string spec;  // after "scalar:": serial:DEVICE?... or sim?...
  std::string out;   // empty: print only
  std::string sim_config;
  std::string sim_profile;
  std::optional<std::uint64_t> seed;
  int samples = 20;
  double current_fraction = 0.5;
};

// Returns the exit code; hh::InputError / HardwareError propagate (the cage is de-energised by then).
int run_characterize_scalar(const ScalarCharacterizeArgs& request);

}  // namespace hh::cli
