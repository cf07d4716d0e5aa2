// SPDX-License-Identifier: MIT
// The command line's own documentation: every subcommand's --help ends with examples and lists its exit codes,
// writes µT (not uT) in its text, and `harness SUBCOMMAND --version` answers as `harness --version` does.
#include <regex>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "run_process.hpp"

namespace {

const std::vector<std::vector<std::string>> kLeafCommands = {
    {"run"},
    {"report"},
    {"export"},
    {"calibrate"},
    {"field"},
    {"orbit"},
    {"sensors", "list"},
    {"sensors", "read"},
    {"sensors", "selftest"},
    {"cage", "status"},
    {"cage", "set"},
    {"cage", "off"},
    {"doctor"},
    {"characterize"},
    {"sim"},
    {"plan"},
    {"compare"},
    {"runs"},
};

hh::test::ProcessResult harness(const std::vector<std::string>& args) { return hh::test::run_harness(args); }

std::string name(const std::vector<std::string>& command) {
  std::string s;
  for (const auto& part : command) s += (s.empty() ? "" : " ") + part;
  return s;
}

}  // namespace

TEST_CASE("every subcommand's --help lists its exit codes and ends with examples", "[cli][docs]") {
  for (const auto& command : kLeafCommands) {
    INFO("harness " << name(command) << " --help");
    auto args = command;
    args.push_back("--help");
    const auto r = harness(args);
    CHECK(r.exit_code == 0);
    const auto codes = r.out.find("Exit codes: ");
    const auto examples = r.out.find("Example");
    CHECK(codes != std::string::npos);
    REQUIRE(examples != std::string::npos);
    CHECK(examples > codes);
    // The examples are the last thing printed, each a harness command line.
    const std::string tail = r.out.substr(examples);
    CHECK(std::regex_search(tail, std::regex("\n  harness " + command.front() + " ")));
    CHECK(tail.find("Options:") == std::string::npos);
  }
}

TEST_CASE("help texts write µT, never uT", "[cli][docs]") {
  std::vector<std::vector<std::string>> all = kLeafCommands;
  all.push_back({});
  all.push_back({"sensors"});
  all.push_back({"cage"});
  const std::regex bare_uT("[0-9 (]uT\\b");  // a unit, not a key such as magnitude_rms_uT
  for (auto args : all) {
    INFO("harness " << name(args) << " --help");
    args.push_back("--help");
    const auto r = harness(args);
    CHECK_FALSE(std::regex_search(r.out, bare_uT));
  }
}

TEST_CASE("harness SUBCOMMAND --version answers as harness --version", "[cli][docs]") {
  const auto top = harness({"--version"});
  REQUIRE(top.exit_code == 0);
  REQUIRE_FALSE(top.out.empty());
  CHECK(top.out.back() == '\n');
  for (auto args : kLeafCommands) {
    INFO("harness " << name(args) << " --version");
    args.push_back("--version");
    const auto r = harness(args);
    CHECK(r.exit_code == 0);
    CHECK(r.out == top.out);
  }
}
