// SPDX-License-Identifier: MIT
#include "harness/characterization_output.hpp"

#include <cstdio>

#include "common/diagnostic_output.hpp"
#include "common/file_text.hpp"
#include "harness/exit_codes.hpp"

namespace hh::cli {
namespace {

// The table under `header` ("[coil]"): from its header line (not a mention in a comment) to the next table.
std::string table_of(const std::string& text, const std::string& header) {
  const std::string all = "\n" + text;  // a header on the first line is a line too
  const std::size_t at = all.find("\n" + header + "\n");
  if (at == std::string::npos) return {};
  const std::size_t end = all.find("\n[", at + 1);
  return all.substr(at + 1, end == std::string::npos ? std::string::npos : end - at - 1);
}

}  // namespace

int emit_characterized_config(const std::string& text, const std::string& out) {
  if (!out.empty()) {
    write_text_file_atomically(out, text);
    diag::print(stdout, "wrote {}\n", out);
    return exit_code::ok;
  }
  diag::print(stdout, "(no --out: nothing written; the new [coil] and [uncertainty] tables would be:)\n");
  for (const char* header : {"[coil]", "[uncertainty]"})
    if (const std::string table = table_of(text, header); !table.empty()) diag::print(stdout, "{}\n", table);
  return exit_code::ok;
}

}  // namespace hh::cli
