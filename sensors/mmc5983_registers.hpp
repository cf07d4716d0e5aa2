// SPDX-License-Identifier: MIT
#pragma once
// MEMSIC MMC5983MA register map, scale and timing (MEMSIC MMC5983MA datasheet; docs/hardware.md, "MMC5983MA"). Used
// by the driver and by the register-level chip model. Control registers 0x09–0x0C are write-only: drivers keep shadow
// copies.
#include <array>
#include <cstdint>
#include <optional>

namespace hh::sensors::mmc5983 {

inline constexpr std::uint8_t reg_xout0 = 0x00;    // X[17:10]; 0x01 X[9:2]; Y at 0x02/0x03, Z at 0x04/0x05
inline constexpr std::uint8_t reg_xyzout2 = 0x06;  // bits7:6 X[1:0], 5:4 Y[1:0], 3:2 Z[1:0]
inline constexpr std::uint8_t reg_tout = 0x07;
inline constexpr std::uint8_t reg_status = 0x08;
inline constexpr std::uint8_t reg_control0 = 0x09;
inline constexpr std::uint8_t reg_control1 = 0x0A;
inline constexpr std::uint8_t reg_control2 = 0x0B;
inline constexpr std::uint8_t reg_control3 = 0x0C;
inline constexpr std::uint8_t reg_product_id = 0x2F;
inline constexpr std::uint8_t product_id_expected = 0x30;

inline constexpr std::uint8_t status_meas_m_done = 0x01;  // write 1 to clear
inline constexpr std::uint8_t status_meas_t_done = 0x02;
inline constexpr std::uint8_t status_otp_read_done = 0x10;
inline constexpr std::uint8_t ctrl0_tm_m = 0x01;  // start a field measurement (self-clearing)
inline constexpr std::uint8_t ctrl0_tm_t = 0x02;  // start a temperature measurement
inline constexpr std::uint8_t ctrl0_int_meas_done_en = 0x04;
inline constexpr std::uint8_t ctrl0_set = 0x08;    // SET pulse (self-clearing)
inline constexpr std::uint8_t ctrl0_reset = 0x10;  // RESET pulse (self-clearing)
inline constexpr std::uint8_t ctrl0_auto_sr_en = 0x20;
inline constexpr std::uint8_t ctrl0_otp_read = 0x40;
inline constexpr std::uint8_t ctrl1_bw_mask = 0x03;
inline constexpr std::uint8_t ctrl1_x_inhibit = 0x04;
inline constexpr std::uint8_t ctrl1_yz_inhibit = 0x18;
inline constexpr std::uint8_t ctrl1_sw_rst = 0x80;
inline constexpr std::uint8_t ctrl2_cm_freq_mask = 0x07;
inline constexpr std::uint8_t ctrl2_cmm_en = 0x08;
inline constexpr std::uint8_t ctrl2_prd_set_mask = 0x70;
inline constexpr std::uint8_t ctrl2_en_prd_set = 0x80;
inline constexpr std::uint8_t ctrl3_st_enp = 0x02;
inline constexpr std::uint8_t ctrl3_st_enm = 0x04;

inline constexpr std::int32_t null_code = 131072;  // 2^17: zero field
inline constexpr std::int32_t max_code = 262143;   // 2^18 − 1
inline constexpr double counts_per_uT = 163.84;    // 16384 counts/G
inline constexpr double full_scale_uT = 800.0;     // ±8 G
inline constexpr double software_reset_time_s = 10e-3;
inline constexpr double set_reset_settle_s = 0.5e-3;  // after a SET or RESET pulse (Linux waits 500 µs)
// Not in the sources at hand: the temperature conversion is taken to be as short as the fastest field one.
inline constexpr double temperature_measurement_time_s = 2e-3;

// Bandwidth (Hz) ↔ BW[1:0]; measurement time 8, 4, 2, 0.5 ms.
[[nodiscard]] std::optional<std::uint8_t> bandwidth_bits(int bandwidth_hz);
[[nodiscard]] int bandwidth_hz(std::uint8_t bw_bits);
[[nodiscard]] double measurement_time_s(std::uint8_t bw_bits);
// Continuous frequency (Hz) ↔ Cm_freq[2:0] (1 → 1 Hz … 6 → 200 Hz, 7 → 1000 Hz; 0 = off).
[[nodiscard]] std::optional<std::uint8_t> cm_freq_bits(int frequency_hz);
[[nodiscard]] int cm_frequency_hz(std::uint8_t cm_freq);

// The 18-bit code of one axis (0 X, 1 Y, 2 Z) from registers 0x00–0x06.
[[nodiscard]] constexpr std::int32_t decode_18bit(const std::array<std::uint8_t, 7>& r, int axis) {
  const auto a = static_cast<std::size_t>(axis);
  return static_cast<std::int32_t>((std::uint32_t{r[2 * a]} << 10) | (std::uint32_t{r[2 * a + 1]} << 2) |
                                   ((r[6] >> (6 - 2 * axis)) & 0x3u));
}
// Tout to °C: −75 + raw·200/255 (about 0.8 °C per LSB).
[[nodiscard]] constexpr double temperature_C(std::uint8_t raw) { return -75.0 + raw * 200.0 / 255.0; }

}  // namespace hh::sensors::mmc5983
