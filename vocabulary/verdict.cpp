// SPDX-License-Identifier: MIT
#include "vocabulary/verdict.hpp"

#include "vocabulary/word_table.hpp"

namespace hh {
namespace {
constexpr vocabulary_detail::WordTable<Verdict, 4> kVerdicts{{{Verdict::pass, "pass"},
                                                              {Verdict::fail, "fail"},
                                                              {Verdict::incomplete, "incomplete"},
                                                              {Verdict::no_thresholds, "no thresholds"}}};
}  // namespace

const char* to_string(Verdict verdict) { return vocabulary_detail::text_of(kVerdicts, verdict); }
std::optional<Verdict> parse_verdict(std::string_view text) { return vocabulary_detail::word_of(kVerdicts, text); }

}  // namespace hh
