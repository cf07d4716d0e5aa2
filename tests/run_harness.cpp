// SPDX-License-Identifier: MIT
// run_harness(): the built binary's path is compiled in here, into the CLI test programs only, so that a unit
// test program neither waits for the harness to link nor relinks when it changes.
#include "run_process.hpp"

namespace hh::test {

ProcessResult run_harness(const std::vector<std::string>& args, const std::string& input) {
  std::vector<std::string> argv{HARNESS_BIN_PATH};
  argv.insert(argv.end(), args.begin(), args.end());
  return run_process(argv, input);
}

}  // namespace hh::test
