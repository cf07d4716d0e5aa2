// SPDX-License-Identifier: MIT
// The per-cage lock (cage/cage_lock.hpp) in one process: a second holder of a line is refused with the first's
// PID (flock(2) locks conflict between two open files of one process as between two processes), a lock left
// by a killed process is taken over, a serial port is one line whatever name it is reached by, and the files
// go when the lock does.
#include "cage/cage_lock.hpp"

#include <csignal>
#include <cstdlib>
#include <filesystem>

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include "run_process.hpp"
#include "tests/cage/sim_fixture.hpp"

using namespace hh::cage;
using Catch::Matchers::Contains;

namespace {

// HARNESS_LOCK_DIR pointed at a private directory for one test, restored after it.
struct PrivateLockDir {
  hh::test::TempDir dir;
  std::string before;
  bool had = false;
  PrivateLockDir() {
    if (const char* v = std::getenv("HARNESS_LOCK_DIR")) {
      had = true;
      before = v;
    }
    setenv("HARNESS_LOCK_DIR", dir.path().c_str(), 1);
  }
  ~PrivateLockDir() {
    if (had)
      setenv("HARNESS_LOCK_DIR", before.c_str(), 1);
    else
      unsetenv("HARNESS_LOCK_DIR");
  }
  [[nodiscard]] int files() const {
    int n = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++n;
    return n;
  }
};

}  // namespace

TEST_CASE("a cage's lines are locked by one holder at a time, naming its PID", "[cage][lock]") {
  PrivateLockDir locks;
  const CageConfig config = test::example_config();  // one gateway: the supplies and the relay board
  CHECK(cage_lock_directory() == locks.dir.path());
  {
    CageLock first(config);
    CHECK(first.held());
    REQUIRE(first.files().size() == 1);  // every device of sim.toml is behind tcp:127.0.0.1:1502
    CHECK(locks.files() == 1);
    try {
      CageLock second(config);
      FAIL("a second lock of the same cage was granted");
    } catch (const CageBusy& e) {
      CHECK(e.holder.pid == ::getpid());
      CHECK(e.holder.line == "tcp:127.0.0.1:1502");
      CHECK_THAT(e.what(), Contains(fmt::format("PID {}", ::getpid())) && Contains("tcp:127.0.0.1:1502") &&
                               Contains("one process per cage"));
    }
    // Another cage file on the same gateway is the same line.
    CageConfig other = config;
    other.name = "another name";
    for (auto& a : other.axes) a.endpoint.unit += 20;
    CHECK_THROWS_AS(CageLock(other), CageBusy);
  }
  CHECK(locks.files() == 0);  // released and removed
  CHECK_NOTHROW(CageLock(config));
}

TEST_CASE("a lock left by a killed process is taken over", "[cage][lock]") {
  PrivateLockDir locks;
  const CageConfig config = test::example_config();
  int ready[2];
  REQUIRE(::pipe(ready) == 0);
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    try {
      CageLock held(config);
      (void)!::write(ready[1], "x", 1);
      for (;;) ::pause();
    } catch (...) {
      ::_exit(3);
    }
  }
  char c = 0;
  REQUIRE(::read(ready[0], &c, 1) == 1);
  ::close(ready[0]);
  ::close(ready[1]);
  try {
    CageLock refused(config);
    FAIL("the lock of a live process was granted");
  } catch (const CageBusy& e) {
    CHECK(e.holder.pid == child);
  }
  ::kill(child, SIGKILL);  // no destructor: its file stays, with its PID in it
  ::waitpid(child, nullptr, 0);
  CHECK(locks.files() == 1);
  CageLock after(config);
  CHECK(after.held());
}

TEST_CASE("a serial port is one line whatever path names it", "[cage][lock][rtu]") {
  PrivateLockDir locks;
  hh::test::TempDir dir;
  const std::string device = dir.write("ttyFAKE0", "");
  const std::string link = dir.path() + "/by-id-link";
  std::filesystem::create_symlink(device, link);
  ModbusEndpoint a = parse_endpoint("rtu:" + device + "?baud=115200&slave=1");
  ModbusEndpoint b = parse_endpoint("rtu:" + link + "?baud=9600&slave=3");
  CHECK(lock_line_name(a) == lock_line_name(b));
  CHECK(lock_line_name(a) == "rtu:" + std::filesystem::canonical(device).string());
  CageConfig one = test::example_config();
  CageConfig two = one;
  for (auto& axis : one.axes) axis.endpoint = a;
  for (auto& axis : two.axes) axis.endpoint = b;
  one.relay_boards.clear();
  two.relay_boards.clear();
  CageLock first(one);
  CHECK_THROWS_AS(CageLock(two), CageBusy);
}
