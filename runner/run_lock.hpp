// SPDX-License-Identifier: MIT
#pragma once
// One process per run directory. A second `harness run --resume DIR` while the first still runs would identify
// and energise the same supplies; an advisory lock (flock(2)) on the directory itself refuses it. The lock
// goes with the process however it ends (even SIGKILL), so a crashed run never needs unlocking by hand.
#include <filesystem>

namespace hh::runner {

class RunLock {
 public:
  RunLock() = default;
  ~RunLock();
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

  // Locks `dir` for this process. Throws hh::InputError naming the directory when another process holds it,
  // and for a directory that exists but cannot be opened. A missing directory is not locked (held() stays
  // false): the store that the caller opens next reports it.
  void acquire(const std::filesystem::path& dir);
  [[nodiscard]] bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

}  // namespace hh::runner
