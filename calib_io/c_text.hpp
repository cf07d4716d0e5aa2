// SPDX-License-Identifier: MIT
#pragma once
// Text from outside (a samples path, a version or date string, a results.json sensor name) written into
// generated C so that it stays text: raw in a comment, "*/" and a newline ended the comment and whatever
// followed was compiled into flight software (`data*/ int injected = 1; /* .csv`, `#include </etc/passwd>`).
#include <string>
#include <string_view>

namespace hh::calib_io {

// A C string literal ("..." with the quotes) holding `text` exactly: backslash, double quote and '?' (a
// trigraph "??/" would be a backslash) escaped, every control byte, DEL and byte of invalid UTF-8 as a three-digit
// octal escape (a \x escape would swallow the hex digits after it); valid UTF-8 kept.
[[nodiscard]] std::string c_string_literal(std::string_view text);

// `text` for the inside of a /* */ comment: the same escapes (a backslash as \134, the double quote kept), and
// "*/" and "/*" broken ("*\/", "/\*"), so that the comment neither ends nor nests (-Wcomment), no line ends inside
// it and no line is spliced to the next.
[[nodiscard]] std::string c_comment_text(std::string_view text);

// Whether `name` may prefix the header's identifiers: [A-Za-z_][A-Za-z0-9_]*, at most 40 characters (with its
// suffixes within C99's 63 significant ones), not reserved (a leading "__" or "_" and a capital).
[[nodiscard]] bool is_c_identifier_prefix(std::string_view name);

}  // namespace hh::calib_io
