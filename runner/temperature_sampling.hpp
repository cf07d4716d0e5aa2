// SPDX-License-Identifier: MIT
#pragma once
// The board temperature during a campaign, from the MMC5983MA's temperature channel (8 bits, about 0.8 °C per
// count, MMC5983MA datasheet): one conversion per set point, taken while the cage settles, so it costs no
// field sample and no dwell time unless the settle time is shorter than the conversion (a few ms). The MMC5983MA
// samples of the set point carry the reading in samples.temperature_C; other chips have no temperature channel.
#include <optional>
#include <vector>

#include "store/records.hpp"

namespace hh::runner {

class Rig;

// The MMC5983MA's temperature now (°C), or nullopt when the campaign does not read that chip or reads it in
// continuous mode (no temperature conversions in between).
[[nodiscard]] std::optional<double> read_board_temperature_C(Rig& rig);

// Sets temperature_C of the MMC5983MA samples to `temperature_C` (nothing when it is nullopt).
void stamp_temperature(std::vector<store::SampleRecord>& samples, std::optional<double> temperature_C);

}  // namespace hh::runner
