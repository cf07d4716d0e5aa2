// SPDX-License-Identifier: MIT
// `harness doctor --sim` (the real binary) against the simulated twin, healthy and under each simulated fault:
// the line that names the fault says warn or fail with a fix, the exit code follows, and the coils end off.
#include <regex>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "run_process.hpp"

using hh::test::ProcessResult;
using hh::test::TempDir;

namespace {

const std::string cage_file = std::string(HARNESS_SOURCE_DIR) + "/cage/examples/sim.toml";

ProcessResult doctor(std::vector<std::string> extra) {
  std::vector<std::string> args = {"doctor", "--sim", "--cage", cage_file, "--json"};
  args.insert(args.end(), extra.begin(), extra.end());
  return hh::test::run_harness(args);
}

// The check named `name` (the first), from the JSON report.
nlohmann::json check(const ProcessResult& r, const std::string& name) {
  const auto j = nlohmann::json::parse(r.out);
  for (const auto& c : j["checks"])
    if (c["name"] == name) return c;
  FAIL("no check named " << name << " in " << r.out);
  return {};
}

}  // namespace

TEST_CASE("doctor --sim: a healthy simulated rig passes every check", "[doctor][cli]") {
  const ProcessResult r = doctor({});
  INFO(r.out << r.err);
  CHECK(r.exit_code == 0);
  for (const std::string name : {"supply x", "supply y", "supply z", "rm3100", "mmc5983", "ambient",
                                 "coil resistance x", "coil resistance z", "polarity x", "polarity y", "polarity z"})
    CHECK(check(r, name)["status"] == "pass");
  CHECK_THAT(check(r, "supply x")["detail"].get<std::string>(), Catch::Contains("Riden RD6006"));
  // The text form: one line per check, and the verdict.
  const ProcessResult text = hh::test::run_harness({"doctor", "--sim", "--cage", cage_file});
  CHECK(text.exit_code == 0);
  CHECK(std::regex_search(text.out, std::regex("pass  polarity x +\\+0\\.300 A")));
  CHECK_THAT(text.out, Catch::Contains("doctor: everything passed"));
}

TEST_CASE("doctor --sim under each simulated fault names it, with the fix", "[doctor][cli][fault]") {
  TempDir dir;
  struct Case {
    std::string what;
    std::vector<std::string> args;
    std::string line;
    std::string status;
    std::string detail;
  };
  const auto sim_config = [&](const std::string& name, const std::string& text) { return dir.write(name, text); };
  const std::vector<Case> cases = {
      {"a silent supply", {"--fault", "kind=no_reply,target=y,count=0"}, "supply y", "fail", "no valid reply"},
      {"an exception reply",
       {"--fault", "kind=exception,target=x,code=4,count=0"},
       "supply x",
       "fail",
       "server device failure"},
      {"an absent RM3100",
       {"--sim-config", sim_config("nack.toml", "[rm3100]\nfault = \"nack\"\n")},
       "rm3100",
       "fail",
       "no ACK"},
      {"a failed RM3100 self-test",
       {"--sim-config", sim_config("bist.toml", "[rm3100]\nfault = \"bist_fail\"\n")},
       "rm3100",
       "fail",
       "FAILED"},
      {"a stuck MMC5983MA temperature flag",
       {"--sim-config", sim_config("temp.toml", "[mmc5983]\nfault = \"temperature_stuck\"\n")},
       "mmc5983",
       "warn",
       "temperature unavailable"},
      {"the X coil wired reversed",
       {"--sim-config", sim_config("reversed.toml",
                                   "[cage]\ntrue_coil_matrix_uT_per_A = [[-47.60, 0.35, -0.22], [0.28, 48.90, 0.41], "
                                   "[-0.31, 0.19, 50.30]]\n")},
       "polarity x",
       "fail",
       "reversed"},
      {"a frozen sensor (0 µT of change for both polarities)",
       {"--sim-config", sim_config("frozen.toml", "[rm3100]\nfault = \"frozen\"\n")},
       "polarity x",
       "fail",
       "no response"},
      {"a slow supply (0.24 s replies against the 0.25 s timeout)",
       {"--fault", "kind=late_reply,target=y,delay_s=0.24,count=0"},
       "supply y",
       "warn",
       "its replies take up to 0.2"},
      {"an ambient far from the configured one",
       {"--sim-config", sim_config("ambient.toml", "[cage]\nambient_offset_uT = [12.0, 0.0, -6.0]\n")},
       "ambient",
       "warn",
       "apart"},
  };
  for (const auto& c : cases) {
    INFO(c.what);
    const ProcessResult r = doctor(c.args);
    INFO(r.out << r.err);
    CHECK(r.exit_code == (c.status == "fail" ? 4 : 0));
    const auto line = check(r, c.line);
    CHECK(line["status"] == c.status);
    CHECK_THAT(line["detail"].get<std::string>(), Catch::Contains(c.detail));
    CHECK_FALSE(line["fix"].get<std::string>().empty());
  }
}

