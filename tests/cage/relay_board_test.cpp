// SPDX-License-Identifier: MIT
// PolarityRelays on a board in memory: break before make, read back after every move, and a stuck relay refused.
#include "cage/relay_board.hpp"

#include <map>
#include <set>

#include <catch2/catch.hpp>

#include "common/errors.hpp"

using namespace hh::cage;
using Catch::Matchers::Contains;

namespace {

// Relays in memory; a relay in `stuck` ignores every command (a welded contact).
class FakeBoard final : public RelayBoard {
 public:
  [[nodiscard]] const std::string& label() const override { return label_; }
  [[nodiscard]] std::vector<bool> read(int first, int count) override {
    std::vector<bool> out;
    for (int r = first; r < first + count; ++r) out.push_back(closed[r]);
    ++reads;
    return out;
  }
  void set(int relay, bool on) override {
    log.push_back({relay, on, reads});
    if (!stuck.count(relay)) closed[relay] = on;
  }
  struct Command {
    int relay;
    bool closed;
    int reads_before;  // reads of the board before this command
  };
  std::map<int, bool> closed;
  std::set<int> stuck;
  std::vector<Command> log;
  int reads = 0;

 private:
  std::string label_ = "relay board fake";
};

RelayPairs pairs() { return RelayPairs{"fake", {4, 5}, {6, 7}}; }

}  // namespace

TEST_CASE("a pair closes only after all four relays read back open", "[cage][relays]") {
  FakeBoard board;
  board.closed = {{4, true}, {5, true}};  // positive now
  PolarityRelays relays(board, pairs(), "x");
  CHECK(relays.read() == PolarityState::positive);
  board.log.clear();
  relays.close_pair(-1);
  CHECK(relays.read() == PolarityState::negative);
  // Four opens, then (after a read-back) the two closes of the negative pair.
  REQUIRE(board.log.size() == 6);
  for (int i = 0; i < 4; ++i) CHECK_FALSE(board.log[static_cast<std::size_t>(i)].closed);
  CHECK(board.log[4].relay == 6);
  CHECK(board.log[5].relay == 7);
  CHECK(board.log[4].closed);
  CHECK(board.log[4].reads_before > board.log[3].reads_before);
}

TEST_CASE("a stuck relay is refused before the other pair closes", "[cage][relays]") {
  FakeBoard board;
  board.closed = {{4, true}, {5, true}};
  board.stuck = {5};
  PolarityRelays relays(board, pairs(), "x");
  CHECK_THROWS_WITH(relays.close_pair(-1),
                    Contains("relay board fake: axis x relays read back partial after opening all four"));
  CHECK_FALSE(board.closed[6]);  // the short through both pairs never happened
  CHECK_FALSE(board.closed[7]);
  board.stuck = {6};
  board.closed = {};
  CHECK_THROWS_AS(relays.close_pair(-1), hh::HardwareError);
  board.closed = {{4, true}, {5, true}, {6, true}, {7, true}};
  CHECK(relays.read() == PolarityState::shorted);
}
