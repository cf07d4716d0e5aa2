// SPDX-License-Identifier: MIT
#pragma once
// The bits of a magnetometer sample's `flags`, as the drivers set them and run.sqlite stores them (samples.flags).
// A flagged sample is kept in the record but never used in a fit or a score.
#include <cstdint>
#include <string>

namespace hh {

enum SampleFlagBit : std::uint32_t {
  kSampleSaturated = 1u << 0,  // an axis at or beyond full scale: the value is a rail, not a measurement
  kSampleStale = 1u << 1,      // read before new data was ready: the registers held an earlier result
  kSampleFrozen = 1u << 2,     // the output repeated bit for bit for too many conversions: the chip is stuck
};

inline constexpr SampleFlagBit kSampleFlagBits[] = {kSampleSaturated, kSampleStale, kSampleFrozen};

[[nodiscard]] constexpr const char* sample_flag_name(SampleFlagBit bit) {
  switch (bit) {
    case kSampleSaturated:
      return "saturated";
    case kSampleStale:
      return "stale";
    case kSampleFrozen:
      return "frozen";
  }
  return "unknown";
}

// "saturated,frozen"; "" for 0. Bits beyond the known ones are named "bit N".
[[nodiscard]] inline std::string sample_flag_names(std::uint32_t flags) {
  std::string out;
  for (int bit = 0; bit < 32; ++bit) {
    const std::uint32_t mask = 1u << bit;
    if (!(flags & mask)) continue;
    if (!out.empty()) out += ',';
    bool known = false;
    for (const SampleFlagBit b : kSampleFlagBits)
      if (b == mask) {
        out += sample_flag_name(b);
        known = true;
      }
    if (!known) out += "bit " + std::to_string(bit);
  }
  return out;
}

}  // namespace hh
