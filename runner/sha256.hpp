#pragma once
// SHA-256 of a text, as lowercase hex (OpenSSL's libcrypto): the run record identifies its inputs by it.
#include <string>
#include <string_view>

namespace hh::runner {

[[nodiscard]] std::string sha256_hex(std::string_view data);

}  // namespace hh::runner
