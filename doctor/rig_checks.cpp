// SPDX-License-Identifier: MIT
#include "doctor/rig_checks.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <fmt/format.h>

#include "cage/cage.hpp"
#include "cage/modbus_bus.hpp"
#include "cage/modbus_supply.hpp"
#include "common/errors.hpp"

namespace hh::doctor {
namespace {

std::string vec(const Eigen::Vector3d& v) { return fmt::format("({:.2f}, {:.2f}, {:.2f})", v.x(), v.y(), v.z()); }

// The mean of a few samples: the checks compare fields of several µT, far above the chips' noise.
Eigen::Vector3d mean_field(sensors::Magnetometer& chip, bool& saturated, int n = 4) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const sensors::Sample s = chip.read();
    saturated = saturated || s.flags.saturated;
    sum += s.field_uT;
  }
  return sum / n;
}

// What to check when a supply does not answer: for a serial line the supply's own baud and address, for a TCP
// gateway the gateway and its serial side (the harness's baud means nothing there); and the response timeout,
// which a slow supply or gateway needs raised.
std::string reach_fix(const cage::CageConfig& config, const cage::AxisConfig& axis) {
  const auto& e = axis.endpoint;
  const std::string timeout =
      fmt::format("if it answers, but slowly, raise [bus] response_timeout_s (now {:g} s) in {}",
                  config.bus.response_timeout_s, config.file.empty() ? std::string("the cage file") : config.file);
  if (e.transport == cage::ModbusEndpoint::Transport::tcp)
    return fmt::format(
        "Check the gateway at {}:{} (power, network), that its serial side reaches the supply (wiring, "
        "and the gateway's baud and parity set to the supply's), and that the supply answers as unit "
        "{}; {}. Then run `harness cage status`.",
        e.host, e.port, e.unit, timeout);
  return fmt::format(
      "Check its power, the wiring and that it answers as unit {} at {} baud (menu of the supply); {}. "
      "Then run `harness cage status`.",
      e.unit, e.baud, timeout);
}

}  // namespace

