// SPDX-License-Identifier: MIT
#include "vocabulary/sensor_kind.hpp"

#include "vocabulary/word_table.hpp"

namespace hh {
namespace {
constexpr vocabulary_detail::WordTable<SensorKind, 2> kKinds{
    {{SensorKind::rm3100, "rm3100"}, {SensorKind::mmc5983, "mmc5983"}}};
}  // namespace

const char* to_string(SensorKind kind) { return vocabulary_detail::text_of(kKinds, kind); }
std::optional<SensorKind> parse_sensor_kind(std::string_view text) {
  return vocabulary_detail::word_of(kKinds, text);
}

}  // namespace hh
