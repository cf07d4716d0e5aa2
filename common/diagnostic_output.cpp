// SPDX-License-Identifier: MIT
#include "common/diagnostic_output.hpp"

#include <atomic>
#include <cerrno>

#include <fcntl.h>
#include <poll.h>
#include <stdio_ext.h>
#include <unistd.h>

namespace hh::diag {
namespace {

struct StreamState {
  std::atomic<bool> lost{false};
  std::atomic<bool> stalled{false};  // the last write found the reader not reading: do not wait again
};
StreamState g_stdout, g_stderr;

StreamState* state_of(std::FILE* stream) {
  if (stream == stdout) return &g_stdout;
  if (stream == stderr) return &g_stderr;
  return nullptr;
}

// Whether `fd` takes a write now, waiting up to `wait_ms`. A closed pipe or a hung-up terminal is "ready": the
// write then fails at once with EPIPE or EIO.
bool writable(int fd, int wait_ms) {
  pollfd p{fd, POLLOUT, 0};
  for (;;) {
    const int n = ::poll(&p, 1, wait_ms);
    if (n > 0) return true;
    if (n == 0) return false;
    if (errno != EINTR) return true;  // let the write report it
    wait_ms = 0;                      // a signal (a stop request): look once more, without waiting
  }
}

}  // namespace

bool write(std::FILE* stream, std::string_view text) noexcept {
  const int saved = errno;
  StreamState* state = state_of(stream);
  const int fd = ::fileno(stream);
  bool ok = fd >= 0;
  if (ok && !writable(fd, state && state->stalled.load() ? 0 : 1000)) {
    ok = false;
    if (state) state->stalled = true;
  }
  if (ok) {
    ok = std::fwrite(text.data(), 1, text.size(), stream) == text.size();
    ok = std::fflush(stream) == 0 && ok;
    if (ok && state) state->stalled = false;
  }
  if (!ok) {
    // Dropped for good: neither a later write nor exit() may retry the unwritten bytes.
    std::clearerr(stream);
    ::__fpurge(stream);
    if (state) state->lost = true;
  }
  errno = saved;
  return ok;
}

bool lost(std::FILE* stream) noexcept {
  const StreamState* state = state_of(stream);
  return state && state->lost.load();
}

bool notice(std::string_view text) noexcept {
  if (write(stderr, text) || write(stdout, text)) return true;
  const int saved = errno;
  bool ok = false;
  const int fd = ::open("/dev/tty", O_WRONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd >= 0) {
    ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
    ::close(fd);
  }
  errno = saved;
  return ok;
}

void keep_standard_descriptors_open() noexcept {
  for (int fd = 0; fd <= 2; ++fd) {
    if (::fcntl(fd, F_GETFD) != -1 || errno != EBADF) continue;
    // open() returns the lowest free descriptor: this one, as the lower ones are open by now.
    const int got = ::open("/dev/null", fd == 0 ? O_RDONLY : O_WRONLY);
    if (got >= 0 && got != fd) ::close(got);
  }
}

}  // namespace hh::diag
