#pragma once
// Whole files as strings, for comparing outputs byte for byte.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace hh::test {

inline std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace hh::test
