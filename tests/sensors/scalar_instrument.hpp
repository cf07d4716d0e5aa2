// SPDX-License-Identifier: MIT
#pragma once
// tests/sensors/scalar_instrument.py — a total-field magnetometer on a pseudo-terminal, written in Python
// independently of the harness's reader — started from a test: its device path, and its stdin for commands
// ("F 50000", "Q 0", "UNIT uT", "RAW text", "SPLIT 30").
#include <chrono>
#include <csignal>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace hh::test {

class ScalarInstrument {
 public:
  // `args`: the script's options ("--rate", "5", ...).
  explicit ScalarInstrument(const std::vector<std::string>& args) {
    int in[2], out[2];
    if (pipe2(in, O_CLOEXEC) != 0 || pipe2(out, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
    std::vector<std::string> argv{"/usr/bin/python3",
                                  std::string(HARNESS_SOURCE_DIR) + "/tests/sensors/scalar_instrument.py"};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> c_args;
    for (auto& a : argv) c_args.push_back(a.data());
    c_args.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, in[0], 0);
    posix_spawn_file_actions_adddup2(&actions, out[1], 1);
    const int rc = posix_spawn(&pid_, c_args[0], &actions, nullptr, c_args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(in[0]);
    close(out[1]);
    in_ = in[1];
    out_ = out[0];
    if (rc != 0) throw std::runtime_error("cannot start python3");
    // "READY /dev/pts/N"
    std::string seen;
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (seen.find('\n') == std::string::npos) {
      if (std::chrono::steady_clock::now() > end) throw std::runtime_error("the instrument did not start: " + seen);
      pollfd p{out_, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      char buffer[256];
      const ssize_t n = read(out_, buffer, sizeof buffer);
      if (n <= 0) throw std::runtime_error("the instrument exited: " + seen);
      seen.append(buffer, static_cast<std::size_t>(n));
    }
    if (!seen.starts_with("READY ")) throw std::runtime_error("the instrument said: " + seen);
    device_ = seen.substr(6, seen.find('\n') - 6);
  }
  ~ScalarInstrument() {
    if (in_ >= 0) close(in_);
    if (out_ >= 0) close(out_);
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
    }
  }
  ScalarInstrument(const ScalarInstrument&) = delete;
  ScalarInstrument& operator=(const ScalarInstrument&) = delete;

  [[nodiscard]] const std::string& device() const { return device_; }
  // Waits for a line `word` the instrument prints on stdout from now on (what it printed before is dropped);
  // std::runtime_error after timeout_s.
  void wait_for_line(const std::string& word, double timeout_s) const {
    char buffer[4096];
    for (pollfd p{out_, POLLIN, 0}; poll(&p, 1, 0) > 0 && read(out_, buffer, sizeof buffer) > 0;) {
    }
    std::string seen;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      for (auto nl = seen.find('\n'); nl != std::string::npos; nl = seen.find('\n')) {
        if (seen.substr(0, nl) == word) return;
        seen.erase(0, nl + 1);
      }
      if (std::chrono::steady_clock::now() > end) throw std::runtime_error("the instrument never said " + word);
      pollfd p{out_, POLLIN, 0};
      if (poll(&p, 1, 20) <= 0) continue;
      const ssize_t n = read(out_, buffer, sizeof buffer);
      if (n <= 0) throw std::runtime_error("the instrument exited");
      seen.append(buffer, static_cast<std::size_t>(n));
    }
  }
  void command(const std::string& line) const {
    const std::string text = line + "\n";
    if (write(in_, text.data(), text.size()) != static_cast<ssize_t>(text.size()))
      throw std::runtime_error("the instrument does not take commands");
  }

 private:
  pid_t pid_ = -1;
  int in_ = -1, out_ = -1;
  std::string device_;
};

}  // namespace hh::test
