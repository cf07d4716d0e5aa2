// SPDX-License-Identifier: MIT
// The RTU inter-frame silence on a shared RS-485 line, measured where it matters: by the simulated bus, between
// the end of each reply and the first byte of the next request (to whichever supply).
#include <algorithm>
#include <fstream>
#include <iterator>
#include <regex>

#include <catch2/catch.hpp>

#include "cage/modbus_bus.hpp"
#include "common/errors.hpp"
#include "tests/cage/sim_fixture.hpp"

using namespace hh::cage;
using Catch::Matchers::Contains;

namespace {

// 30 status-sized reads round-robin over the three supplies on one RTU line; the gaps the line saw.
std::vector<double> gaps_with(std::optional<double> gap_s) {
  hh::VirtualClock clock;
  CageConfig config = test::example_config();
  config.bus.rtu_frame_gap_s = gap_s;
  sim::ServeOptions serve;
  serve.tcp = false;
  serve.rtu = true;
  sim::SimulatedCage sim(config, test::exact_parameters(), clock, serve);
  const CageConfig client = sim.client_config(config, /*rtu=*/true);
  ModbusBus bus(client.axes[0].endpoint, client.bus, clock);
  for (int i = 0; i < 30; ++i) (void)bus.read_registers(1 + i % 3, 3, 8, 11, "supply");
  return sim.rtu_request_gaps_s();
}

}  // namespace

TEST_CASE("the RTU inter-frame gap is 3.5 characters, 1.75 ms above 19200 Bd", "[cage][rtu][gap]") {
  CHECK(rtu_frame_gap_s(115200) == Approx(1.75e-3));
  CHECK(rtu_frame_gap_s(38400) == Approx(1.75e-3));
  CHECK(rtu_frame_gap_s(19200) == Approx(3.5 * 11 / 19200.0));  // 2.005 ms
  CHECK(rtu_frame_gap_s(9600) == Approx(4.0104e-3).epsilon(1e-3));
}

TEST_CASE("the simulated RTU line sees at least the gap between a reply and the next request", "[cage][rtu][gap]") {
  SECTION("default: 1.75 ms at 115200 Bd") {
    const auto gaps = gaps_with(std::nullopt);
    REQUIRE(gaps.size() >= 29);
    CHECK(*std::min_element(gaps.begin(), gaps.end()) >= 1.75e-3);
  }
  SECTION("configured: 5 ms") {
    const auto gaps = gaps_with(5e-3);
    REQUIRE(gaps.size() >= 29);
    CHECK(*std::min_element(gaps.begin(), gaps.end()) >= 5e-3);
  }
  SECTION("the measurement can see a short gap: with 0 the fastest request follows well within 1.75 ms") {
    const auto gaps = gaps_with(0.0);
    REQUIRE(gaps.size() >= 29);
    CHECK(*std::min_element(gaps.begin(), gaps.end()) < 1.75e-3);
  }
}

TEST_CASE("[bus] rtu_frame_gap_s is read and checked", "[cage][rtu][gap][config]") {
  const std::string base = [] {
    std::ifstream in(test::example_path("sim.toml"));
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  auto with_gap = [&](const std::string& value) {
    return std::regex_replace(base, std::regex("retry_backoff_s = 0.05"),
                              "retry_backoff_s = 0.05\nrtu_frame_gap_s = " + value);
  };
  CHECK_FALSE(test::config_from(base).bus.rtu_frame_gap_s);
  CHECK(*test::config_from(with_gap("0.003")).bus.rtu_frame_gap_s == Approx(0.003));
  CHECK_THROWS_WITH(test::config_from(with_gap("2")), Contains("test.toml:") && Contains("rtu_frame_gap_s"));
}
