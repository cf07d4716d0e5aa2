// SPDX-License-Identifier: MIT
#pragma once
// The magnetometers the harness drives. The text ("rm3100", "mmc5983") names a sensor on the command line, in a
// scenario, in run.sqlite and in results.json; the part names for messages are the drivers' (sensors/).
#include <optional>
#include <string_view>

namespace hh {

enum class SensorKind { rm3100, mmc5983 };
inline constexpr SensorKind kSensorKinds[] = {SensorKind::rm3100, SensorKind::mmc5983};
[[nodiscard]] const char* to_string(SensorKind kind);
[[nodiscard]] std::optional<SensorKind> parse_sensor_kind(std::string_view text);

}  // namespace hh
