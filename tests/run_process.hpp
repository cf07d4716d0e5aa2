#pragma once
// For CLI tests: run a program, feed its standard input, collect stdout, stderr and the exit code.
#include <string>
#include <vector>

namespace hh::test {

struct ProcessResult {
  int exit_code = -1;    // the exit status, or 128 + signal when killed by a signal
  std::string out;
  std::string err;
};

// Runs argv[0] with the arguments (no shell). `input` is written to its standard input.
[[nodiscard]] ProcessResult run_process(const std::vector<std::string>& argv, const std::string& input = "");

// Runs build/bin/harness with the arguments.
[[nodiscard]] ProcessResult run_harness(const std::vector<std::string>& args, const std::string& input = "");

// A fresh empty directory under the system temp dir, removed by the destructor.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::string& path() const { return path_; }
  // Writes `content` to path()/name and returns the full path.
  std::string write(const std::string& name, const std::string& content) const;

 private:
  std::string path_;
};

}  // namespace hh::test
