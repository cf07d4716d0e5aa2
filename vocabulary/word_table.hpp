// SPDX-License-Identifier: MIT
#pragma once
// The one way a vocabulary word becomes text and back: a table of (enumerator, text) pairs per enum, read in
// both directions. Internal to vocabulary/*.cpp.
#include <array>
#include <cstddef>
#include <optional>
#include <string_view>
#include <utility>

namespace hh::vocabulary_detail {

template <typename E, std::size_t N>
using WordTable = std::array<std::pair<E, const char*>, N>;

template <typename E, std::size_t N>
const char* text_of(const WordTable<E, N>& table, E value) {
  for (const auto& [e, text] : table)
    if (e == value) return text;
  return "?";  // unreachable: every enumerator is in its table (tests/vocabulary checks it)
}

template <typename E, std::size_t N>
std::optional<E> word_of(const WordTable<E, N>& table, std::string_view text) {
  for (const auto& [e, word] : table)
    if (text == word) return e;
  return std::nullopt;
}

}  // namespace hh::vocabulary_detail
