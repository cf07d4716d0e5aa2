// SPDX-License-Identifier: MIT
// The cage configuration: both examples load; every wrong key, type and impossible value is refused with
// file:line and the key.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "cage/current_plan.hpp"
#include "cage/sim/default_cage.hpp"
#include "common/errors.hpp"
#include "common/file_text.hpp"
#include "tests/cage/sim_fixture.hpp"

using namespace hh::cage;
using Catch::Matchers::Contains;

namespace {

std::string example_text() { return hh::read_text_file(test::example_path("sim.toml")); }

// The example with one piece of text replaced (which must be there).
std::string edited(const std::string& from, const std::string& to) {
  const std::string text = example_text();
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.substr(0, at) + to + text.substr(at + from.size());
}

int line_of(const std::string& text, const std::string& what) {
  const auto at = text.find(what);
  REQUIRE(at != std::string::npos);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

std::string refusal(const std::string& text) {
  try {
    (void)test::config_from(text, "cage.toml");
  } catch (const hh::InputError& e) {
    return e.what();
  }
  FAIL("accepted: " << text);
  return {};
}

}  // namespace

TEST_CASE("the example configurations load", "[cage][config]") {
  const CageConfig sim = test::example_config();
  CHECK(sim.name == "sim-1m");
  CHECK(sim.axes[1].profile.name == "riden-rd6006");
  CHECK(sim.axes[1].polarity == PolarityMethod::relay);
  CHECK(sim.axes[2].relays->negative == std::array<int, 2>{10, 11});
  CHECK(sim.axes[0].endpoint.text() == "tcp:127.0.0.1:1502?unit=1");
  CHECK(sim.coil_matrix_uT_per_A(1, 2) == 0.41);
  CHECK(sim.ambient_uT() == Eigen::Vector3d(17.9, -2.5, -13.7));
  CHECK(sim.axes[0].max_current_A == 4.0);
  CHECK(sim.axes[0].decay_wait_s() == Approx(5 * 0.0074 / 3.3));
  CHECK(sim.limits.settle_retries == 1);
  CHECK(sim.bus.response_timeout_s == 0.25);

  const CageConfig lab = load_cage_config(test::example_path("lab-rtu.toml"));
  CHECK(lab.axes[0].endpoint.transport == ModbusEndpoint::Transport::rtu);
  CHECK(lab.axes[2].endpoint.baud == 9600);
  CHECK(lab.axes[2].profile.name == "hm310p");
  CHECK(lab.axes[2].min_query_interval_s == 0.05);
  CHECK(lab.axes[0].profile.current_step_A() == 0.01);  // RD6012: 10 mA steps
  CHECK(lab.coil_matrix_sigma_uT_per_A->maxCoeff() == 0.02);

  // The copy compiled into the binary is the same file.
  const CageConfig builtin = sim::default_cage_config();
  CHECK(builtin.coil_matrix_uT_per_A == sim.coil_matrix_uT_per_A);
  CHECK(builtin.file == "cage/examples/sim.toml");
}

TEST_CASE("unknown keys, wrong types and impossible values are refused with file:line and key", "[cage][config]") {
  const std::string text = example_text();
  auto at = [&](const std::string& what) { return fmt::format("cage.toml:{}: ", line_of(text, what)); };

  CHECK_THAT(refusal(edited("coil_inductance_H = 0.0070", "coil_inductance_H = 0.0070\ncolour = \"red\"")),
             Contains(at("coil_inductance_H = 0.0070").substr(0, 10)) && Contains("unknown key 'axes.y.colour'"));
  CHECK_THAT(
      refusal(edited("coil_resistance_ohm = 3.2", "coil_resistance_ohm = \"3.2\"")),
      Contains(at("coil_resistance_ohm = 3.2") + "key 'axes.y.coil_resistance_ohm': must be a number, not a string"));
  CHECK_THAT(refusal(edited("coil_resistance_ohm = 3.2", "coil_resistance_ohm = 0")),
             Contains("key 'axes.y.coil_resistance_ohm': must be > 0, got 0"));
  CHECK_THAT(refusal(edited("profile = \"riden-rd6006\"", "profile = \"riden-rd6066\"")),
             Contains(at("profile = \"riden-rd6006\"") +
                      "key 'axes.x.profile': 'riden-rd6066' is not one of: riden-rd6006"));
  CHECK_THAT(refusal(edited("max_current_A = 4.0", "max_current_A = 7.0")),
             Contains("max_current_A = 7 A for axis x exceeds the riden-rd6006 rating of 6 A"));
  CHECK_THAT(refusal(edited("max_voltage_V = 18.0", "max_voltage_V = 61")),
             Contains("max_voltage_V = 61 V for axis x exceeds the riden-rd6006 rating of 60 V"));
  CHECK_THAT(refusal(edited("settle_hold_s = 0.3", "settle_hold_s = 3.5")),
             Contains("key 'limits.settle_timeout_s': must be longer than settle_hold_s (3.5 s)"));
  CHECK_THAT(refusal(edited("settle_tolerance_A = 0.004", "settle_tolerance_A = 0.001")),
             Contains("settle_tolerance_A = 0.001 A is below 2 read-back steps of axis x (0.001 A)"));
  CHECK_THAT(refusal(edited("[0.28, 48.90, 0.41]", "[47.60, 0.35, -0.22]")),
             Contains("key 'coil.matrix_uT_per_A': is singular or nearly so"));
  CHECK_THAT(refusal(edited("[0.28, 48.90, 0.41],", "[0.28, 48.90, 0.41],\n  [0, 0, 1],")),
             Contains("key 'coil.matrix_uT_per_A': must be 3 rows"));
  CHECK_THAT(refusal(edited("relay_negative = [6, 7]", "relay_negative = [6, 1]")),
             Contains("key 'axes.y.relay_negative': relay 1 is already used by another axis"));
  CHECK_THAT(refusal(edited("relay_negative = [10, 11]", "relay_negative = [10, 16]")),
             Contains("relay 16 is not on board 'bridge' (relays 0..15)"));
  CHECK_THAT(refusal(edited("relay_negative = [2, 3]", "relay_negative = [1, 3]")),
             Contains("key 'axes.x.relay_negative': relay 1 is in both pairs"));
  CHECK_THAT(refusal(edited("relay_board = \"bridge\"\nrelay_positive = [0, 1]",
                            "relay_board = \"brige\"\nrelay_positive = [0, 1]")),
             Contains("key 'axes.x.relay_board': no [relay_boards.brige] table"));
  CHECK_THAT(refusal(edited("polarity = \"relay\"\nrelay_board = \"bridge\"\nrelay_positive = [0, 1]",
                            "polarity = \"bipolar\"\nrelay_board = \"bridge\"\nrelay_positive = [0, 1]")),
             Contains("key 'axes.x.polarity': 'bipolar' needs a supply that drives signed current"));
  CHECK_THAT(refusal(edited("?unit=2", "?unit=1")),
             Contains("key 'axes.y.connection': 'tcp:127.0.0.1:1502?unit=1' is already used by another axis"));
  CHECK_THAT(refusal(edited("?unit=2", "?slave=2")), Contains("unknown option 'slave' (known: unit)"));
  CHECK_THAT(refusal(edited("tcp:127.0.0.1:1502?unit=3", "serial:/dev/ttyUSB0")), Contains("must start with 'rtu:'"));
  CHECK_THAT(refusal(edited("ambient_uT = [17.9, -2.5, -13.7]", "")),
             Contains("give either ambient_uT = [x, y, z] (µT, cage frame) or ambient = \"model\""));
  CHECK_THAT(refusal(edited("max_slew_A_per_s = 4.0\n", "")),
             Contains("key 'limits.max_slew_A_per_s': is required but missing"));
  CHECK_THAT(refusal(edited("on_settle_timeout = \"retry\"", "on_settle_timeout = \"abort\"")),
             Contains("key 'limits.settle_retries': has no effect with on_settle_timeout = \"abort\""));
}

TEST_CASE("ambient = \"model\" parses, and is refused clearly until the Earth-field library lands",
          "[cage][config]") {
  const std::string text =
      edited("ambient_uT = [17.9, -2.5, -13.7]",
             "ambient = \"model\"\n[coil.ambient_model]\nlatitude_deg = -34.9067\nlongitude_deg = "
             "-57.9456\nheight_m = 20\ndate = \"2026-06-01\"\ncage_x_azimuth_deg = 12.5\ncage_z = \"up\"");
  const CageConfig c = test::config_from(text, "cage.toml");
  REQUIRE(c.ambient_model.has_value());
  CHECK(c.ambient_model->latitude_deg == -34.9067);
  CHECK(c.ambient_model->longitude_deg == -57.9456);
  CHECK(c.ambient_model->height_m == 20);
  CHECK(c.ambient_model->date == "2026-06-01");
  CHECK(c.ambient_model->model == "wmm2025");
  CHECK(c.ambient_model->cage_x_azimuth_deg == 12.5);
  CHECK(c.ambient_model->cage_z_up);
  const std::string where = fmt::format("cage.toml:{}: key 'coil.ambient'", line_of(text, "ambient = \"model\""));
  CHECK_THROWS_WITH(c.ambient_uT(), Contains(where) && Contains("needs the Earth-field model"));
  CHECK_THROWS_WITH(plan_field(c, Eigen::Vector3d(10, 0, 0)), Contains("needs the Earth-field model"));

  // Evaluated by a field source (the harness passes the Earth-field model): rotated into the cage frame.
  CageConfig resolved = c;
  resolve_model_ambient(resolved, [](const AmbientModelSpec& spec) {
    CHECK(spec.date == "2026-06-01");
    return Eigen::Vector3d(17.0, -3.0, -14.0);  // north, east, down
  });
  // Cage +X 12.5° east of north, +Z up: +Y points 12.5° east of west.
  const double a = 12.5 * std::acos(-1.0) / 180;
  const Eigen::Vector3d expected(17 * std::cos(a) - 3 * std::sin(a), 17 * std::sin(a) + 3 * std::cos(a), 14.0);
  CHECK((resolved.ambient_uT() - expected).norm() < 1e-12);
  CHECK_NOTHROW(plan_field(resolved, Eigen::Vector3d(10, 0, 0)));
  CageConfig failing = c;
  CHECK_THROWS_WITH(resolve_model_ambient(failing,
                                          [](const AmbientModelSpec&) -> Eigen::Vector3d {
                                            throw hh::InputError("time 2031.0 is after the model's validity");
                                          }),
                    Contains("key 'coil.ambient_model': time 2031.0 is after the model's validity"));
  CHECK_THAT(refusal(edited("ambient_uT = [17.9, -2.5, -13.7]",
                            "ambient = \"model\"\n[coil.ambient_model]\nlatitude_deg = "
                            "-95\nlongitude_deg = 0\nheight_m = 0\ndate = \"2026-06-01\"")),
             Contains("key 'coil.ambient_model.latitude_deg': must be in [-90, 90], got -95"));
  CHECK_THAT(refusal(edited("ambient_uT = [17.9, -2.5, -13.7]",
                            "ambient = \"model\"\n[coil.ambient_model]\nlatitude_deg = "
                            "0\nlongitude_deg = 0\nheight_m = 0\ndate = \"June\"")),
             Contains("key 'coil.ambient_model.date': must be an ISO date YYYY-MM-DD"));
}

// The example with axis z driven by a bipolar `generic` supply (registers written in the file).
std::string generic_z_text() {
  const std::string text = example_text();
  const auto begin = text.find("[axes.z]");
  const auto end = text.find("[relay_boards.bridge]");
  return text.substr(0, begin) + R"([axes.z]
connection = "tcp:127.0.0.1:1502?unit=3"
profile = "generic"
polarity = "bipolar"
coil_resistance_ohm = 3.1
coil_inductance_H = 0.0066

[axes.z.generic]
model_name = "Lab bipolar amplifier"
id_register = 0
id_min = 4242
voltage_set_register = 100
current_set_register = 101
output_register = 102
voltage_out_register = 300
current_out_register = 301
protection_register = 302
protection_encoding = "bits"
voltage_scale = 100
current_scale = 1000
measurement_function = 4
write_function = 6
signed_current = true
max_voltage_V = 20
max_current_A = 5

)" + text.substr(end);
}

