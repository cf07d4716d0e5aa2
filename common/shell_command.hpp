// SPDX-License-Identifier: MIT
#pragma once
// One external command run to completion with a deadline: `/bin/sh -c TEXT` in its own process group, stdin
// from /dev/null, stdout and stderr captured. Used for equipment the harness drives through a vendor's tool (the
// satellite's ground-support equipment of an auxiliary channel, cage/command_channel.hpp). A command that
// outlives its deadline is sent SIGTERM, then SIGKILL one second later, as a group (a shell's children too).
#include <string>

namespace hh {

struct ShellResult {
  int exit_code = -1;      // the exit status; -1 when it did not exit (a signal, the deadline)
  int signal = 0;          // the signal that ended it, else 0
  bool timed_out = false;  // the deadline passed: the group was killed
  std::string out;         // stdout (at most 64 KiB kept)
  std::string err;         // stderr (at most 64 KiB kept)
  [[nodiscard]] bool ok() const { return exit_code == 0 && !timed_out; }
  // "exit status 3", "killed by signal 9", "timed out after 2 s"; the first line of stderr when there is one.
  [[nodiscard]] std::string describe(double timeout_s) const;
};

// Throws std::runtime_error only when no process can be started (fork or pipe failing).
[[nodiscard]] ShellResult run_shell_command(const std::string& text, double timeout_s);

}  // namespace hh
