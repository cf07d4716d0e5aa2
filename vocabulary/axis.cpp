// SPDX-License-Identifier: MIT
#include "vocabulary/axis.hpp"

#include "vocabulary/word_table.hpp"

namespace hh {
namespace {
constexpr vocabulary_detail::WordTable<Axis, 3> kAxisNames{{{Axis::x, "x"}, {Axis::y, "y"}, {Axis::z, "z"}}};
}  // namespace

const char* to_string(Axis axis) { return vocabulary_detail::text_of(kAxisNames, axis); }
std::optional<Axis> parse_axis(std::string_view text) { return vocabulary_detail::word_of(kAxisNames, text); }

}  // namespace hh
