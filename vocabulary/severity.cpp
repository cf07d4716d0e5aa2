// SPDX-License-Identifier: MIT
#include "vocabulary/severity.hpp"

#include "vocabulary/word_table.hpp"

namespace hh {
namespace {
constexpr vocabulary_detail::WordTable<Severity, 3> kSeverities{
    {{Severity::info, "info"}, {Severity::warning, "warning"}, {Severity::error, "error"}}};
}  // namespace

const char* to_string(Severity severity) { return vocabulary_detail::text_of(kSeverities, severity); }
std::optional<Severity> parse_severity(std::string_view text) {
  return vocabulary_detail::word_of(kSeverities, text);
}

}  // namespace hh
