// SPDX-License-Identifier: MIT
// A resumed session checks that it runs on the hardware the run began with, and says what differs.
#include <csignal>
#include <string>

#include <catch2/catch.hpp>

#include "common/stop_signal.hpp"
#include "run_process.hpp"
#include "runner/campaign_runner.hpp"
#include "store/run_store.hpp"

using namespace hh;
using Catch::Matchers::Contains;
using hh::test::TempDir;

namespace {
int identity_warnings(const store::RunStore& s, std::string* text = nullptr) {
  int n = 0;
  for (const auto& e : s.events())
    if (e.message.find("runs on other hardware") != std::string::npos) {
      ++n;
      if (text) *text += e.message + "\n";
    }
  return n;
}
}  // namespace

TEST_CASE("a resumed session on a swapped supply or bridge records what differs, and keeps the first identity",
          "[runner][resume]") {
  stop_signal::reset();
  TempDir dir;
  runner::RunRequest r;
  r.scenario_file = dir.write("s.toml", R"(
[campaign]
name = "t"
sample_rate_Hz = 10
[campaign.defaults]
settle_s = 0.2
dwell_s = 0.2
[campaign.sensors.rm3100]
[campaign.sensors.mmc5983]
[[step]]
kind = "sphere_sweep"
directions = 12
magnitude_uT = 40
)");
  r.sim = true;
  r.out_dir = dir.path() + "/run";
  r.progress = false;
  r.observer.after_setpoint = [](int committed, runner::Rig&) {
    if (committed == 3 || committed == 6) stop_signal::request(SIGINT);
  };
  REQUIRE(runner::run_campaign(r).status() == store::RunStatus::interrupted);
  stop_signal::reset();
  std::string supplies, rm3100;
  {
    const store::RunStore s = store::RunStore::open(*r.out_dir);
    CHECK(identity_warnings(s) == 0);
    supplies = s.meta(store::meta_key::supplies).value();
    rm3100 = s.meta(store::meta_key::sensor_description("rm3100")).value();
    // The bus the sensors are on is recorded as it describes itself, the text the description ends with.
    const std::string bridge = s.meta(store::meta_key::sensor_bridge("rm3100")).value();
    CHECK_THAT(bridge, Contains("MCP2221A SN"));
    CHECK(rm3100.ends_with(" on " + bridge));
    CHECK(s.meta(store::meta_key::sensor_bridge("mmc5983")) == bridge);
  }
  runner::RunRequest resume;
  resume.resume = *r.out_dir;
  resume.progress = false;
  resume.observer.after_setpoint = r.observer.after_setpoint;
  SECTION("the same hardware: nothing to say") {
    REQUIRE(runner::run_campaign(resume).status() == store::RunStatus::interrupted);
    CHECK(identity_warnings(store::RunStore::open(*r.out_dir)) == 0);
  }
  SECTION("the first session ran on another z supply and another bridge") {
    {
      store::RunStore s = store::RunStore::open(*r.out_dir);
      std::string other = supplies;
      other.replace(other.rfind("serial 00123456"), 15, "serial 00999999");
      s.set_meta(store::meta_key::supplies, other);
      s.set_meta(store::meta_key::sensor_description("rm3100"),
                 "RM3100 at 0x20 on MCP2221A SN 0000000042 (/dev/hidraw3)");
      s.set_meta(store::meta_key::sensor_bridge("rm3100"), "MCP2221A SN 0000000042 (/dev/hidraw3)");
    }
    REQUIRE(runner::run_campaign(resume).status() == store::RunStatus::interrupted);
    const store::RunStore s = store::RunStore::open(*r.out_dir);
    std::string text;
    CHECK(identity_warnings(s, &text) == 3);
    INFO(text);
    CHECK_THAT(text, Contains("session 2 runs on other hardware than the run began with: supplies is"));
    CHECK_THAT(text, Contains("serial 00999999"));
    CHECK_THAT(text, Contains("sensor.rm3100.description is " + rm3100 +
                              " (recorded: RM3100 at 0x20 on MCP2221A SN 0000000042 (/dev/hidraw3))"));
    // The record keeps what the run began with.
    CHECK_THAT(text, Contains("sensor.rm3100.bridge is "));
    CHECK(s.meta(store::meta_key::sensor_description("rm3100")) ==
          "RM3100 at 0x20 on MCP2221A SN 0000000042 (/dev/hidraw3)");
    CHECK(s.meta(store::meta_key::sensor_bridge("rm3100")) == "MCP2221A SN 0000000042 (/dev/hidraw3)");
  }
  stop_signal::reset();
}
