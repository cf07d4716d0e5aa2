// SPDX-License-Identifier: MIT
#include "vocabulary/readback.hpp"

#include "vocabulary/word_table.hpp"

namespace hh {
namespace {
constexpr vocabulary_detail::WordTable<Regulation, 3> kRegulations{
    {{Regulation::unknown, "unknown"}, {Regulation::cv, "CV"}, {Regulation::cc, "CC"}}};
constexpr vocabulary_detail::WordTable<Protection, 7> kProtections{{{Protection::none, "none"},
                                                                    {Protection::ovp, "OVP"},
                                                                    {Protection::ocp, "OCP"},
                                                                    {Protection::opp, "OPP"},
                                                                    {Protection::otp, "OTP"},
                                                                    {Protection::scp, "SCP"},
                                                                    {Protection::other, "other"}}};
}  // namespace

const char* to_string(Regulation regulation) { return vocabulary_detail::text_of(kRegulations, regulation); }
std::optional<Regulation> parse_regulation(std::string_view text) {
  return vocabulary_detail::word_of(kRegulations, text);
}
const char* to_string(Protection protection) { return vocabulary_detail::text_of(kProtections, protection); }
std::optional<Protection> parse_protection(std::string_view text) {
  return vocabulary_detail::word_of(kProtections, text);
}

}  // namespace hh
