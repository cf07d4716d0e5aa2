// SPDX-License-Identifier: MIT
#include "sensors/sample.hpp"

#include <fmt/format.h>

#include "common/sample_flags.hpp"
#include "sensors/mmc5983_registers.hpp"
#include "sensors/rm3100_registers.hpp"

namespace hh::sensors {

std::string_view chip_name(SensorKind kind) { return kind == SensorKind::rm3100 ? "RM3100" : "MMC5983MA"; }

SensorKind kind_of(const SensorSettings& settings) {
  return std::holds_alternative<Rm3100Settings>(settings) ? SensorKind::rm3100 : SensorKind::mmc5983;
}

std::string describe(const SensorSettings& settings) {
  if (const auto* r = std::get_if<Rm3100Settings>(&settings)) {
    const auto& cc = r->cycle_count;
    const std::string counts =
        cc[0] == cc[1] && cc[1] == cc[2] ? fmt::format("{}", cc[0]) : fmt::format("{}/{}/{}", cc[0], cc[1], cc[2]);
    return r->continuous ? fmt::format("cycle count {}, continuous (TMRC 0x{:02X})", counts, r->tmrc)
                         : fmt::format("cycle count {}, single", counts);
  }
  const auto& m = std::get<Mmc5983Settings>(settings);
  std::string mode = m.set_reset ? "SET/RESET pairs" : "one-shot";
  if (m.continuous_frequency_hz) mode = fmt::format("continuous {} Hz", m.continuous_frequency_hz);
  return fmt::format("bandwidth {} Hz, {}", m.bandwidth_hz, mode);
}

std::string conversion_text(const SensorSettings& settings) {
  if (const auto* r = std::get_if<Rm3100Settings>(&settings)) {
    const double g = rm3100::gain_counts_per_uT(r->cycle_count[0]);
    return fmt::format("x,y,z = raw / {:g} counts/µT (gain at cycle count {})", g, r->cycle_count[0]);
  }
  const auto& m = std::get<Mmc5983Settings>(settings);
  return m.set_reset ? fmt::format("raw = M_set - M_reset (18-bit codes); x,y,z = raw / {:g} (bridge offset removed)",
                                   2 * mmc5983::counts_per_uT)
                     : fmt::format("raw = 18-bit code; x,y,z = (raw - {}) / {:g} (bridge offset included)",
                                   mmc5983::null_code, mmc5983::counts_per_uT);
}

std::uint32_t SampleFlags::bits() const {
  return (saturated ? kSampleSaturated : 0u) | (stale ? kSampleStale : 0u) | (frozen ? kSampleFrozen : 0u);
}

std::string SampleFlags::to_string() const { return sample_flag_names(bits()); }

std::uint32_t RepeatCounter::update(const std::array<std::int32_t, 3>& raw) {
  run_ = (run_ > 0 && raw == last_) ? run_ + 1 : 1;
  last_ = raw;
  return run_;
}

}  // namespace hh::sensors