TEST_CASE("NED to the cage frame", "[cage][config]") {
  AmbientModelSpec spec;  // X north, Z down: the cage frame is NED itself
  const Eigen::Vector3d ned(17.9, -2.5, -13.7);
  CHECK((cage_from_ned(spec, ned) - ned).norm() < 1e-12);
  spec.cage_x_azimuth_deg = 90;  // X east, Y south, Z down
  CHECK((cage_from_ned(spec, ned) - Eigen::Vector3d(-2.5, -17.9, -13.7)).norm() < 1e-12);
  spec.cage_x_azimuth_deg = 0;
  spec.cage_z_up = true;  // X north, Y west, Z up
  CHECK((cage_from_ned(spec, ned) - Eigen::Vector3d(17.9, 2.5, 13.7)).norm() < 1e-12);
}

TEST_CASE("a generic profile is read from the file, status reads are grouped by function", "[cage][config]") {
  const CageConfig c = test::config_from(generic_z_text(), "g.toml");
  const SupplyProfile& p = c.axes[2].profile;
  CHECK(p.name == "generic");
  CHECK(p.model_name == "Lab bipolar amplifier");
  CHECK(p.signed_current);
  CHECK_FALSE(p.write_multiple);
  CHECK(p.id_min == 4242);
  CHECK(p.id_max == 4242);
  CHECK(c.axes[2].polarity == PolarityMethod::bipolar);
  const auto blocks = p.status_blocks();
  REQUIRE(blocks.size() == 2);
  CHECK((blocks[0].function == 3 && blocks[0].start == 100 && blocks[0].count == 3));
  CHECK((blocks[1].function == 4 && blocks[1].start == 300 && blocks[1].count == 3));
  // The built-in maps: one FC 0x03 block each (Riden 8..18, Hanmatek 0x01..0x31).
  CHECK(builtin_profile("riden-rd6006")->status_blocks().size() == 1);
  CHECK(builtin_profile("riden-rd6006")->status_blocks()[0].start == 8);
  CHECK(builtin_profile("riden-rd6006")->status_blocks()[0].count == 11);
  CHECK(builtin_profile("hm310p")->status_blocks()[0].start == 1);
  CHECK(builtin_profile("hm310p")->status_blocks()[0].count == 0x31);

  CHECK_THAT(
      refusal(std::regex_replace(generic_z_text(), std::regex("current_scale = 1000"), "current_scale = 10000")),
      Contains("key 'axes.z.generic.max_current_A': does not fit a 16-bit register at this current_scale"));
  CHECK_THAT(refusal(std::regex_replace(generic_z_text(), std::regex("write_function = 6"), "write_function = 5")),
             Contains("key 'axes.z.generic.write_function': must be 6 (write single register) or 16"));
  CHECK_THAT(refusal(std::regex_replace(generic_z_text(), std::regex("model_name"), "modle_name")),
             Contains("unknown key 'axes.z.generic.modle_name'"));
}

