// SPDX-License-Identifier: MIT
#pragma once
// PNI RM3100 register map, gain and timing (PNI RM3100 datasheet and manual; docs/hardware.md, "RM3100"). Used by the
// driver and by the register-level chip model, so both read the same datasheet figures; the tests pin the figures by
// value.
#include <cstdint>

namespace hh::sensors::rm3100 {

inline constexpr std::uint8_t reg_poll = 0x00;  // bit4 PMX, bit5 PMY, bit6 PMZ: one measurement
inline constexpr std::uint8_t reg_cmm = 0x01;   // bit0 START, bits3:2 DRDM, bits4..6 CMX/CMY/CMZ
inline constexpr std::uint8_t reg_ccx = 0x04;   // 16-bit big-endian cycle counts: 0x04 X, 0x06 Y, 0x08 Z
inline constexpr std::uint8_t reg_ccy = 0x06;
inline constexpr std::uint8_t reg_ccz = 0x08;
inline constexpr std::uint8_t reg_tmrc = 0x0B;  // continuous-mode rate
inline constexpr std::uint8_t reg_mx = 0x24;    // 24-bit two's complement, MSB first: X 0x24, Y 0x27, Z 0x2A
inline constexpr std::uint8_t reg_my = 0x27;
inline constexpr std::uint8_t reg_mz = 0x2A;
inline constexpr std::uint8_t reg_bist = 0x33;
inline constexpr std::uint8_t reg_status = 0x34;  // bit7 DRDY
inline constexpr std::uint8_t reg_hshake = 0x35;
inline constexpr std::uint8_t reg_revid = 0x36;
inline constexpr std::uint8_t last_register = 0x36;

inline constexpr std::uint8_t revid_expected = 0x22;
inline constexpr std::uint8_t poll_xyz = 0x70;
inline constexpr std::uint8_t cmm_start = 0x01;
inline constexpr std::uint8_t cmm_drdm_all_axes = 0x08;  // DRDM = 2: DRDY once every selected axis is done
inline constexpr std::uint8_t cmm_xyz = 0x70;
inline constexpr std::uint8_t status_drdy = 0x80;
inline constexpr std::uint8_t bist_ste = 0x80;  // run the self-test on the next POLL
inline constexpr std::uint8_t bist_xok = 0x10;
inline constexpr std::uint8_t bist_yok = 0x20;
inline constexpr std::uint8_t bist_zok = 0x40;
inline constexpr std::uint8_t bist_timeout_mask = 0x0C;  // LR oscillator timeout: 01 30 µs, 10 60 µs, 11 120 µs
inline constexpr std::uint8_t bist_periods_mask = 0x03;  // LR periods counted: 01 1, 10 2, 11 4
inline constexpr std::uint8_t bist_run = 0x8F;           // STE, 120 µs, 4 periods (as ArduPilot runs it)
inline constexpr std::uint8_t hshake_default = 0x1B;
inline constexpr std::uint8_t hshake_drc0 = 0x01;   // DRDY cleared by any register write
inline constexpr std::uint8_t hshake_drc1 = 0x02;   // DRDY cleared by reading the result registers
inline constexpr std::uint8_t hshake_nack0 = 0x10;  // write to an undefined register
inline constexpr std::uint8_t hshake_nack1 = 0x20;  // POLL during CMM or CMM during POLL
inline constexpr std::uint8_t hshake_nack2 = 0x40;  // results read while DRDY low
inline constexpr std::uint8_t tmrc_fastest = 0x92;  // 600 Hz
inline constexpr std::uint8_t tmrc_slowest = 0x9F;  // 0.075 Hz
inline constexpr std::uint8_t tmrc_default = 0x96;  // 37.5 Hz (manual register table; the FAQ says 0x92)

inline constexpr std::uint16_t default_cycle_count = 200;
// Outside 30–400 the gain is not characterised (and below 30 quantisation dominates, RM3000 manual).
inline constexpr std::uint16_t min_cycle_count = 30;
inline constexpr std::uint16_t max_cycle_count = 400;
inline constexpr double full_scale_uT = 800.0;  // datasheet linear range

// Gain in counts/µT: the PNI table (50 → 20, 100 → 38, 200 → 75, 300 → 113, 400 → 150), interpolated
// linearly between its points and extended with the end segments' slopes.
[[nodiscard]] double gain_counts_per_uT(std::uint16_t cycle_count);
// One axis's conversion: 1/440 s at cycle count 200 (440 Hz single-axis), proportional to the cycle count.
[[nodiscard]] double axis_conversion_time_s(std::uint16_t cycle_count);
// Continuous-mode period for a TMRC code: 1/600 s at 0x92, doubling per step (0x96 ≈ 27 ms, 0x9F ≈ 13.7 s).
[[nodiscard]] double tmrc_period_s(std::uint8_t tmrc);
// Counts at the edge of the linear range for a cycle count: |counts| at or beyond it is flagged saturated.
[[nodiscard]] std::int32_t full_scale_counts(std::uint16_t cycle_count);

// 24-bit big-endian two's complement to int32 (sign-extended).
[[nodiscard]] constexpr std::int32_t decode_24bit(std::uint8_t msb, std::uint8_t mid, std::uint8_t lsb) {
  const std::uint32_t u = (std::uint32_t{msb} << 16) | (std::uint32_t{mid} << 8) | lsb;
  return static_cast<std::int32_t>(u ^ 0x800000u) - 0x800000;
}

}  // namespace hh::sensors::rm3100
