// SPDX-License-Identifier: MIT
#pragma once
// What a magnetometer reading is: the raw counts as the chip gave them, the field in µT, when, under which
// chip settings, and whether it may be trusted. The run store keeps all of it (sample_json.hpp).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include <Eigen/Core>

#include "vocabulary/sensor_kind.hpp"

namespace hh::sensors {

// The chips, hh::SensorKind (vocabulary/sensor_kind.hpp): to_string gives "rm3100" / "mmc5983", the names used on
// the command line and in files.
using hh::SensorKind;
// "RM3100" / "MMC5983MA": the part names, for messages.
[[nodiscard]] std::string_view chip_name(SensorKind kind);

struct Rm3100Settings {
  std::uint8_t address = 0x20;                              // 0x20–0x23 (pins SA0, SA1)
  std::array<std::uint16_t, 3> cycle_count{200, 200, 200};  // CCX, CCY, CCZ: gain, noise and rate follow
  bool continuous = false;                                  // CMM at the TMRC rate instead of single POLLs
  std::uint8_t tmrc = 0x96;                                 // continuous-mode rate code, 0x92 (600 Hz) … 0x9F
};

struct Mmc5983Settings {
  std::uint8_t address = 0x30;      // fixed in the part
  int bandwidth_hz = 100;           // 100, 200, 400 or 800: measurement time 8, 4, 2, 0.5 ms
  bool set_reset = false;           // each sample a SET/RESET pair: field = (M_set − M_reset)/2, offset removed
  int continuous_frequency_hz = 0;  // 0: one-shot; else 1, 10, 20, 50, 100, 200 or 1000 Hz
};

using SensorSettings = std::variant<Rm3100Settings, Mmc5983Settings>;
[[nodiscard]] SensorKind kind_of(const SensorSettings& settings);
// e.g. "cycle count 200/200/200, single" or "bandwidth 100 Hz, SET/RESET pairs".
[[nodiscard]] std::string describe(const SensorSettings& settings);
// How the raw counts become µT with these settings, e.g. "x,y,z = raw / 75 counts/µT (gain at cycle count 200)":
// the chips' own figures (rm3100_registers.hpp, mmc5983_registers.hpp), for a CSV's header.
[[nodiscard]] std::string conversion_text(const SensorSettings& settings);

struct SampleFlags {
  bool saturated = false;  // an axis at or beyond full scale: the value is a rail, not a measurement
  bool stale = false;      // read before new data was ready: the registers held an earlier result
  bool frozen = false;     // the output repeated bit for bit for too many conversions: the chip is stuck
  [[nodiscard]] bool good() const { return !saturated && !stale && !frozen; }
  [[nodiscard]] std::uint32_t bits() const;     // the SampleFlagBit bits (common/sample_flags.hpp)
  [[nodiscard]] std::string to_string() const;  // "saturated,frozen"; "" when good
};

struct Sample {
  SensorKind sensor = SensorKind::rm3100;
  // Clock time (s) of the middle of the conversion (of the pair, for SET/RESET), uncertain by about one bus
  // round trip since the chip starts when the command arrives.
  double t_s = 0;
  Eigen::Vector3d field_uT = Eigen::Vector3d::Zero();
  // RM3100: signed 24-bit counts. MMC5983MA: the 18-bit code (null 131072); with SET/RESET, M_set − M_reset
  // (so field = raw / (2 × 163.84) µT).
  std::array<std::int32_t, 3> raw_counts{};
  SampleFlags flags;
  // Consecutive conversions, ending with this sample's, whose raw registers were bit-identical (1 = changed).
  std::uint32_t identical_run = 1;
  SensorSettings settings;
  // MMC5983MA SET/RESET pairs: both readings, and the bridge offset (M_set + M_reset)/2 − 131072 in µT.
  std::optional<std::array<std::int32_t, 3>> raw_set_counts;
  std::optional<std::array<std::int32_t, 3>> raw_reset_counts;
  std::optional<Eigen::Vector3d> bridge_offset_uT;
};

// Counts runs of bit-identical conversions, for the `frozen` flag.
class RepeatCounter {
 public:
  // Returns the run length including `raw`.
  std::uint32_t update(const std::array<std::int32_t, 3>& raw);
  void reset() { run_ = 0; }

 private:
  std::array<std::int32_t, 3> last_{};
  std::uint32_t run_ = 0;
};

}  // namespace hh::sensors
