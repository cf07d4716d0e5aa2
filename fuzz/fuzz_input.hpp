// SPDX-License-Identifier: MIT
#pragma once
// Helpers shared by the fuzz targets: the expected errors of each input (hh::InputError and the calibration
// refusals) are the program's answer to bad input and end an iteration quietly; anything else escaping — a
// std::logic_error, a bad_alloc, a crash, a sanitizer report — is a finding.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

#include <unistd.h>

namespace hh::fuzz {

inline std::string_view text_of(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// A file holding the input, for readers that take a path (the samples CSV reader maps its file). One per
// process, rewritten every iteration.
class InputFile {
 public:
  InputFile() {
    char pattern[] = "/tmp/hh-fuzz-XXXXXX";
    const int fd = ::mkstemp(pattern);
    if (fd >= 0) ::close(fd);
    path_ = pattern;
  }
  ~InputFile() { std::filesystem::remove(path_); }
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;
  const std::string& write(std::string_view bytes) {
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (f) {
      std::fwrite(bytes.data(), 1, bytes.size(), f);
      std::fclose(f);
    }
    return path_;
  }

 private:
  std::string path_;
};

}  // namespace hh::fuzz
