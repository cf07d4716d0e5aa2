// SPDX-License-Identifier: MIT
#pragma once
// A private directory whose `log` file the tests' shell commands append to (what ran, in order), removed with
// everything in it when the test ends.
#include <cstdlib>
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>

#include "common/file_text.hpp"

namespace hh::cage::test {

struct ScratchLog {
  std::filesystem::path dir;
  ScratchLog() {
    char pattern[] = "/tmp/hh-cage-test-XXXXXX";
    REQUIRE(mkdtemp(pattern) != nullptr);
    dir = pattern;
  }
  ScratchLog(const ScratchLog&) = delete;
  ScratchLog& operator=(const ScratchLog&) = delete;
  ~ScratchLog() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  [[nodiscard]] std::string log() const { return (dir / "log").string(); }
  [[nodiscard]] std::string logged() const {
    return std::filesystem::exists(log()) ? hh::read_text_file(log()) : std::string();
  }
};

}  // namespace hh::cage::test
