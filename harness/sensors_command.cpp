// SPDX-License-Identifier: MIT
// `harness sensors list|read|selftest`: the magnetometers through an MCP2221A, Linux i2c-dev, or the
// simulated bridge (--sim), with the same drivers in every case.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <nlohmann/json.hpp>

#include "common/diagnostic_output.hpp"
#include "common/errors.hpp"
#include "common/stop_signal.hpp"
#include "harness/command_registry.hpp"
#include "harness/exit_codes.hpp"
#include "harness/option_checks.hpp"
#include "runner/campaign_sim_config.hpp"
#include "runner/rig.hpp"
#include "sensors/hidapi_device.hpp"
#include "sensors/i2c_dev_bus.hpp"
#include "sensors/mmc5983_registers.hpp"
#include "sensors/rm3100_registers.hpp"
#include "sensors/sample_reader.hpp"

namespace hh::cli {
namespace {

namespace s = hh::sensors;

struct TransportOptions {
  std::string sensor;
  std::string bridge;
  std::string i2c_dev;
  std::string address;
  int i2c_speed_khz = 400;
  bool sim = false;
  std::string sim_config;
  std::string sim_profile;
  std::string sim_truth;
  bool realtime = false;
};

struct ReadOptions {
  TransportOptions transport;
  int samples = 100;
  double rate_hz = 0;
  int cycle_count = 0;
  int bandwidth_hz = 0;
  bool set_reset = false;
  std::string csv;
};

s::SensorKind sensor_kind(const std::string& name) {
  const auto kind = parse_sensor_kind(name);
  if (!kind) throw InputError(fmt::format("--sensor '{}': choose rm3100 or mmc5983", name));
  return *kind;
}

std::optional<std::uint8_t> parse_address(const std::string& text) {
  if (text.empty()) return std::nullopt;
  std::size_t used = 0;
  long value = -1;
  try {
    value = std::stol(text, &used, 0);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || value < 0x08 || value > 0x77)
    throw InputError(fmt::format("--address '{}': give a 7-bit I2C address such as 0x20", text));
  return static_cast<std::uint8_t>(value);
}

// The driver settings the options ask for (the chip's defaults where they say nothing).
s::SensorSettings sensor_settings(s::SensorKind kind, const ReadOptions& o) {
  const auto address = parse_address(o.transport.address);
  if (kind == s::SensorKind::rm3100) {
    s::Rm3100Settings settings;
    if (address) settings.address = *address;
    if (o.cycle_count) {
      const auto cc = static_cast<std::uint16_t>(o.cycle_count);  // checked in [1, 65535] at parsing
      settings.cycle_count = {cc, cc, cc};
    }
    return settings;
  }
  s::Mmc5983Settings settings;
  if (address) settings.address = *address;
  if (o.bandwidth_hz) settings.bandwidth_hz = o.bandwidth_hz;
  settings.set_reset = o.set_reset;
  return settings;
}

// The one sensor on its bus, its chip left as found: `read` initialises it once the rate is checked,
// `selftest` tests it as it is.
std::unique_ptr<runner::Rig> make_rig(s::SensorKind kind, const ReadOptions& o) {
  const TransportOptions& t = o.transport;
  runner::RigSpec spec;
  spec.bus = runner::bus_from_options(t.i2c_dev, t.bridge, t.i2c_speed_khz);
  spec.sensors.push_back(sensor_settings(kind, o));
  spec.initialise_sensors = false;
  spec.requested_by = "--sensor " + t.sensor;
  if (!t.sim) return runner::Rig::lab(spec, {});
  runner::SimOptions sim;
  sim.config = !t.sim_profile.empty()
                   ? runner::load_bench_sim_profile(t.sim_profile)
                   : runner::load_bench_sim_config(
                         t.sim_config.empty() ? std::nullopt : std::optional<std::filesystem::path>(t.sim_config));
  sim.seed = std::nullopt;  // the chips keep the seeds of the simulation config
  sim.realtime = t.realtime;
  sim.refuse_absent_sensors = false;  // a chip missing from the bus is a NACK, as on the bench
  return runner::Rig::simulated(spec, sim, {});
}

void write_truth(const runner::Rig& rig, const TransportOptions& o) {
  if (o.sim_truth.empty()) return;
  nlohmann::json truth = nlohmann::json::array();
  for (const auto& t : rig.simulated_sensor_truth()) truth.push_back(t);
  std::ofstream out(o.sim_truth);
  out << truth.dump(2) << '\n';
  if (!out) throw InputError(fmt::format("{}: cannot write the simulation truth", o.sim_truth));
}

std::string transport_line(const TransportOptions& o) {
  if (o.sim)
    return !o.sim_profile.empty() ? "simulated bench (profile " + o.sim_profile + ")"
           : o.sim_config.empty() ? "simulated bench (default simulation)"
                                  : "simulated bench (" + o.sim_config + ")";
  if (!o.i2c_dev.empty()) return o.i2c_dev;
  return "MCP2221A";
}

std::string row(const s::Sample& sample, double t_s) {
  return fmt::format("{:.6f},{:.4f},{:.4f},{:.4f},{},{},{}", t_s, sample.field_uT.x(), sample.field_uT.y(),
                     sample.field_uT.z(), sample.raw_counts[0], sample.raw_counts[1], sample.raw_counts[2]);
}

int run_read(const ReadOptions& o) {
  stop_signal::install();
  const s::SensorKind kind = sensor_kind(o.transport.sensor);
  if (kind == s::SensorKind::rm3100 && (o.bandwidth_hz || o.set_reset))
    throw InputError("--bandwidth and --set-reset are MMC5983MA settings (--sensor mmc5983)");
  if (kind == s::SensorKind::mmc5983 && o.cycle_count)
    throw InputError("--cycle-count is an RM3100 setting (--sensor rm3100)");
  if (o.samples < 1) throw InputError(fmt::format("--samples {}: must be at least 1", o.samples));
  if (o.rate_hz < 0 || !std::isfinite(o.rate_hz)) throw InputError(fmt::format("--rate {}: must be > 0", o.rate_hz));
  // 0 is "as fast as the chip"; below 1 mHz the timestamps run to hundreds of digits (1e-300).
  if (o.rate_hz > 0 && o.rate_hz < 1e-3) throw InputError(fmt::format("--rate {:g}: at least 0.001 Hz", o.rate_hz));
  if (!o.transport.sim_truth.empty() && !o.transport.sim) throw InputError("--sim-truth needs --sim");

  const auto rig = make_rig(kind, o);
  s::Magnetometer& driver = *rig->sensors().at(std::string(to_string(kind)));
  if (o.rate_hz > driver.max_rate_hz())
    throw InputError(fmt::format("--rate {:g} Hz exceeds the {}'s maximum of {:.1f} Hz at {}", o.rate_hz,
                                 s::chip_name(kind), driver.max_rate_hz(), s::describe(driver.settings())));
  rig->initialise_sensors();
  write_truth(*rig, o.transport);

  std::ofstream file;
  if (!o.csv.empty()) {
    file.open(o.csv);
    if (!file) throw InputError(fmt::format("--csv {}: cannot write", o.csv));
  }
  std::ostream& out = o.csv.empty() ? std::cout : file;
  fmt::print(out, "# harness sensors read: {}\n", driver.description());
  fmt::print(out, "# settings: {}; {}\n", s::describe(driver.settings()), s::conversion_text(driver.settings()));
  fmt::print(out, "# source: {}; t_s in s from the start of the read; x,y,z in µT in the sensor frame\n",
             transport_line(o.transport));
  fmt::print(out, "t_s,x,y,z,raw_x,raw_y,raw_z\n");

  const s::SampleReadSummary summary =
      s::read_samples(driver, rig->clock(), {o.samples, o.rate_hz},
                      [&](const s::Sample& sample, double t_s, const std::string& flag) {
                        if (!flag.empty()) out << "# " << flag << ": ";
                        out << row(sample, t_s) << '\n';
                        out.flush();
                      });
  out.flush();

  std::ostream& info = o.csv.empty() ? std::cerr : std::cout;
  const double span = summary.span_s, rate = summary.achieved_rate_hz();
  fmt::print(info, "{}: {} samples in {:.3f} s{}; chip maximum {:.1f} Hz at {}\n", to_string(kind), o.samples, span,
             rate > 0 ? fmt::format(" ({:.1f} Hz)", rate) : "", driver.max_rate_hz(), s::describe(driver.settings()));
  if (summary.good > 0) {
    const Eigen::Vector3d& mean = summary.mean_uT;
    const Eigen::Vector3d sigma_nT = 1e3 * summary.sigma_uT;
    fmt::print(info,
               "mean {:.4f} {:.4f} {:.4f} µT (|B| {:.4f} µT); std {:.1f} {:.1f} {:.1f} nT over {} good samples\n",
               mean.x(), mean.y(), mean.z(), mean.norm(), sigma_nT.x(), sigma_nT.y(), sigma_nT.z(), summary.good);
  }
  if (!o.csv.empty()) fmt::print(info, "wrote {}\n", o.csv);
  if (o.rate_hz > 0 && rate > 0 && rate < 0.98 * o.rate_hz)
    diag::print(stderr, "harness: warning: asked for {:g} Hz, the bus sustained {:.1f} Hz\n", o.rate_hz, rate);
  if (summary.flagged() > 0)
    throw HardwareError(fmt::format(
        "{} of {} samples flagged ({} saturated: an axis beyond ±{:g} µT; {} frozen: output repeating bit for bit) "
        "and written as '#' comment lines, not data",
        summary.flagged(), o.samples, summary.saturated,
        kind == s::SensorKind::rm3100 ? s::rm3100::full_scale_uT : s::mmc5983::full_scale_uT, summary.frozen));
  return exit_code::ok;
}

int run_selftest(const ReadOptions& o) {
  const s::SensorKind kind = sensor_kind(o.transport.sensor);
  const auto rig = make_rig(kind, o);
  s::Magnetometer& driver = *rig->sensors().at(std::string(to_string(kind)));
  fmt::print("{}\n", driver.description());
  const s::SelfTestResult result = driver.self_test();
  for (const auto& line : result.lines) fmt::print("  {}\n", line);
  if (!result.passed) throw HardwareError(fmt::format("{} self-test FAILED", s::chip_name(kind)));
  fmt::print("{} self-test passed\n", s::chip_name(kind));
  return exit_code::ok;
}

int run_list() {
  const auto bridges = s::list_mcp2221_bridges();
  fmt::print("MCP2221A bridges (USB {:04x}:{:04x}):\n", s::mcp2221_vendor_id, s::mcp2221_product_id);
  if (bridges.empty()) fmt::print("  (none attached)\n");
  for (const auto& b : bridges)
    fmt::print("  serial {}  path {}{}\n", b.serial_number.empty() ? "(none)" : b.serial_number, b.path,
               b.product.empty() ? "" : "  (" + b.product + ")");
  const auto buses = s::list_i2c_dev_buses();
  fmt::print("i2c-dev buses:\n");
  if (buses.empty()) fmt::print("  (none: load the i2c-dev module if the board has I2C)\n");
  for (const auto& b : buses) fmt::print("  {}{}\n", b.path, b.name.empty() ? "" : "  " + b.name);
  return exit_code::ok;
}

void add_transport_options(CLI::App* cmd, TransportOptions& o) {
  cmd->add_option("--sensor", o.sensor, "Which magnetometer: rm3100 or mmc5983")->required();
  auto* bridge = cmd->add_option(
      "--bridge", o.bridge, "MCP2221A to use, by USB serial number or HID path (needed when several are attached)");
  auto* i2c_dev =
      cmd->add_option("--i2c-dev", o.i2c_dev, "Use Linux i2c-dev instead of an MCP2221A, e.g. /dev/i2c-1");
  cmd->add_option("--address", o.address, "7-bit I2C address (default 0x20 for the RM3100, 0x30 for the MMC5983MA)");
  cmd->add_option("--i2c-speed-khz", o.i2c_speed_khz, "MCP2221A I2C clock, 100 or 400 kHz (default 400)");
  auto* sim = cmd->add_flag("--sim", o.sim,
                            "Read the simulated bench instead of hardware: a simulated MCP2221A with both chips, in "
                            "virtual time");
  auto* sim_config = cmd->add_option("--sim-config", o.sim_config,
                                     "Simulation config (TOML) with [rm3100], [mmc5983], [mcp2221], [field] sections")
                         ->check(CLI::ExistingFile);
  auto* sim_profile =
      cmd->add_option("--sim-profile", o.sim_profile,
                      "With --sim: a compiled-in simulation profile (ideal, realistic, harsh) for the "
                      "chips instead of --sim-config");
  sim_profile->needs(sim)->excludes(sim_config);
  auto* sim_truth =
      cmd->add_option("--sim-truth", o.sim_truth, "Write the simulator's true sensor parameters (JSON) to this file");
  auto* realtime = cmd->add_flag("--realtime", o.realtime, "With --sim: run in wall-clock time, not virtual time");
  sim_config->needs(sim);
  sim_truth->needs(sim);
  realtime->needs(sim);
  bridge->excludes(i2c_dev)->excludes(sim);
  i2c_dev->excludes(sim);
}

}  // namespace

void add_sensors_command(CLI::App& app, CommandRegistry& registry) {
  auto* sensors = app.add_subcommand("sensors", "Magnetometers: list bridges, read samples, run self-tests");
  sensors->require_subcommand(1);
  sensors->footer(
      "Examples:\n"
      "  harness sensors list\n"
      "  harness sensors read --sim --sensor rm3100 --samples 4");

  auto* list =
      sensors->add_subcommand("list", "List attached MCP2221A bridges (serial number, HID path) and i2c-dev buses");
  list->footer(
      "Exit codes: 0 listed (also when nothing is attached); 1 other failure; 2 bad usage; 4 hidapi could not "
      "start.\n\n"
      "Example:\n"
      "  harness sensors list");
  registry.add(list, [] { return run_list(); });

  auto read_options = std::make_shared<ReadOptions>();
  auto* read = sensors->add_subcommand(
      "read",
      "Read samples as CSV: t_s,x,y,z,raw_x,raw_y,raw_z (x,y,z in µT). Saturated or frozen samples are written "
      "as '#' comment lines and make the command exit 4");
  add_transport_options(read, read_options->transport);
  read->add_option("--samples", read_options->samples, "Number of samples (default 100)");
  // A value given is checked as given: 0 is not "the default" (which is leaving the option out).
  read->add_option("--rate", read_options->rate_hz, "Samples per second (default: as fast as the chip and bus allow)")
      ->check(finite_positive());
  read->add_option("--cycle-count", read_options->cycle_count, "RM3100 cycle count, 30-400 (default 200)")
      ->check(integer_in(1, 65535, " (PNI recommends 30 to 400)"));
  read->add_option("--bandwidth", read_options->bandwidth_hz,
                   "MMC5983MA bandwidth, 100, 200, 400 or 800 Hz (default 100)")
      ->check(integer_in(100, 800, " (100, 200, 400 or 800)"));
  read->add_flag("--set-reset", read_options->set_reset,
                 "MMC5983MA: each sample a SET/RESET pair, removing the bridge offset (raw = M_set - M_reset)");
  read->add_option("--csv", read_options->csv, "Write the CSV to this file (default: standard output)");
  read->footer(
      "Exit codes: 0 ok; 1 other failure; 2 bad usage, option or config; 4 no bridge, wrong chip ID, NACK, bus "
      "stuck, data never ready, or samples flagged saturated/frozen; 128+N stopped by signal N.\n\n"
      "Examples:\n"
      "  harness sensors read --sim --sensor rm3100 --samples 600 --rate 5 --csv rm.csv\n"
      "  harness sensors read --sensor mmc5983 --bridge SERIAL --set-reset --samples 100");
  registry.add(read, [read_options] { return run_read(*read_options); });

  auto selftest_options = std::make_shared<ReadOptions>();
  auto* selftest = sensors->add_subcommand(
      "selftest",
      "Identity check and the chip's self-test: RM3100 REVID and BIST; MMC5983MA product ID, OTP, SET/RESET "
      "offset and temperature");
  add_transport_options(selftest, selftest_options->transport);
  selftest->footer(
      "Exit codes: 0 passed; 1 other failure; 2 bad usage, option or config; 4 a check failed or the bus "
      "failed.\n\n"
      "Examples:\n"
      "  harness sensors selftest --sim --sensor mmc5983\n"
      "  harness sensors selftest --sensor rm3100 --i2c-dev /dev/i2c-1");
  registry.add(selftest, [selftest_options] { return run_selftest(*selftest_options); });
}

}  // namespace hh::cli
