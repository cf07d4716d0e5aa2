// SPDX-License-Identifier: MIT
// An auxiliary channel driven by an external command (issue 25): real child processes through /bin/sh — a
// command that works and prints its current, one that fails, hangs past its deadline (and leaves a child),
// prints garbage or nothing — and safe_command run after each failure and by `harness cage off`.
#include "cage/command_channel.hpp"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "cage/force_off.hpp"
#include "common/errors.hpp"
#include "common/file_text.hpp"
#include "common/shell_command.hpp"
#include "tests/cage/scratch_log.hpp"
#include "tests/cage/sim_fixture.hpp"

using namespace hh::cage;
using Catch::Matchers::Contains;

namespace {

CommandChannelConfig channel(const test::ScratchLog& s, const std::string& command, double timeout_s = 5) {
  CommandChannelConfig c;
  c.command = command;
  c.safe_command = fmt::format("echo safe >> {}", s.log());
  c.timeout_s = timeout_s;
  c.max_current_A = 0.25;
  c.where_command = "cage.toml:41";
  c.where_max_current = "cage.toml:44";
  return c;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

TEST_CASE("the level is substituted in fixed point and the printed current read back", "[cage][auxiliary][command]") {
  CHECK(command_for_level("gse set mtq_x {level} # {level}", -0.125) == "gse set mtq_x -0.125000 # -0.125000");
  CHECK(command_for_level("gse {level}", -0.0) == "gse 0.000000");
  CHECK(command_for_level("gse {level}", 1e-7) == "gse 0.000000");
  CHECK(printed_current_A("ok\ncurrent_A = 0.1234\n") == Approx(0.1234));
  CHECK(printed_current_A("current_A: -2e-3\r\n") == Approx(-0.002));
  CHECK(printed_current_A("current_A=1\ncurrent_A=2\n") == 2.0);  // the last one
  CHECK_FALSE(printed_current_A("set to 0.1 A\n").has_value());
  CHECK_FALSE(printed_current_A("current_Amps = 3\n").has_value());
  CHECK_THROWS_WITH(printed_current_A("current_A = 0.1 A\n"), Contains("'current_A = 0.1 A', not a current"));
  CHECK_THROWS_WITH(printed_current_A("current_A = nan\n"), Contains("not a current"));
  CHECK_THROWS_WITH(printed_current_A("current_A =\n"), Contains("not a current"));
}

TEST_CASE("a command channel runs its command with the level and returns what it printed",
          "[cage][auxiliary][command]") {
  test::ScratchLog s;
  CommandChannel ch("mtq_x",
                    channel(s, fmt::format("echo set {{level}} >> {0}; echo current_A = {{level}}", s.log())));
  CHECK(ch.set_level(0.1) == Approx(0.1));
  CHECK(ch.set_level(-0.25) == Approx(-0.25));
  CHECK(s.logged() == "set 0.100000\nset -0.250000\n");
  // Beyond the rating, or not a number: refused before anything runs.
  CHECK_THROWS_WITH(ch.set_level(0.3), Contains("level 0.3 A is outside ±0.25 A (cage.toml:44)"));
  CHECK_THROWS_AS(ch.set_level(std::nan("")), std::invalid_argument);
  CHECK(s.logged() == "set 0.100000\nset -0.250000\n");
  // One that prints no current: no read-back, no error.
  CommandChannel quiet("heater", channel(s, "true"));
  CHECK_FALSE(quiet.set_level(0.2).has_value());
}

TEST_CASE("a command that fails, prints garbage or hangs is followed by safe_command and a hardware error",
          "[cage][auxiliary][command]") {
  test::ScratchLog s;
  SECTION("a non-zero exit, with its stderr") {
    CommandChannel ch("mtq_x", channel(s, "echo 'gse: no link' >&2; exit 3 # {level}"));
    CHECK_THROWS_MATCHES(
        ch.set_level(0.1), hh::HardwareError,
        Catch::Matchers::Message(
            "auxiliary channel mtq_x: the command for 0.1 A (cage.toml:41) failed: exit status 3: 'gse: "
            "no link'; safe_command ran"));
    CHECK(s.logged() == "safe\n");
  }
  SECTION("killed by a signal") {
    CommandChannel ch("mtq_x", channel(s, "kill -9 $$ # {level}"));
    CHECK_THROWS_WITH(ch.set_level(0.1), Contains("killed by signal 9") && Contains("safe_command ran"));
    CHECK(s.logged() == "safe\n");
  }
  SECTION("garbage where the current should be") {
    CommandChannel ch("mtq_x", channel(s, "echo 'current_A = \x1b[31mERR'  # {level}"));
    CHECK_THROWS_WITH(ch.set_level(0.1), Contains("not a current in A") && Contains("safe_command ran"));
    CHECK(s.logged() == "safe\n");
  }
  SECTION("a hang past the deadline, with a child that holds the pipe") {
    CommandChannel ch("mtq_x", channel(s, "sleep 30 & sleep 30 # {level}", 0.5));
    const auto t0 = std::chrono::steady_clock::now();
    CHECK_THROWS_WITH(ch.set_level(0.1), Contains("timed out after 0.5 s") && Contains("safe_command ran"));
    CHECK(seconds_since(t0) < 3);  // the deadline, the SIGTERM, and safe_command: not the child's 30 s
    CHECK(s.logged() == "safe\n");
  }
  SECTION("a command that ignores SIGTERM is killed one second later") {
    CommandChannel ch("mtq_x", channel(s, "trap '' TERM; while :; do sleep 0.05; done # {level}", 0.3));
    const auto t0 = std::chrono::steady_clock::now();
    CHECK_THROWS_WITH(ch.set_level(0.1), Contains("timed out after 0.3 s"));
    const double took = seconds_since(t0);
    CHECK(took > 1.2);
    CHECK(took < 4);
  }
  SECTION("a safe_command that fails too is named") {
    CommandChannelConfig c = channel(s, "exit 1 # {level}");
    c.safe_command = "echo 'relay stuck' >&2; exit 2";
    CommandChannel ch("mtq_x", c);
    CHECK_THROWS_WITH(ch.set_level(0.1),
                      Contains("exit status 1") && Contains("safe_command failed too: exit status 2: 'relay stuck'"));
  }
}

TEST_CASE("[auxiliary.NAME] with a command: its keys, and cage off runs its safe_command",
          "[cage][config][auxiliary][command][force-off]") {
  test::ScratchLog s;
  const std::string table = fmt::format(R"(
[auxiliary.mtq_z]
command = "echo set {{level}} >> {0}"
safe_command = "echo safe >> {0}"
timeout_s = 2
max_current_A = 0.2
)",
                                        s.log());
  const std::string base = hh::read_text_file(test::example_path("sim.toml"));
  const CageConfig c = test::config_from(base + table, "cage.toml");
  REQUIRE(c.auxiliary.size() == 1);
  const AuxiliaryConfig& x = c.auxiliary[0];
  CHECK(x.driver == AuxiliaryDriver::command);
  CHECK(x.command.timeout_s == 2);
  CHECK(x.max_current_A() == 0.2);
  CHECK_THAT(x.where, Contains("cage.toml:"));

  auto refused = [&](const std::string& from, const std::string& to) {
    std::string t = table;
    const auto at = t.find(from);
    REQUIRE(at != std::string::npos);
    t.replace(at, from.size(), to);
    try {
      (void)test::config_from(base + t, "cage.toml");
    } catch (const hh::InputError& e) {
      return std::string(e.what());
    }
    FAIL("accepted");
    return std::string();
  };
  CHECK_THAT(refused("set {level}", "set"), Contains("key 'auxiliary.mtq_z.command': must hold {level}"));
  CHECK_THAT(refused("echo safe", "echo {level}"), Contains("key 'auxiliary.mtq_z.safe_command': takes no {level}"));
  CHECK_THAT(refused("timeout_s = 2", "timeout_s = 0"), Contains("key 'auxiliary.mtq_z.timeout_s'"));
  CHECK_THAT(refused("max_current_A = 0.2\n", ""), Contains("key 'auxiliary.mtq_z.max_current_A'"));
  CHECK_THAT(refused("timeout_s = 2", "timeout_s = 2\nconnection = \"tcp:127.0.0.1:1502?unit=9\""),
             Contains("key 'auxiliary.mtq_z.connection': not for a channel driven by a command"));
  CHECK_THAT(refused("timeout_s = 2", "timeout_s = 2\nretries = 3"),
             Contains("unknown key 'auxiliary.mtq_z.retries'"));
  CHECK_THAT(refused("safe_command = ", "safe_commnd = "),
             Contains("key 'auxiliary.mtq_z.safe_command': is required but missing"));

  // A simulation refuses it: it would run the real command.
  hh::VirtualClock clock;
  CHECK_THROWS_WITH(sim::SimulatedCage(c, test::exact_parameters(), clock),
                    Contains("auxiliary channel mtq_z is driven by a command, which a simulation would run"));
  // cage off: the coils (here the simulator's) and the channel's safe_command.
  sim::SimulatedCage sim(test::example_config(), test::exact_parameters(), clock);
  CageConfig client = sim.client_config(test::example_config());
  client.auxiliary = c.auxiliary;
  const auto items = force_off(client, clock);
  REQUIRE(items.size() == 5);  // three supplies, the channel, the relay board
  CHECK(items[3].device == "auxiliary mtq_z");
  CHECK(items[3].ok);
  CHECK(items[3].detail == "safe_command ran");
  CHECK(s.logged() == "safe\n");
  CHECK(test::all_off(sim));
}
