// SPDX-License-Identifier: MIT
#pragma once
// Reading a whole text file (scenario, cage and simulation configurations, run inputs) with the checks every
// caller needs: a regular file (a directory or a device such as /dev/zero is refused instead of read until
// memory runs out) of a bounded size, and errors that name the file.
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace hh {

// Configuration files are small; anything larger is not one of ours.
inline constexpr std::size_t kMaxTextFileBytes = 64u << 20;

// The file's bytes. hh::InputError "FILE: cannot open WHAT" when it is missing or unreadable, "FILE: not a
// regular file" for a directory or device, "FILE: larger than N bytes" past `max_bytes`.
[[nodiscard]] std::string read_text_file(const std::filesystem::path& file, std::string_view what = "file",
                                         std::size_t max_bytes = kMaxTextFileBytes);

// Writes `text` to FILE.tmp and renames it over FILE, so a reader never sees half a file and a failed write
// leaves the old one in place. hh::InputError "WHAT FILE: cannot write" / "WHAT FILE: write error".
void write_text_file_atomically(const std::filesystem::path& file, std::string_view text,
                                std::string_view what = "--out");

}  // namespace hh
