// SPDX-License-Identifier: MIT
#include "common/echo.hpp"

#include <fmt/format.h>

namespace hh {
namespace {

// Length of the valid UTF-8 sequence starting at s[i], or 0 when it is not one.
std::size_t utf8_length(std::string_view s, std::size_t i) {
  const auto b = static_cast<unsigned char>(s[i]);
  std::size_t n = 0;
  unsigned min = 0;
  if (b >= 0xC2 && b <= 0xDF) {
    n = 2;
    min = 0x80;
  } else if (b >= 0xE0 && b <= 0xEF) {
    n = 3;
    min = 0x800;
  } else if (b >= 0xF0 && b <= 0xF4) {
    n = 4;
    min = 0x10000;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  unsigned code = b & (0x7Fu >> n);
  for (std::size_t k = 1; k < n; ++k) {
    const auto c = static_cast<unsigned char>(s[i + k]);
    if ((c & 0xC0) != 0x80) return 0;
    code = (code << 6) | (c & 0x3Fu);
  }
  if (code < min || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) return 0;
  // C1 controls (U+0080..U+009F) act as escapes on some terminals: escape them too.
  if (code >= 0x80 && code <= 0x9F) return 0;
  return n;
}

// Appends s escaped, stopping before `max_bytes` of input; returns how many input bytes were taken.
std::size_t append_escaped(std::string& out, std::string_view s, std::size_t max_bytes, bool keep_newline) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto b = static_cast<unsigned char>(s[i]);
    std::size_t n = 1;
    if (b >= 0x80) n = utf8_length(s, i);
    if (i + (n == 0 ? 1 : n) > max_bytes) break;
    if (b >= 0x80 && n > 0) {
      out.append(s.substr(i, n));
      i += n;
      continue;
    }
    if (b == '\n' && keep_newline)
      out += '\n';
    else if (b == '\n')
      out += "\\n";
    else if (b == '\t')
      out += "\\t";
    else if (b == '\r')
      out += "\\r";
    else if (b == '\\' && !keep_newline)
      out += "\\\\";
    else if (b < 0x20 || b >= 0x7F)
      out += fmt::format("\\x{:02x}", b);
    else
      out += static_cast<char>(b);
    ++i;
  }
  return i;
}

}  // namespace

std::string echo(std::string_view value, std::size_t max_bytes) {
  std::string out = "'";
  const std::size_t taken = append_escaped(out, value, max_bytes, false);
  out += '\'';
  if (taken < value.size()) out += fmt::format("... ({} bytes)", value.size());
  return out;
}

std::string bounded_message(std::string_view message, std::size_t max_bytes) {
  std::string out;
  const std::size_t taken = append_escaped(out, message, max_bytes, true);
  if (taken < message.size()) out += fmt::format("... ({} bytes in all)", message.size());
  return out;
}

}  // namespace hh
