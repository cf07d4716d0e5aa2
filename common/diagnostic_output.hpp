// SPDX-License-Identifier: MIT
#pragma once
// Diagnostics — progress, warnings, events, a command's summary, an error message — written best-effort: a
// write that fails (the reader went away: EPIPE; a hung-up terminal: EIO; a full disk) or that would wait on a
// reader who stopped reading is dropped, never thrown and never waited out, so that losing the terminal or a
// log pipe cannot stop a campaign, its safe stop or its record. fmt::print(FILE*) throws on a failed write
// (a `2>&1 | head -1` aborted an energised campaign that way); these never do.
//
// What a command *produces* on standard output (a JSON document, a CSV, a header) is written with fmt::print and
// checked at the end (main): a product that could not be written whole is exit 1. Diagnostics are not.
#include <cstdio>
#include <string_view>
#include <utility>

#include <fmt/format.h>

namespace hh::diag {

// Writes `text` to `stream` (stdout or stderr) and flushes it. False, and the text dropped (also from the
// stream's buffer), when the write failed or the stream stayed unwritable for a while (1 s the first time,
// then not at all until a write succeeds again). Never throws; errno is kept.
bool write(std::FILE* stream, std::string_view text) noexcept;

// fmt::format, then write(); a formatting failure (bad_alloc) drops the text too.
template <typename... Args>
bool print(std::FILE* stream, fmt::format_string<Args...> format, Args&&... args) noexcept {
  try {
    return write(stream, fmt::format(format, std::forward<Args>(args)...));
  } catch (...) {
    return false;
  }
}

// Whether a write to stdout or stderr failed or was dropped since the process started.
[[nodiscard]] bool lost(std::FILE* stream) noexcept;

// A message the operator must see if at all possible (where a stopped run resumes from): standard error, else
// standard output, else the controlling terminal (/dev/tty). False when none took it.
bool notice(std::string_view text) noexcept;

// Standard input, output and error open: a descriptor 0, 1 or 2 closed at start (`2>&-`) is opened on
// /dev/null, so that no file the command opens later (run.sqlite) takes its number and receives its writes.
void keep_standard_descriptors_open() noexcept;

}  // namespace hh::diag
