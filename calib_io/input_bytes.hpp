// SPDX-License-Identifier: MIT
#pragma once
// The bytes of an input file: a regular file is mapped (no copy, and no fresh pages to fault in, which is most
// of the cost of a copy on a virtual machine); standard input ("-") and pipes are read.
#include <cstddef>
#include <string>
#include <string_view>

namespace hh::calib_io {

class InputBytes {
 public:
  // Throws CsvError naming the file when it cannot be opened or read.
  explicit InputBytes(const std::string& path);
  ~InputBytes();
  InputBytes(const InputBytes&) = delete;
  InputBytes& operator=(const InputBytes&) = delete;
  [[nodiscard]] std::string_view text() const;

 private:
  void* map_ = nullptr;
  std::size_t size_ = 0;
  std::string copy_;
};

// The whole content of a file, or of standard input for "-". Throws CsvError.
[[nodiscard]] std::string read_all(const std::string& path);

}  // namespace hh::calib_io
