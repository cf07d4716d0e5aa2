// SPDX-License-Identifier: MIT
#include "runner/run_lock.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include "common/errors.hpp"

namespace hh::runner {

RunLock::~RunLock() {
  if (fd_ >= 0) ::close(fd_);
}

void RunLock::acquire(const std::filesystem::path& dir) {
  if (fd_ >= 0) return;
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0 && (errno == ENOENT || errno == ENOTDIR)) return;  // nothing to lock: opening the store says why
  if (fd < 0)
    throw InputError(fmt::format("{}: cannot open the run directory: {}", dir.string(), std::strerror(errno)));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd);
    if (err == EWOULDBLOCK)
      throw InputError(
          fmt::format("{}: another harness process is running this campaign (the run directory is "
                      "locked); let it finish or stop it (Ctrl-C) before resuming",
                      dir.string()));
    throw InputError(fmt::format("{}: cannot lock the run directory: {}", dir.string(), std::strerror(err)));
  }
  fd_ = fd;
}

}  // namespace hh::runner
