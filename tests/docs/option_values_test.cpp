// SPDX-License-Identifier: MIT
// An option given an empty value is refused, for every option of every subcommand: CLI11 turned "" into 0 for
// a number and kept it for a string, so `--lat ''` was the equator, `--inclination-deg ''` an equatorial orbit
// and `--live ''` a run without its live view, all with exit 0 (issue 24). The options are taken from each
// subcommand's --help, so one added later is covered too. And a value of 0 that stood for "the default" is
// refused as the value it is (`sensors read --cycle-count 0` read at 200).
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
    {"apply"},
    {"calibration", "export"},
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
};

// "  --lat FLOAT REQUIRED   ..." : the options whose name is followed by one space and a type name.
std::vector<std::string> value_options(const std::string& help) {
  std::vector<std::string> out;
  const std::regex line(R"(\n  (?:-[a-zA-Z],)?(--[a-z][a-z0-9-]*) [A-Z][A-Z0-9_:.]*(?=\s))");
  for (auto it = std::sregex_iterator(help.begin(), help.end(), line); it != std::sregex_iterator(); ++it)
    out.push_back((*it)[1]);
  return out;
}

}  // namespace

TEST_CASE("every option that takes a value refuses an empty one, naming the option", "[cli][options]") {
  int tried = 0;
  for (const auto& command : kLeafCommands) {
    auto help_args = command;
    help_args.push_back("--help");
    const auto help = hh::test::run_harness(help_args);
    REQUIRE(help.exit_code == 0);
    for (const auto& option : value_options(help.out)) {
      for (const std::string blank : {"", " "}) {
        auto args = command;
        args.push_back(option);
        args.push_back(blank);
        INFO("harness " << args.front() << " ... " << option << " '" << blank << "'");
        const auto r = hh::test::run_harness(args);
        CHECK(r.exit_code == 2);
        // Refused by name: this check, or the option's own (a number, a choice) that runs before it.
        CHECK_THAT(r.err, Catch::StartsWith(option + ": "));
        ++tried;
      }
    }
  }
  CHECK(tried > 80);  // the help texts were read: dozens of options
  // The issue's own cases, and a positional argument.
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"field", "--lat", "", "--lon", "-57.9"},
        {"orbit", "--altitude-km", "500", "--inclination-deg", "", "--epoch", "2026-12-01T00:00:00Z"},
        {"run", std::string(HARNESS_SOURCE_DIR) + "/scenarios/smoke.toml", "--sim", "--live", ""},
        {"calibrate", ""}}) {
    const auto r = hh::test::run_harness(args);
    INFO(args.front() << ": " << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains("an empty value"));
  }
}

TEST_CASE("a 0 that meant 'the default' is refused as a value", "[cli][options]") {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"sensors", "read", "--sim", "--sensor", "rm3100", "--cycle-count", "0"},
        {"sensors", "read", "--sim", "--sensor", "mmc5983", "--bandwidth", "0"},
        {"sensors", "read", "--sim", "--sensor", "rm3100", "--rate", "0"}}) {
    const auto r = hh::test::run_harness(args);
    INFO(args[5] << ": " << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains(args[5] + ": '0' must be"));
  }
  const auto ok = hh::test::run_harness(
      {"sensors", "read", "--sim", "--sensor", "rm3100", "--cycle-count", "100", "--samples", "2"});
  CHECK(ok.exit_code == 0);
}
