// SPDX-License-Identifier: MIT
#include "common/shell_command.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <stdexcept>

#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include "common/echo.hpp"

namespace hh {

namespace {

constexpr std::size_t kKeptBytes = std::size_t{64} * 1024;

void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

// Reads what is there; false at end of file.
bool drain(int fd, std::string& into) {
  std::array<char, 4096> buffer{};
  const ssize_t n = ::read(fd, buffer.data(), buffer.size());
  if (n < 0) return errno == EINTR || errno == EAGAIN;
  if (n == 0) return false;
  const std::size_t room = kKeptBytes > into.size() ? kKeptBytes - into.size() : 0;
  into.append(buffer.data(), std::min(room, static_cast<std::size_t>(n)));
  return true;
}

// After the command exited: what is already in the pipe, without waiting for more.
void drain_rest(int& fd, std::string& into) {
  if (fd < 0) return;
  ::fcntl(fd, F_SETFL, O_NONBLOCK);
  std::array<char, 4096> buffer{};
  for (;;) {
    const ssize_t n = ::read(fd, buffer.data(), buffer.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    const std::size_t room = kKeptBytes > into.size() ? kKeptBytes - into.size() : 0;
    into.append(buffer.data(), std::min(room, static_cast<std::size_t>(n)));
  }
  close_fd(fd);
}

}  // namespace

std::string ShellResult::describe(double timeout_s) const {
  std::string what = timed_out     ? fmt::format("timed out after {} s", timeout_s)
                     : signal != 0 ? fmt::format("killed by signal {}", signal)
                                   : fmt::format("exit status {}", exit_code);
  const auto end = err.find('\n');
  const std::string first = err.substr(0, end);
  if (!first.empty()) what += ": " + echo(first, 200);
  return what;
}

ShellResult run_shell_command(const std::string& text, double timeout_s) {
  int out_pipe[2] = {-1, -1};
  int err_pipe[2] = {-1, -1};
  if (::pipe2(out_pipe, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) {
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    for (int fd : {out_pipe[0], out_pipe[1], err_pipe[0], err_pipe[1]}) ::close(fd);
    throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  }
  if (pid == 0) {  // the child: only async-signal-safe calls until exec
    ::setpgid(0, 0);
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0) ::dup2(null, 0);
    ::dup2(out_pipe[1], 1);
    ::dup2(err_pipe[1], 2);
    // The harness blocks or handles these (common/stop_signal.hpp); the command starts with the defaults.
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    for (int s : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) ::signal(s, SIG_DFL);
    ::execl("/bin/sh", "sh", "-c", text.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also here: no race with the child's own call
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  int out_fd = out_pipe[0], err_fd = err_pipe[0];

  ShellResult r;
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  auto kill_at = Clock::time_point::max();
  int status = 0;
  bool exited = false;
  while (!exited) {
    const auto now = Clock::now();
    if (!r.timed_out && now >= deadline) {
      r.timed_out = true;
      ::kill(-pid, SIGTERM);
      kill_at = now + std::chrono::seconds(1);
    } else if (r.timed_out && now >= kill_at) {
      ::kill(-pid, SIGKILL);
      kill_at = Clock::time_point::max();
    }
    std::array<pollfd, 2> fds{{{out_fd, POLLIN, 0}, {err_fd, POLLIN, 0}}};
    ::poll(fds.data(), fds.size(), 20);
    if (out_fd >= 0 && (fds[0].revents & (POLLIN | POLLHUP | POLLERR)) && !drain(out_fd, r.out)) close_fd(out_fd);
    if (err_fd >= 0 && (fds[1].revents & (POLLIN | POLLHUP | POLLERR)) && !drain(err_fd, r.err)) close_fd(err_fd);
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) exited = true;
  }
  // A background grandchild may still hold the pipes: what it writes later is not the command's answer.
  ::kill(-pid, SIGKILL);
  drain_rest(out_fd, r.out);
  drain_rest(err_fd, r.err);
  if (WIFEXITED(status)) {
    r.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    r.signal = WTERMSIG(status);
  }
  return r;
}

}  // namespace hh