std::vector<Finding> supply_checks(const cage::CageConfig& config, Clock& clock, bool& ok) {
  std::vector<Finding> out;
  ok = true;
  cage::ModbusBusPool pool(config.bus, clock);
  // The coils' supplies, then the auxiliary channels' (the same identity, firmware and limit checks).
  std::vector<std::pair<const cage::AxisConfig*, std::string>> checked;
  for (const auto& axis : config.axes) checked.emplace_back(&axis, "supply " + axis.name);
  for (const auto& x : config.auxiliary) {
    if (x.driver == cage::AuxiliaryDriver::modbus_supply) {
      checked.emplace_back(&x.supply, "auxiliary " + x.name);
      continue;
    }
    out.push_back(pass("auxiliary " + x.name,
                       fmt::format("driven by a command ({}), at most {:g} A: tried when energised, below",
                                   x.command.where_command, x.command.max_current_A)));
  }
  for (const auto& [supply_config, label] : checked) {
    const cage::AxisConfig& axis = *supply_config;
    const std::string& name = label;
    try {
      auto bus = pool.bus(axis.endpoint);
      cage::ModbusSupply supply(axis, bus, clock);
      if (axis.profile.id_register) {
        const int code = bus->read_registers(axis.endpoint.unit, 3, *axis.profile.id_register, 1, name)[0];
        const cage::SupplyProfile* detected = cage::detect_builtin_profile(axis.profile, code);
        if (code < axis.profile.id_min || code > axis.profile.id_max) {
          ok = false;
          out.push_back(fail(name,
                             fmt::format("reports {}, not the configured {}",
                                         cage::describe_model_code(axis.profile, code), axis.profile.name),
                             detected ? fmt::format("Set profile = \"{}\" at {}.", detected->name, axis.where_profile)
                                      : fmt::format("Check that unit {} at {} is the {}.", axis.endpoint.unit,
                                                    axis.endpoint.text(), name)));
          continue;
        }
      }
      // The reply time, on the wall clock (the response timeout is real time even in a simulation): the slowest
      // of the identification and two status reads.
      double slowest_s = 0;
      auto timed = [&](auto&& f) {
        const auto t0 = std::chrono::steady_clock::now();
        auto result = f();
        slowest_s = std::max(slowest_s, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        return result;
      };
      const cage::SupplyIdentity id = timed([&] { return supply.identify(); });
      for (int k = 0; k < 2; ++k) (void)timed([&] { return supply.read(); });
      std::string limits = "no OVP/OCP registers in the profile";
      Status status = Status::pass;
      std::string fix;
      if (axis.profile.ovp && axis.profile.ocp) {
        const auto v = bus->read_registers(axis.endpoint.unit, 3, *axis.profile.ovp, 1, name)[0];
        const auto i = bus->read_registers(axis.endpoint.unit, 3, *axis.profile.ocp, 1, name)[0];
        const double ovp = v / axis.profile.voltage_scale, ocp = i / axis.profile.current_scale;
        limits = fmt::format("OVP {:.2f} V / OCP {:.3f} A against the configured {:.2f} V / {:.3f} A", ovp, ocp,
                             axis.max_voltage_V, axis.max_current_A);
        if (ovp < axis.max_voltage_V || ocp < axis.max_current_A) {
          status = Status::warn;
          fix =
              "The supply would trip below the configured limits; the harness programs its OVP/OCP a little above "
              "them whenever it takes the cage, so run any cage command once (or raise them on the front panel).";
        }
      }
      std::string timing;
      // Half the timeout: a reply a little slower than these would be taken for silence, retried, and a campaign
      // would stop with a fault mid-run.
      if (slowest_s > 0.5 * config.bus.response_timeout_s) {
        status = Status::warn;
        timing = fmt::format("; its replies take up to {:.2f} s of the {:g} s response timeout", slowest_s,
                             config.bus.response_timeout_s);
        fix += fmt::format(
            "{}A reply a little slower would be taken for silence: raise [bus] response_timeout_s in {} "
            "to {:.2f} s or more (twice the slowest reply seen); a slow gateway, a low baud or a long "
            "line is the usual cause.",
            fix.empty() ? "" : " ", config.file.empty() ? std::string("the cage file") : config.file,
            std::ceil(2 * slowest_s * 100) / 100);
      }
      Finding c{
          name, status,
          fmt::format("{}{}; {}{}", id.model, id.detail.empty() ? std::string() : ", " + id.detail, limits, timing),
          fix};
      out.push_back(std::move(c));
    } catch (const InputError& e) {
      ok = false;
      out.push_back(fail(name, e.what(), "Fix the profile or the connection named above."));
    } catch (const std::exception& e) {
      ok = false;
      out.push_back(fail(name, e.what(), reach_fix(config, axis)));
    }
  }
  return out;
}

std::vector<Finding> sensor_checks(const std::map<std::string, sensors::Magnetometer*>& chips) {
  std::vector<Finding> out;
  for (const auto& [name, chip] : chips) {
    try {
      const sensors::SelfTestResult r = chip->self_test();
      std::vector<std::string> failed, warned;
      for (const auto& line : r.lines) {
        if (line.find("FAILED") != std::string::npos) failed.push_back(line);
        if (line.find("warning") != std::string::npos) warned.push_back(line);
      }
      if (!r.passed)
        out.push_back(fail(name, fmt::format("{}", fmt::join(failed.empty() ? r.lines : failed, "; ")),
                           "See docs/lab-setup.md, \"Troubleshooting\": a failed self-test is a damaged or "
                           "overheated part, or a magnet next to it."));
      else if (!warned.empty())
        out.push_back(warn(name, fmt::format("{}", fmt::join(warned, "; ")),
                           "The measurement works; the temperature of this part cannot be read, so its samples "
                           "carry none (replace the board if temperature compensation is needed)."));
      else
        out.push_back(pass(name, fmt::format("{}: {}", chip->description(), fmt::join(r.lines, "; "))));
    } catch (const std::exception& e) {
      out.push_back(
          fail(name, e.what(), "Check the sensor board's power, SDA/SCL wiring and pull-ups, and its I2C address."));
    }
  }
  return out;
}

double auxiliary_test_level_A(const cage::AuxiliaryConfig& channel) {
  if (channel.driver == cage::AuxiliaryDriver::modbus_supply) return test_current_A(channel.supply);
  return std::min(0.3, 0.1 * channel.command.max_current_A);
}

namespace {

// One auxiliary channel at its small test level and back to zero: the level reached (the read-back, a supply's
// or what the command printed) and the field change the sensor saw. A channel the sensor does not see is a
// warning, not a failure: a heater's field may be too small to see at a tenth of its current.
Finding auxiliary_check(cage::Cage& cage, const cage::AuxiliaryConfig& x, sensors::Magnetometer* field_sensor) {
  const std::string name = "auxiliary " + x.name;
  const double level = auxiliary_test_level_A(x);
  bool saturated = false;
  const Eigen::Vector3d b_off = field_sensor ? mean_field(*field_sensor, saturated) : Eigen::Vector3d::Zero();
  const cage::AuxiliaryOutcome on = cage.set_auxiliary(x.name, level);
  const Eigen::Vector3d b_on = field_sensor ? mean_field(*field_sensor, saturated) : Eigen::Vector3d::Zero();
  (void)cage.set_auxiliary(x.name, 0);
  std::string detail =
      fmt::format("{:+.3f} A set, {}", on.level_set_A,
                  on.readback_A ? fmt::format("{:+.3f} A read back", *on.readback_A) : std::string("no read-back"));
  if (!field_sensor) return pass(name, detail + " (no sensor to see its field)");
  const double seen_uT = (b_on - b_off).norm();
  detail += fmt::format("; the sensor sees {:.2f} µT {}", seen_uT, vec(b_on - b_off));
  if (saturated)
    return fail(name, detail + ", saturated",
                "The load is too close to the sensor at this current: move it, or lower its max_current_A.");
  if (seen_uT < 0.1)
    return warn(name, detail + ": not seen",
                fmt::format("Check that {} is connected to the load (and the load to the satellite), or accept it "
                            "for a load whose field is small at {:.3f} A.",
                            x.driver == cage::AuxiliaryDriver::command ? "its command" : "its supply", level));
  return pass(name, detail);
}

}  // namespace

double test_current_A(const cage::AxisConfig& axis) {
  const double step = axis.profile.current_step_A();
  const double i = std::min(0.3, 0.1 * axis.max_current_A);
  return std::max(step, std::round(i / step) * step);
}

std::vector<Finding> energised_checks(const cage::CageConfig& config, Clock& clock,
                                      sensors::Magnetometer* field_sensor) {
  std::vector<Finding> out;
  try {
    cage::Cage cage(config, clock);  // everything off, relays open
    Eigen::Vector3d b0 = Eigen::Vector3d::Zero();
    if (field_sensor) {
      bool saturated = false;
      b0 = mean_field(*field_sensor, saturated);
      const Eigen::Vector3d expected = config.ambient_uT();
      const double off = (b0 - expected).norm();
      const std::string detail =
          fmt::format("coils off: {} µT read, {} µT configured ({:.2f} µT apart)", vec(b0), vec(expected), off);
      if (saturated)
        out.push_back(fail("ambient", detail + ", saturated",
                           "A magnet or steel tool is next to the sensor: remove it and run again."));
      else if (off > 5.0)
        out.push_back(warn("ambient", detail,
                           "Re-measure the ambient with `harness characterize`, or look for steel or a magnet moved "
                           "near the cage (a sensor mounted rotated from the cage frame also shows here)."));
      else
        out.push_back(pass("ambient", detail));
    }
    for (const auto& axis : config.axes) {
      const double i = test_current_A(axis);
      Eigen::Vector3d currents = Eigen::Vector3d::Zero();
      currents(axis.index) = i;
      const cage::FieldResult plus = cage.apply_currents(currents);
      const cage::SupplyReadback& r = plus.axes[static_cast<std::size_t>(axis.index)].readback;
      const double measured = std::abs(r.current_out_A) > 0 ? r.voltage_out_V / std::abs(r.current_out_A) : INFINITY;
      const double rel = measured / axis.coil_resistance_ohm - 1;
      const std::string detail =
          fmt::format("{:.3f} V at {:.3f} A: {:.2f} Ω, {:.2f} Ω configured ({:+.0f} %)", r.voltage_out_V,
                      r.current_out_A, measured, axis.coil_resistance_ohm, rel * 100);
      if (std::abs(rel) > 0.2)
        out.push_back(
            fail("coil resistance " + axis.name, detail,
                 fmt::format("Check the coil's connections and relays (an open or a bad contact reads high, "
                             "a short low), then set coil_resistance_ohm for axis {} to the measured value.",
                             axis.name)));
      else
        out.push_back(pass("coil resistance " + axis.name, detail));
      if (!field_sensor) continue;
      bool saturated = false;
      const Eigen::Vector3d bp = mean_field(*field_sensor, saturated);
      Eigen::Vector3d bn = b0;
      const bool has_negative = axis.polarity != cage::PolarityMethod::none;
      if (has_negative) {
        currents(axis.index) = -i;
        (void)cage.apply_currents(currents);
        bn = mean_field(*field_sensor, saturated);
      }
      (void)cage.apply_currents(Eigen::Vector3d::Zero());
      const Eigen::Vector3d column = config.coil_matrix_uT_per_A.col(axis.index);
      const double expected = column.norm() * i;
      const double along_p = (bp - b0).dot(column.normalized());
      const double along_n = (bn - b0).dot(column.normalized());
      std::string detail_p =
          fmt::format("+{:.3f} A: {:+.2f} µT along the coil's axis (expected {:+.2f})", i, along_p, expected);
      if (has_negative) detail_p += fmt::format("; −{:.3f} A: {:+.2f} µT (expected {:+.2f})", i, along_n, -expected);
      const bool p_ok = along_p > 0.5 * expected, n_ok = !has_negative || along_n < -0.5 * expected;
      // Reversed means the field came, the wrong way round, for both pairs; a field that did not move at all (a
      // frozen sensor reads 0 µT of change either way) is no response, and swapping relays would not mend it.
      const bool p_reversed = along_p < -0.5 * expected, n_reversed = !has_negative || along_n > 0.5 * expected;
      const bool p_none = std::abs(along_p) < 0.5 * expected,
                 n_none = !has_negative || std::abs(along_n) < 0.5 * expected;
      if (p_ok && n_ok)
        out.push_back(pass("polarity " + axis.name, detail_p));
      else if (p_none && n_none)
        out.push_back(
            fail("polarity " + axis.name, detail_p + ": no response",
                 fmt::format("The sensor did not see the coil's field: check that it reads at all (`harness "
                             "sensors read`: a frozen sensor repeats one value), that it sits inside the cage, "
                             "and that coil {} carries the current (its resistance check above).",
                             axis.name)));
      else if (p_reversed && n_reversed)
        out.push_back(fail("polarity " + axis.name, detail_p + ": reversed",
                           fmt::format("Swap relay_positive and relay_negative of axis {} (or the coil's leads); if "
                                       "every axis reads reversed the sensor is mounted rotated from the cage frame.",
                                       axis.name)));
      else
        out.push_back(
            fail("polarity " + axis.name,
                 detail_p + (p_ok ? ": the negative pair" : ": the positive pair") + " does not give its field",
                 "Check that relay pair's wiring and contacts (both pairs must reverse the coil)."));
    }
    for (const auto& x : config.auxiliary) out.push_back(auxiliary_check(cage, x, field_sensor));
    cage.de_energise();
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    out.push_back(fail("energised checks", e.what(),
                       "Fix what the message names; the coils were de-energised before this line was printed."));
  }
  return out;
}

}  // namespace hh::doctor
