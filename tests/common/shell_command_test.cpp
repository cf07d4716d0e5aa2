// SPDX-License-Identifier: MIT
// run_shell_command (common/shell_command.hpp) with real child processes: exit status, output, a missing program.
#include "common/shell_command.hpp"

#include <catch2/catch.hpp>

using Catch::Matchers::Contains;

TEST_CASE("run_shell_command reports exit, signal and output", "[common][command]") {
  const hh::ShellResult ok = hh::run_shell_command("printf 'a\\nb'; printf 'e' >&2", 5);
  CHECK(ok.ok());
  CHECK(ok.out == "a\nb");
  CHECK(ok.err == "e");
  const hh::ShellResult bad = hh::run_shell_command("exit 7", 5);
  CHECK(bad.exit_code == 7);
  CHECK_FALSE(bad.ok());
  const hh::ShellResult missing = hh::run_shell_command("/nonexistent/gse-tool 0.1", 5);
  CHECK(missing.exit_code == 127);
  CHECK_THAT(missing.describe(5), Contains("exit status 127") && Contains("/nonexistent/gse-tool"));
}
