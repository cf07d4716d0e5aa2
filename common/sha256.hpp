// SPDX-License-Identifier: MIT
#pragma once
// SHA-256 of a text, as lowercase hex (OpenSSL's libcrypto): run records and calibrations identify their
// input files by it.
#include <string>
#include <string_view>

namespace hh {

[[nodiscard]] std::string sha256_hex(std::string_view data);

}  // namespace hh
