// SPDX-License-Identifier: MIT
#include "calib_io/input_bytes.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "calib_io/csv_error.hpp"

namespace hh::calib_io {

namespace {

// A pipe (standard input, `<(...)`) is read up to this; a larger sample log is a regular file (and is mapped).
constexpr std::size_t kMaxStreamBytes = std::size_t{4} << 30;

// Regular files, pipes, sockets and a terminal are read; a directory or a device such as /dev/zero is refused (read,
// a directory fails oddly and /dev/zero never ends).
void check_kind(const std::string& shown, const struct stat& st, int fd) {
  if (S_ISDIR(st.st_mode)) throw CsvError({shown, 0, {}}, "is a directory, not a samples file");
  if (!S_ISREG(st.st_mode) && !S_ISFIFO(st.st_mode) && !S_ISSOCK(st.st_mode) && !::isatty(fd))
    throw CsvError({shown, 0, {}}, "not a regular file or a pipe");
}

}  // namespace

std::string read_all(const std::string& path) {
  std::FILE* f = path == "-" ? stdin : std::fopen(path.c_str(), "rb");
  const std::string shown = path == "-" ? "stdin" : path;
  if (!f) throw CsvError({path, 0, {}}, std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(::fileno(f), &st) == 0) {
    try {
      check_kind(shown, st, ::fileno(f));
    } catch (...) {
      if (f != stdin) std::fclose(f);
      throw;
    }
  }
  std::string data;
  // A regular file is read in one piece; a pipe in chunks.
  if (f != stdin && S_ISREG(st.st_mode) && std::fseek(f, 0, SEEK_END) == 0) {
    const long size = std::ftell(f);
    std::rewind(f);
    if (size > 0) {
      data.resize(static_cast<std::size_t>(size));
      data.resize(std::fread(data.data(), 1, data.size(), f));
    }
  }
  char buffer[1 << 16];
  std::size_t got;
  bool too_long = false;
  while ((got = std::fread(buffer, 1, sizeof buffer, f)) > 0) {
    data.append(buffer, got);
    if (data.size() > kMaxStreamBytes) {
      too_long = true;
      break;
    }
  }
  const bool failed = std::ferror(f) != 0;
  if (f != stdin) std::fclose(f);
  if (failed) throw CsvError({shown, 0, {}}, "read error");
  if (too_long) throw CsvError({shown, 0, {}}, fmt::format("more than {} bytes", kMaxStreamBytes));
  return data;
}

InputBytes::InputBytes(const std::string& path) {
  if (path != "-") {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw CsvError({path, 0, {}}, std::string("cannot open: ") + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) == 0) {
      try {
        check_kind(path, st, fd);
      } catch (...) {
        ::close(fd);
        throw;
      }
    }
    if (S_ISREG(st.st_mode) && st.st_size > 0) {
      void* m = ::mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
      if (m != MAP_FAILED) {
        map_ = m;
        size_ = static_cast<std::size_t>(st.st_size);
        ::madvise(map_, size_, MADV_SEQUENTIAL);
      }
    }
    ::close(fd);
    if (map_) return;
  }
  copy_ = read_all(path);
}

InputBytes::~InputBytes() {
  if (map_) ::munmap(map_, size_);
}

std::string_view InputBytes::text() const {
  return map_ ? std::string_view(static_cast<const char*>(map_), size_) : std::string_view(copy_);
}

}  // namespace hh::calib_io
