// SPDX-License-Identifier: MIT
#pragma once
// One process per cage. Two harness processes on one Modbus line interleave their writes: over TCP a second
// `cage set` took over the first one's supplies (it ramps down what it finds, then energises), and the first
// then stopped, blaming the front panel. Every Cage (and `cage off`) takes an advisory lock (flock(2)) per line
// its configuration names — a serial port, a TCP gateway — on a file named after that line, before it sends a
// frame. A second process is refused (hh::InputError, exit 2) with the holder's PID, which the holder writes
// into the file. The lock goes with the process however it ends (SIGKILL included): a lock file left by a dead
// process is taken over at once, so `harness cage off` after a crash never needs unlocking by hand.
//
// Where: $HARNESS_LOCK_DIR when set, else /run/lock (Debian's tmpfs for lock files, writable by every user),
// else /tmp. Not $XDG_RUNTIME_DIR: it is per user, and a second user's harness would not see the first's lock.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cage/cage_config.hpp"
#include "cage/modbus_endpoint.hpp"
#include "common/errors.hpp"

namespace hh::cage {

// What a refused process learns about the holder.
struct LockHolder {
  std::filesystem::path file;
  std::string line;     // "tcp:127.0.0.1:1502", "rtu:/dev/ttyUSB0"
  long pid = 0;         // 0 when the holder had not written it yet
  std::string command;  // the holder's command line, as it wrote it (bounded)
};

// Thrown when another live process holds a line of the cage; an InputError (exit 2), so the commands that do
// not catch it refuse the same way.
struct CageBusy : InputError {
  CageBusy(const std::string& message, LockHolder who) : InputError(message), holder(std::move(who)) {}
  LockHolder holder;
};

// The line an endpoint is on, as the lock names it: a serial port by its real path (a /dev/serial/by-id/ link
// and the ttyUSB node it points to are one port; baud and framing do not matter), a TCP gateway by the
// address its host resolves to and the port.
[[nodiscard]] std::string lock_line_name(const ModbusEndpoint& endpoint);
// The directory the lock files go in (see above).
[[nodiscard]] std::filesystem::path cage_lock_directory();

class CageLock {
 public:
  CageLock() = default;
  // Locks every line of the configuration (its supplies' and relay boards' connections), in a fixed order.
  // Throws CageBusy naming the holder when another process holds one (the lines taken so far are released),
  // hh::InputError when a lock file cannot be made (naming it and $HARNESS_LOCK_DIR).
  explicit CageLock(const CageConfig& config);
  ~CageLock();
  CageLock(CageLock&& other) noexcept;
  CageLock& operator=(CageLock&& other) noexcept;
  CageLock(const CageLock&) = delete;
  CageLock& operator=(const CageLock&) = delete;

  [[nodiscard]] bool held() const { return !held_.empty(); }
  [[nodiscard]] std::vector<std::filesystem::path> files() const;

 private:
  struct Held {
    std::filesystem::path file;
    int fd = -1;
  };
  void release() noexcept;
  std::vector<Held> held_;
};

}  // namespace hh::cage
