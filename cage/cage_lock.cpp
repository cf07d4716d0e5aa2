// SPDX-License-Identifier: MIT
#include "cage/cage_lock.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <set>
#include <system_error>
#include <thread>

#include <fcntl.h>
#include <fmt/format.h>
#include <netdb.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include "common/echo.hpp"
#include "common/sha256.hpp"

namespace hh::cage {
namespace {

bool usable_directory(const char* dir) {
  struct stat st {};
  return ::stat(dir, &st) == 0 && S_ISDIR(st.st_mode) && ::access(dir, W_OK | X_OK) == 0;
}

// The address a host name resolves to, as the connection would use it (the first getaddrinfo result); the
// name itself when it does not resolve (the connection then fails and says so).
std::string numeric_host(const std::string& host, const std::string& port) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* result = nullptr;
  if (::getaddrinfo(host.c_str(), port.c_str(), &hints, &result) != 0 || !result) return host;
  char text[NI_MAXHOST] = {};
  const int rc = ::getnameinfo(result->ai_addr, result->ai_addrlen, text, sizeof text, nullptr, 0, NI_NUMERICHOST);
  ::freeaddrinfo(result);
  return rc == 0 ? std::string(text) : host;
}

// A file name for the line: its characters outside [A-Za-z0-9.-] as '_', and a hash of the whole name, so two
// lines whose names differ only in those characters still get two files.
std::string file_name_for(const std::string& line) {
  std::string safe;
  for (const char c : line) safe += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-') ? c : '_';
  if (safe.size() > 120) safe.resize(120);
  return fmt::format("harness-cage.{}.{}.lock", safe, sha256_hex(line).substr(0, 12));
}

// The holder's own command line (from /proc), bounded: what the refused process prints.
std::string own_command_line() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::string raw((std::istreambuf_iterator<char>(in)), {});
  std::string out;
  for (const char c : raw) out += c == '\0' ? ' ' : c;
  while (!out.empty() && out.back() == ' ') out.pop_back();
  if (const auto slash = out.rfind('/', out.find(' ')); slash != std::string::npos) out.erase(0, slash + 1);
  if (out.size() > 200) out.resize(200);
  return out;
}

LockHolder read_holder(const std::filesystem::path& file, const std::string& line) {
  LockHolder h{file, line, 0, {}};
  // The holder writes its PID right after it takes the lock: a reader that comes in between sees an empty
  // file, so it looks again for a moment.
  for (int attempt = 0; attempt < 20; ++attempt) {
    std::ifstream in(file);
    std::string first;
    if (in >> h.pid && h.pid > 0) {
      std::getline(in, first);
      std::getline(in, h.command);
      return h;
    }
    h.pid = 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return h;
}

[[noreturn]] void throw_busy(const LockHolder& h) {
  const std::string who = h.pid > 0 ? fmt::format("PID {}{}", h.pid, h.command.empty() ? "" : ": " + echo(h.command))
                                    : std::string("a process that has not written its PID yet");
  throw CageBusy(fmt::format("{} is driven by another process ({}; lock {}): one process per cage. Let it "
                             "finish, or stop it{} (its safe stop de-energises the coils)",
                             h.line, who, h.file.string(),
                             h.pid > 0 ? fmt::format(" with `kill -INT {}`", h.pid) : std::string()),
                 h);
}

}  // namespace

std::filesystem::path cage_lock_directory() {
  if (const char* dir = std::getenv("HARNESS_LOCK_DIR"); dir && *dir) return dir;
  if (usable_directory("/run/lock")) return "/run/lock";
  return "/tmp";
}

std::string lock_line_name(const ModbusEndpoint& endpoint) {
  if (endpoint.transport == ModbusEndpoint::Transport::tcp)
    return fmt::format("tcp:{}:{}", numeric_host(endpoint.host, endpoint.port), endpoint.port);
  std::error_code ec;
  const std::filesystem::path real = std::filesystem::canonical(endpoint.device, ec);
  return "rtu:" + (ec ? endpoint.device : real.string());
}

CageLock::CageLock(const CageConfig& config) {
  std::set<std::string> lines;  // sorted: every process takes them in the same order
  for (const auto& axis : config.axes) lines.insert(lock_line_name(axis.endpoint));
  for (const auto& board : config.relay_boards) lines.insert(lock_line_name(board.endpoint));
  const std::filesystem::path dir = cage_lock_directory();
  try {
    for (const auto& line : lines) {
      const std::filesystem::path file = dir / file_name_for(line);
      for (;;) {
        // Opened without O_CREAT first: with fs.protected_regular (Debian's default) an O_CREAT open of another
        // user's file in a sticky directory such as /tmp fails even when its mode allows it.
        int fd = ::open(file.c_str(), O_RDWR | O_CLOEXEC | O_NOFOLLOW);
        if (fd < 0 && errno == EACCES) fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
        if (fd < 0 && errno == ENOENT) {
          fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0666);
          if (fd >= 0) (void)::fchmod(fd, 0666);  // past the umask: another user's harness must lock it too
          if (fd < 0 && errno == EEXIST) continue;
        }
        if (fd < 0)
          throw InputError(
              fmt::format("cannot make the cage lock file {}: {} (set HARNESS_LOCK_DIR to a "
                          "directory every user of the cage can write)",
                          file.string(), std::strerror(errno)));
        if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
          const int err = errno;
          ::close(fd);
          if (err == EWOULDBLOCK) throw_busy(read_holder(file, line));
          throw InputError(fmt::format("cannot lock {}: {}", file.string(), std::strerror(err)));
        }
        // The previous holder removes its file as it lets go: a lock taken on a file that is no longer the one
        // at the path would exclude nobody, so look again.
        struct stat by_fd {
        }, by_path{};
        if (::fstat(fd, &by_fd) != 0 || ::stat(file.c_str(), &by_path) != 0 || by_fd.st_ino != by_path.st_ino ||
            by_fd.st_dev != by_path.st_dev) {
          ::close(fd);
          continue;
        }
        held_.push_back({file, fd});
        const std::string who = fmt::format("{}\n{}\n{}\n", ::getpid(), line, own_command_line());
        if (::ftruncate(fd, 0) == 0) (void)!::pwrite(fd, who.data(), who.size(), 0);
        break;
      }
    }
  } catch (...) {
    release();
    throw;
  }
}

CageLock::~CageLock() { release(); }

CageLock::CageLock(CageLock&& other) noexcept : held_(std::move(other.held_)) { other.held_.clear(); }

CageLock& CageLock::operator=(CageLock&& other) noexcept {
  if (this != &other) {
    release();
    held_ = std::move(other.held_);
    other.held_.clear();
  }
  return *this;
}

std::vector<std::filesystem::path> CageLock::files() const {
  std::vector<std::filesystem::path> out;
  for (const auto& h : held_) out.push_back(h.file);
  return out;
}

void CageLock::release() noexcept {
  // Removed while still locked (a process waiting on the old file sees the change and retries, above), so no
  // file is left behind in the lock directory.
  for (auto& h : held_) {
    (void)::unlink(h.file.c_str());
    ::close(h.fd);
  }
  held_.clear();
}

}  // namespace hh::cage
