// SPDX-License-Identifier: MIT
#include "calib_io/c_text.hpp"

#include <fmt/format.h>

namespace hh::calib_io {
namespace {

// The length of the valid UTF-8 sequence at text[i] (2 to 4 bytes), or 0 (RFC 3629: no overlongs, no surrogates).
std::size_t utf8_length(std::string_view text, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(text[i + k]); };
  const auto cont = [&](std::size_t k) { return i + k < text.size() && (b(k) & 0xC0) == 0x80; };
  const unsigned char c = b(0);
  if (c >= 0xC2 && c <= 0xDF) return cont(1) ? 2 : 0;
  if (c >= 0xE0 && c <= 0xEF) {
    if (!cont(1) || !cont(2)) return 0;
    if ((c == 0xE0 && b(1) < 0xA0) || (c == 0xED && b(1) > 0x9F)) return 0;
    return 3;
  }
  if (c >= 0xF0 && c <= 0xF4) {
    if (!cont(1) || !cont(2) || !cont(3)) return 0;
    if ((c == 0xF0 && b(1) < 0x90) || (c == 0xF4 && b(1) > 0x8F)) return 0;
    return 4;
  }
  return 0;
}

std::string escaped(std::string_view text, bool in_comment) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x80) {
      if (const std::size_t n = utf8_length(text, i)) {
        out.append(text.substr(i, n));
        i += n - 1;
      } else {
        out += fmt::format("\\{:03o}", u);
      }
      continue;
    }
    switch (c) {
      case '\\':  // in a comment as an octal escape: a backslash at a line's end would splice the next line in
        out += in_comment ? "\\134" : "\\\\";
        break;
      case '"':
        out += in_comment ? "\"" : "\\\"";
        break;
      case '?':
        out += "\\?";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      case '*':  // "*/" would end the comment
        out += in_comment && i + 1 < text.size() && text[i + 1] == '/' ? "*\\" : "*";
        break;
      case '/':  // "/*" would open one inside it (-Wcomment)
        out += in_comment && i + 1 < text.size() && text[i + 1] == '*' ? "/\\" : "/";
        break;
      default:
        if (u < 0x20 || u == 0x7F)
          out += fmt::format("\\{:03o}", u);
        else
          out += c;
    }
  }
  return out;
}

}  // namespace

std::string c_string_literal(std::string_view text) {
  // Built by appending: GCC 12's -Wrestrict misfires on `"\"" + std::string` (GCC bug 105329).
  std::string out(1, '"');
  out += escaped(text, false);
  out += '"';
  return out;
}

std::string c_comment_text(std::string_view text) { return escaped(text, true); }

bool is_c_identifier_prefix(std::string_view name) {
  if (name.empty() || name.size() > 40) return false;
  const auto alpha = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; };
  const auto digit = [](char c) { return c >= '0' && c <= '9'; };
  if (!alpha(name[0])) return false;
  for (const char c : name)
    if (!alpha(c) && !digit(c)) return false;
  if (name[0] == '_' && name.size() > 1 && (name[1] == '_' || (name[1] >= 'A' && name[1] <= 'Z'))) return false;
  return true;
}

}  // namespace hh::calib_io
