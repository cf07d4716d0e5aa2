// SPDX-License-Identifier: MIT
// Echoing input values in messages: escaped and bounded (issue 15: a 50 MB CSV field became a 50 MB message,
// terminal escape sequences in a file reached the terminal).
#include "common/echo.hpp"

#include <string>

#include <catch2/catch.hpp>

using hh::bounded_message;
using hh::echo;

TEST_CASE("echo quotes a value and escapes control bytes, DEL, backslashes and invalid UTF-8", "[common][echo]") {
  CHECK(echo("abc") == "'abc'");
  CHECK(echo("") == "''");
  CHECK(echo("\x1b[2J\x1b]0;owned\x07") == "'\\x1b[2J\\x1b]0;owned\\x07'");
  CHECK(echo("a\nb\tc\rd") == "'a\\nb\\tc\\rd'");
  CHECK(echo("x\x7fy") == "'x\\x7fy'");
  CHECK(echo("C:\\dir") == "'C:\\\\dir'");
  CHECK(echo("µT 50 °C") == "'µT 50 °C'");    // valid UTF-8 is kept
  CHECK(echo("\xff\xfe") == "'\\xff\\xfe'");  // not UTF-8
  CHECK(echo("\xc2\x9b"
             "31m") == "'\\xc2\\x9b31m'");    // C1 CSI, an escape on some terminals
  CHECK(echo("\xe2\x82") == "'\\xe2\\x82'");  // a truncated sequence
}

TEST_CASE("echo bounds a long value, never cutting a character", "[common][echo]") {
  const std::string huge(50u << 20, '7');
  const std::string e = echo(huge);
  CHECK(e.size() < 120);
  CHECK(e == "'" + std::string(hh::kEchoBytes, '7') + "'... (52428800 bytes)");
  // 'é' is two bytes: at a limit of 3 bytes, "aé" fits and the next 'é' is not split.
  CHECK(echo("aéé", 3) == "'aé'... (5 bytes)");
}

TEST_CASE("bounded_message keeps newlines and escapes the rest, within a bound", "[common][echo]") {
  CHECK(bounded_message("line 1\nline 2") == "line 1\nline 2");
  CHECK(bounded_message("bell\a") == "bell\\x07");
  const std::string dump(3000, 'q');
  const std::string m = bounded_message(dump);
  CHECK(m.size() < hh::kMessageBytes + 40);
  CHECK(m.find("... (3000 bytes in all)") != std::string::npos);
}
