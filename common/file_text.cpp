// SPDX-License-Identifier: MIT
#include "common/file_text.hpp"

#include <fstream>
#include <system_error>

#include <fmt/format.h>

#include "common/errors.hpp"

namespace hh {

std::string read_text_file(const std::filesystem::path& file, std::string_view what, std::size_t max_bytes) {
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  if (ec || !std::filesystem::exists(status))
    throw InputError(fmt::format("{}: cannot open {}", file.string(), what));
  if (!std::filesystem::is_regular_file(status))
    throw InputError(fmt::format("{}: not a regular file", file.string()));
  const auto size = std::filesystem::file_size(file, ec);
  if (ec) throw InputError(fmt::format("{}: cannot open {}", file.string(), what));
  if (size > max_bytes) throw InputError(fmt::format("{}: larger than {} bytes", file.string(), max_bytes));
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open {}", file.string(), what));
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad() || static_cast<std::size_t>(in.gcount()) != text.size())
    throw InputError(fmt::format("{}: read error", file.string()));
  return text;
}

void write_text_file_atomically(const std::filesystem::path& file, std::string_view text, std::string_view what) {
  std::filesystem::path tmp = file;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(fmt::format("{} {}: cannot write", what, file.string()));
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    if (!out.flush()) throw InputError(fmt::format("{} {}: write error", what, file.string()));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) throw InputError(fmt::format("{} {}: cannot write: {}", what, file.string(), ec.message()));
}

}  // namespace hh