TEST_CASE("doctor's fixes fit the fault: no relay swap for a frozen sensor, the timeout for a slow or silent supply",
          "[doctor][cli][fault]") {
  TempDir dir;
  // Issue 24: a frozen sensor (0 µT for both polarities) was called reversed and the operator told to swap the
  // polarity relays; a slow supply passed silently; a silent supply behind a TCP gateway was told to check "at
  // 115200 baud", and no fix named [bus] response_timeout_s.
  const ProcessResult frozen = doctor({"--sim-config", dir.write("frozen.toml", "[rm3100]\nfault = \"frozen\"\n")});
  INFO(frozen.out);
  for (const std::string axis : {"x", "y", "z"}) {
    const auto line = check(frozen, "polarity " + axis);
    CHECK_THAT(line["detail"].get<std::string>(), Catch::Contains("no response"));
    CHECK_THAT(line["fix"].get<std::string>(), !Catch::Contains("Swap") && Catch::Contains("frozen"));
  }
  const ProcessResult slow = doctor({"--fault", "kind=late_reply,target=y,delay_s=0.24,count=0"});
  INFO(slow.out);
  CHECK(slow.exit_code == 0);  // a warning: it works, barely
  const auto y = check(slow, "supply y");
  CHECK(y["status"] == "warn");
  CHECK_THAT(y["detail"].get<std::string>(), Catch::Contains("of the 0.25 s response timeout"));
  CHECK_THAT(y["fix"].get<std::string>(), Catch::Contains("raise [bus] response_timeout_s in") &&
                                              Catch::Contains(cage_file) &&
                                              Catch::Contains("twice the slowest reply"));
  CHECK(check(slow, "supply x")["status"] == "pass");  // the others answer at once
  const ProcessResult silent = doctor({"--fault", "kind=no_reply,target=y,count=0"});
  const std::string fix = check(silent, "supply y")["fix"];
  INFO(fix);
  CHECK_THAT(fix, Catch::Contains("gateway at 127.0.0.1:") && Catch::Contains("unit 2") &&
                      Catch::Contains("[bus] response_timeout_s (now 0.25 s)"));
  CHECK_THAT(fix, !Catch::Contains("115200"));  // the harness's baud means nothing to a TCP gateway
}

TEST_CASE("doctor refuses bad input with exit 2", "[doctor][cli]") {
  CHECK(hh::test::run_harness({"doctor", "--sim", "--cage", "/nonexistent/cage.toml"}).exit_code == 2);
  CHECK(hh::test::run_harness({"doctor", "--fault", "kind=no_reply,target=y"}).exit_code == 2);  // needs --sim
  CHECK(hh::test::run_harness({"doctor", "--sim", "--fault", "kind=nonsense"}).exit_code == 2);
}

TEST_CASE("doctor --sim tries each auxiliary channel at a small level and says what the sensor sees",
          "[doctor][cli][auxiliary]") {
  const std::string torquers = std::string(HARNESS_SOURCE_DIR) + "/cage/examples/disturbance.toml";
  const std::string satellite = std::string(HARNESS_SOURCE_DIR) + "/scenarios/disturbance-sim.toml";
  const ProcessResult r =
      hh::test::run_harness({"doctor", "--sim", "--cage", torquers, "--sim-config", satellite, "--json"});
  INFO(r.out << r.err);
  CHECK(r.exit_code == 0);
  for (const std::string channel : {"mtq_x", "mtq_y", "mtq_z"}) {
    // Listed twice: the supply's identity, then the energised try.
    const auto j = nlohmann::json::parse(r.out);
    std::vector<nlohmann::json> found;
    for (const auto& c : j["checks"])
      if (c["name"] == "auxiliary " + channel) found.push_back(c);
    REQUIRE(found.size() == 2);
    CHECK(found[0]["status"] == "pass");
    CHECK_THAT(found[0]["detail"].get<std::string>(), Catch::Contains("Riden RD6006"));
    CHECK(found[1]["status"] == "pass");
    // A tenth of 0.1 A: 0.01 A, 0.02 A·m² of moment, some µT at the sensor 8-14 cm away.
    const std::string detail = found[1]["detail"].get<std::string>();
    CHECK_THAT(detail, Catch::Contains("+0.010 A set, +0.010 A read back; the sensor sees"));
    std::smatch m;
    REQUIRE(std::regex_search(detail, m, std::regex("sees ([0-9.]+) µT")));
    CHECK(std::stod(m[1]) > 0.3);
  }
  // Without the satellite's sources the channels drive nothing the sensor sees: a warning naming the fix.
  const ProcessResult bare = hh::test::run_harness({"doctor", "--sim", "--cage", torquers, "--json"});
  INFO(bare.out << bare.err);
  CHECK(bare.exit_code == 0);  // warnings allowed
  const auto j = nlohmann::json::parse(bare.out);
  int warned = 0;
  for (const auto& c : j["checks"])
    if (c["name"] == "auxiliary mtq_y" && c["status"] == "warn") {
      ++warned;
      CHECK_THAT(c["detail"].get<std::string>(), Catch::Contains(": not seen"));
      CHECK_THAT(c["fix"].get<std::string>(), Catch::Contains("its supply is connected to the load"));
    }
  CHECK(warned == 1);
}
