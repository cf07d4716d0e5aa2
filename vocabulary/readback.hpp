// SPDX-License-Identifier: MIT
#pragma once
// What a coil supply's read-back says of its output: the regulation it is in (constant voltage or constant
// current) and the protection that tripped, if any. The texts are run.sqlite's readbacks.mode and .protection.
#include <optional>
#include <string_view>

namespace hh {

enum class Regulation { unknown, cv, cc };  // "unknown", "CV", "CC"
[[nodiscard]] const char* to_string(Regulation regulation);
[[nodiscard]] std::optional<Regulation> parse_regulation(std::string_view text);

enum class Protection { none, ovp, ocp, opp, otp, scp, other };  // "none", "OVP", "OCP", "OPP", "OTP", "SCP", "other"
[[nodiscard]] const char* to_string(Protection protection);
[[nodiscard]] std::optional<Protection> parse_protection(std::string_view text);

}  // namespace hh
