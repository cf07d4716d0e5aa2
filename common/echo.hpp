// SPDX-License-Identifier: MIT
#pragma once
// Echoing input back in a message. A value taken from a file or the command line may be megabytes long or hold
// terminal escape sequences (a CSV field, a scenario string): echoed raw, it floods the terminal or drives it.
// Every message that repeats an input value passes it through `echo`; `main` bounds the whole message with
// `bounded_message`.
#include <cstddef>
#include <string>
#include <string_view>

namespace hh {

// How much of one echoed value is shown.
inline constexpr std::size_t kEchoBytes = 80;
// How much of one whole error message is printed.
inline constexpr std::size_t kMessageBytes = 2000;

// `value` quoted as 'TEXT': control bytes and DEL as \n, \t, \r or \xNN, a backslash as \\, bytes that are not
// valid UTF-8 as \xNN; past `max_bytes` of input, cut at a character boundary and followed by
// "... (N bytes)".
[[nodiscard]] std::string echo(std::string_view value, std::size_t max_bytes = kEchoBytes);

// The same escaping without the quotes, bounded at `max_bytes` ("... (N bytes in all)" appended when cut); a
// newline is kept (messages may span lines) but every other control byte is escaped.
[[nodiscard]] std::string bounded_message(std::string_view message, std::size_t max_bytes = kMessageBytes);

}  // namespace hh
