#pragma once
// Running the real binaries from tests, and scratch directories that clean up after themselves.
#include <filesystem>
#include <string>

namespace hh::test {

struct ProcessResult {
  int exit_code = -1;
  std::string out, err;
};

// Runs `command` through /bin/sh; stdout and stderr are captured separately.
ProcessResult run_command(const std::string& command);

// `args` appended to the harness binary of this build.
ProcessResult run_harness(const std::string& args);

// A fresh directory under the system temp directory, removed with its contents on destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

std::string read_text(const std::filesystem::path& file);
void write_text(const std::filesystem::path& file, const std::string& text);

}  // namespace hh::test
