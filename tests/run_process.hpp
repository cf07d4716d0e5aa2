// SPDX-License-Identifier: MIT
#pragma once
// For CLI tests: run a program, feed its standard input, collect stdout, stderr and the exit code.
#include <string>
#include <vector>

namespace hh::test {

struct ProcessResult {
  int exit_code = -1;   // the exit status, or 128 + signal when killed by a signal
  int term_signal = 0;  // the signal that killed it; 0 when it exited (a handled signal's 128 + N is an exit)
  std::string out;
  std::string err;
};

// How many times longer than in the Release build a test's wall-time bound may be: HARNESS_TIME_FACTOR, a number
// >= 1 (scripts/sanitize.sh sets it for its sanitizer trees, whose code runs several times slower), 1 when
// unset. The helpers below scale their timeouts by it; a test with a bound of its own multiplies it too.
[[nodiscard]] double time_factor();

// Runs argv[0] with the arguments (no shell). `input` is written to its standard input.
[[nodiscard]] ProcessResult run_process(const std::vector<std::string>& argv, const std::string& input = "");

// Runs argv with standard output (and standard error, `both`) on a pipe whose reader has gone: every write fails
// with EPIPE from the start. The output so lost is not collected; with `both` false stderr is.
[[nodiscard]] ProcessResult run_with_dead_output(const std::vector<std::string>& argv, bool both = false);

// Runs build/bin/harness with the arguments. Defined in run_harness.cpp, which only the CLI test programs
// (harness_add_cli_test, tests/CMakeLists.txt) link: a unit test program that calls it does not link.
[[nodiscard]] ProcessResult run_harness(const std::vector<std::string>& args, const std::string& input = "");

// A program left running while the test talks to it (a simulator, a held set point): its output is read as it
// comes, it can be signalled, and finish() collects the exit code (128 + N after signal N). The destructor
// kills it if it is still running.
class BackgroundProcess {
 public:
  explicit BackgroundProcess(const std::vector<std::string>& argv);
  ~BackgroundProcess();
  BackgroundProcess(const BackgroundProcess&) = delete;
  BackgroundProcess& operator=(const BackgroundProcess&) = delete;

  // Reads stdout until it contains `text` (true) or timeout_s (x time_factor()) passes (false).
  bool wait_for_output(const std::string& text, double timeout_s = 10);
  // The same on stderr.
  bool wait_for_error(const std::string& text, double timeout_s = 10);
  // The reader goes away: both pipes' read ends closed, so that the program's next write fails (EPIPE), as under
  // `2>&1 | head -1` once head has exited. Nothing more is collected.
  void close_output();
  void signal(int signal_number);
  // Waits for the exit (SIGKILL after timeout_s x time_factor()) and returns everything it printed.
  ProcessResult finish(double timeout_s = 30);
  [[nodiscard]] const std::string& out() const { return result_.out; }
  [[nodiscard]] int pid() const { return pid_; }

 private:
  bool pump(double timeout_s);  // false when nothing arrived
  int pid_ = -1;
  int out_fd_ = -1;
  int err_fd_ = -1;
  bool reaped_ = false;
  ProcessResult result_;
};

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