TEST_CASE("endpoints: both transports, canonical text, and refusals", "[cage][config]") {
  const ModbusEndpoint rtu = parse_endpoint("rtu:/dev/ttyUSB0?baud=9600&parity=even&stop_bits=2&slave=7");
  CHECK(rtu.transport == ModbusEndpoint::Transport::rtu);
  CHECK(rtu.device == "/dev/ttyUSB0");
  CHECK(rtu.baud == 9600);
  CHECK(rtu.parity == 'E');
  CHECK(rtu.stop_bits == 2);
  CHECK(rtu.unit == 7);
  CHECK(rtu.text() == "rtu:/dev/ttyUSB0?baud=9600&parity=E&data_bits=8&stop_bits=2&slave=7");
  CHECK(parse_endpoint(rtu.text()).text() == rtu.text());
  CHECK(rtu.bus_key() == rtu.with_unit(3).bus_key());
  const ModbusEndpoint tcp = parse_endpoint("tcp:gateway.lab:502?unit=10");
  CHECK(tcp.host == "gateway.lab");
  CHECK(tcp.port == "502");
  CHECK(tcp.bus_key() == "tcp:gateway.lab:502");
  CHECK_THROWS_WITH(parse_endpoint("tcp:127.0.0.1:1502"), Contains("give the unit: ?unit=N"));
  CHECK_THROWS_WITH(parse_endpoint("rtu:/dev/ttyUSB0?slave=248"), Contains("'slave=248': must be in [1, 247]"));
  CHECK_THROWS_WITH(parse_endpoint("tcp:127.0.0.1:99999?unit=1"), Contains("'port=99999': must be in [1, 65535]"));
  CHECK_THROWS_WITH(parse_endpoint("rtu:/dev/ttyUSB0?parity=X&slave=1"), Contains("must be N, E or O"));
}
