// SPDX-License-Identifier: MIT
#include "cage/cage_config.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>
#include <stdexcept>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <fmt/format.h>

#include "cage/ramp.hpp"
#include "common/echo.hpp"
#include "common/eigen_toml.hpp"
#include "common/errors.hpp"

namespace hh::cage {
namespace {

constexpr std::array<const char*, 3> axis_names = {"x", "y", "z"};

ModbusEndpoint endpoint_at(const TomlSection& s, std::string_view key) {
  try {
    return parse_endpoint(s.string(key));
  } catch (const std::invalid_argument& e) {
    s.fail(key, e.what());
  }
}

int register_at(const TomlSection& s, std::string_view key) { return static_cast<int>(s.integer_in(key, 0, 65535)); }

std::optional<int> optional_register(const TomlSection& s, std::string_view key) {
  if (!s.has(key)) return std::nullopt;
  return register_at(s, key);
}

SupplyProfile generic_profile(const TomlSection& g) {
  SupplyProfile p;
  p.name = "generic";
  p.family = SupplyFamily::generic;
  p.model_name = g.string_or("model_name", "generic Modbus supply");
  if (g.has("id_register")) {
    p.id_register = register_at(g, "id_register");
    p.id_min = static_cast<int>(g.integer_in("id_min", 0, 65535));
    p.id_max = g.has("id_max") ? static_cast<int>(g.integer_in("id_max", p.id_min, 65535)) : p.id_min;
  }
  p.voltage_set = register_at(g, "voltage_set_register");
  p.current_set = register_at(g, "current_set_register");
  p.voltage_out = register_at(g, "voltage_out_register");
  p.current_out = register_at(g, "current_out_register");
  p.output_enable = register_at(g, "output_register");
  p.protection = optional_register(g, "protection_register");
  if (p.protection) {
    const auto enc = g.choice("protection_encoding", {"enumerated", "bits"});
    p.protection_encoding = enc == "bits" ? ProtectionEncoding::bits : ProtectionEncoding::enumerated;
  }
  p.cv_cc = optional_register(g, "cv_cc_register");
  p.ovp = optional_register(g, "ovp_register");
  p.ocp = optional_register(g, "ocp_register");
  p.voltage_scale = g.positive_number("voltage_scale");
  p.current_scale = g.positive_number("current_scale");
  p.measurement_function = static_cast<int>(g.integer_or("measurement_function", 3));
  if (p.measurement_function != 3 && p.measurement_function != 4)
    g.fail("measurement_function", "must be 3 (holding registers) or 4 (input registers)");
  const auto write_function = g.integer_or("write_function", 16);
  if (write_function != 6 && write_function != 16)
    g.fail("write_function", "must be 6 (write single register) or 16 (write multiple registers)");
  p.write_multiple = write_function == 16;
  p.signed_current = g.boolean_or("signed_current", false);
  p.max_voltage_V = g.positive_number("max_voltage_V");
  p.max_current_A = g.positive_number("max_current_A");
  p.min_query_interval_s = g.number_or("min_query_interval_s", 0.1);
  if (p.min_query_interval_s < 0) g.fail("min_query_interval_s", "must be >= 0");
  const std::set<int> distinct = {p.voltage_set, p.current_set, p.voltage_out, p.current_out, p.output_enable};
  if (distinct.size() != 5) g.fail("voltage_set_register", "the five set/read-back/output registers must differ");
  if (p.max_voltage_V * p.voltage_scale > 65535)
    g.fail("max_voltage_V", "does not fit a 16-bit register at this voltage_scale");
  if (p.max_current_A * p.current_scale > (p.signed_current ? 32767 : 65535))
    g.fail("max_current_A", "does not fit a 16-bit register at this current_scale");
  g.reject_unknown();
  return p;
}

std::array<int, 2> relay_pair(const TomlSection& s, std::string_view key) {
  const auto values = s.numbers(key);
  if (values.size() != 2) s.fail(key, fmt::format("must list the 2 relays of the pair, got {}", values.size()));
  std::array<int, 2> out{};
  for (std::size_t i = 0; i < 2; ++i) {
    if (values[i] != std::floor(values[i]) || values[i] < 0 || values[i] > 65535)
      s.fail(key, "relay numbers are integers in [0, 65535]");
    out[i] = static_cast<int>(values[i]);
  }
  if (out[0] == out[1]) s.fail(key, "the two relays of a pair must differ");
  return out;
}

// What tells a coil axis from an auxiliary channel's supply when its table is read.
struct SupplyKeys {
  std::string label;       // "axis x", "auxiliary channel mtq_x": in messages
  const char* resistance;  // the load's resistance key
  const char* inductance;
  bool own_current_limit;  // max_current_A required (an auxiliary load's rating), not [limits]'
};

// The keys an axis and an auxiliary channel share; the caller reads its own and rejects unknown ones.
AxisConfig parse_supply(const TomlSection& s, const std::string& name, int index, const CageLimits& limits,
                        const SupplyKeys& k) {
  AxisConfig a;
  a.index = index;
  a.name = name;
  a.endpoint = endpoint_at(s, "connection");

  std::vector<std::string> profiles = builtin_profile_names();
  profiles.push_back("generic");
  const std::string profile = s.choice("profile", profiles);
  a.where_profile = s.where("profile");
  if (profile == "generic") {
    a.profile = generic_profile(s.section("generic"));
  } else {
    if (s.has("generic")) s.fail("generic", fmt::format("only for profile = \"generic\", not '{}'", profile));
    a.profile = *builtin_profile(profile);
  }

  const std::string polarity = s.choice("polarity", {"none", "bipolar", "relay"});
  a.where_polarity = s.where("polarity");
  a.polarity = polarity == "relay"     ? PolarityMethod::relay
               : polarity == "bipolar" ? PolarityMethod::bipolar
                                       : PolarityMethod::none;
  if (a.polarity == PolarityMethod::bipolar && !a.profile.signed_current)
    s.fail("polarity", fmt::format("'bipolar' needs a supply that drives signed current, and {} does not; use "
                                   "polarity = \"relay\" (an H-bridge of relays) or \"none\"",
                                   a.profile.model_name.empty() ? a.profile.name : a.profile.model_name));
  if (a.polarity != PolarityMethod::bipolar && a.profile.signed_current)
    s.fail("polarity", "this profile drives signed current: use polarity = \"bipolar\"");
  if (a.polarity == PolarityMethod::relay) {
    RelayPairs r;
    r.board = s.string("relay_board");
    r.positive = relay_pair(s, "relay_positive");
    r.negative = relay_pair(s, "relay_negative");
    for (const int p : r.positive)
      if (p == r.negative[0] || p == r.negative[1])
        s.fail("relay_negative", fmt::format("relay {} is in both pairs", p));
    a.relays = r;
  } else {
    for (const auto* key : {"relay_board", "relay_positive", "relay_negative"})
      if (s.has(key)) s.fail(key, "only for polarity = \"relay\"");
  }

  a.coil_resistance_ohm = s.positive_number(k.resistance);
  if (s.has(k.inductance)) a.coil_inductance_H = s.positive_number(k.inductance);

  if (k.own_current_limit) {
    a.max_current_A = s.positive_number("max_current_A");
    a.where_max_current = s.where("max_current_A");
  } else {
    a.max_current_A = limits.max_current_A;
    a.where_max_current = limits.where.at("max_current_A");
    if (s.has("max_current_A")) {
      a.max_current_A = s.positive_number("max_current_A");
      a.where_max_current = s.where("max_current_A");
    }
  }
  a.max_voltage_V = limits.max_voltage_V;
  a.where_max_voltage = limits.where.at("max_voltage_V");
  if (s.has("max_voltage_V")) {
    a.max_voltage_V = s.positive_number("max_voltage_V");
    a.where_max_voltage = s.where("max_voltage_V");
  }
  if (a.max_current_A > a.profile.max_current_A)
    throw InputError(fmt::format("{}: max_current_A = {} A for {} exceeds the {} rating of {} A", a.where_max_current,
                                 a.max_current_A, k.label, a.profile.name, a.profile.max_current_A));
  if (a.max_voltage_V > a.profile.max_voltage_V)
    throw InputError(fmt::format("{}: max_voltage_V = {} V for {} exceeds the {} rating of {} V", a.where_max_voltage,
                                 a.max_voltage_V, k.label, a.profile.name, a.profile.max_voltage_V));
  if (a.max_current_A < 10 * a.profile.current_step_A())
    throw InputError(fmt::format("{}: max_current_A = {} A for {} is below 10 steps of the supply ({} A)",
                                 a.where_max_current, a.max_current_A, k.label, a.profile.current_step_A()));
  a.min_query_interval_s = a.profile.min_query_interval_s;
  if (s.has("min_query_interval_s")) a.min_query_interval_s = s.number_in("min_query_interval_s", 0, 10);
  return a;
}

AxisConfig parse_axis(const TomlSection& axes, int index, const CageLimits& limits) {
  const char* name = axis_names[static_cast<std::size_t>(index)];
  const TomlSection s = axes.section(name);
  AxisConfig a = parse_supply(s, name, index, limits,
                              {fmt::format("axis {}", name), "coil_resistance_ohm", "coil_inductance_H", false});
  s.reject_unknown();
  return a;
}

bool is_channel_name(std::string_view name) {
  if (name.empty() || name.size() > 32 || !std::isalpha(static_cast<unsigned char>(name.front()))) return false;
  return std::all_of(name.begin(), name.end(),
                     [](char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_'; });
}

// `command`, `safe_command`, `timeout_s`, `max_current_A`: a channel the ground-support equipment drives.
CommandChannelConfig parse_command_channel(const TomlSection& s) {
  for (const char* key : {"connection", "profile", "polarity", "load_resistance_ohm", "max_slew_A_per_s"})
    if (s.has(key))
      s.fail(key,
             "not for a channel driven by a command (a channel has a supply's connection or a command, not both)");
  CommandChannelConfig c;
  c.command = s.string("command");
  c.where_command = s.where("command");
  if (c.command.find("{level}") == std::string::npos)
    s.fail("command", "must hold {level}, where the current in A is substituted");
  c.safe_command = s.string("safe_command");
  c.where_safe_command = s.where("safe_command");
  if (c.safe_command.find_first_not_of(" \t") == std::string::npos) s.fail("safe_command", "is empty");
  if (c.safe_command.find("{level}") != std::string::npos)
    s.fail("safe_command", "takes no {level}: it switches the load off");
  if (s.has("timeout_s")) c.timeout_s = s.number_in("timeout_s", 0.1, 600);
  c.max_current_A = s.positive_number("max_current_A");
  c.where_max_current = s.where("max_current_A");
  return c;
}

AuxiliaryConfig parse_auxiliary(const TomlSection& table, const std::string& name, const CageLimits& limits) {
  const TomlSection s = table.section(name);
  AuxiliaryConfig x;
  x.name = name;
  x.driver = s.has("command") ? AuxiliaryDriver::command : AuxiliaryDriver::modbus_supply;
  x.where = s.where(x.driver == AuxiliaryDriver::command ? "command" : "connection");
  if (!is_channel_name(name))
    throw InputError(
        fmt::format("{}: auxiliary channel {}: a channel name is a letter, then letters, digits or '_', at "
                    "most 32 characters (it names the samples' current columns)",
                    x.where, echo(name)));
  if (x.driver == AuxiliaryDriver::command) {
    x.command = parse_command_channel(s);
    s.reject_unknown();
    return x;
  }
  for (const char* key : {"safe_command", "timeout_s"})
    if (s.has(key)) s.fail(key, "only for a channel driven by a command");
  x.supply =
      parse_supply(s, name, -1, limits,
                   {fmt::format("auxiliary channel {}", name), "load_resistance_ohm", "load_inductance_H", true});
  x.max_slew_A_per_s = limits.max_slew_A_per_s;
  x.where_slew = limits.where.at("max_slew_A_per_s");
  if (s.has("max_slew_A_per_s")) {
    x.max_slew_A_per_s = s.positive_number("max_slew_A_per_s");
    x.where_slew = s.where("max_slew_A_per_s");
    if (x.max_slew_A_per_s > limits.max_slew_A_per_s)
      s.fail("max_slew_A_per_s",
             fmt::format("must be at most [limits]' max_slew_A_per_s ({} A/s)", limits.max_slew_A_per_s));
  }
  // The ramp's stride (cage/ramp.hpp) must move at least one register step within the slew limit.
  const double interval = std::max(0.05, x.supply.min_query_interval_s);
  const double step = x.supply.profile.current_step_A();
  if (x.max_slew_A_per_s * interval < step * (1 - 1e-9))
    throw InputError(
        fmt::format("{}: max_slew_A_per_s = {} A/s for auxiliary channel {} moves {:.3g} A per ramp step "
                    "of {} s, less than one current step of its supply {} ({} A); give at least {:.4g} A/s",
                    x.where_slew, x.max_slew_A_per_s, name, x.max_slew_A_per_s * interval, interval,
                    x.supply.profile.name, step, step / interval));
  if (limits.settle_tolerance_A < 2 * step)
    throw InputError(
        fmt::format("{}: settle_tolerance_A = {} A is below 2 read-back steps of auxiliary channel {} "
                    "({} A)",
                    limits.where.at("settle_tolerance_A"), limits.settle_tolerance_A, name, step));
  s.reject_unknown();
  return x;
}

CageLimits parse_limits(const TomlSection& s) {
  CageLimits l;
  auto positive = [&](const char* key) {
    l.where[key] = s.where(key);
    return s.positive_number(key);
  };
  l.max_current_A = positive("max_current_A");
  l.max_voltage_V = positive("max_voltage_V");
  l.max_slew_A_per_s = positive("max_slew_A_per_s");
  l.max_field_uT = positive("max_field_uT");
  l.settle_tolerance_A = positive("settle_tolerance_A");
  l.settle_hold_s = positive("settle_hold_s");
  l.settle_timeout_s = positive("settle_timeout_s");
  l.where["compliance_margin_V"] = s.where("compliance_margin_V");
  l.compliance_margin_V = s.number_or("compliance_margin_V", 1.0);
  if (l.compliance_margin_V < 0) s.fail("compliance_margin_V", "must be >= 0");
  l.where["on_settle_timeout"] = s.where("on_settle_timeout");
  l.on_settle_timeout = s.has("on_settle_timeout") && s.choice("on_settle_timeout", {"retry", "abort"}) == "abort"
                            ? OnSettleTimeout::abort
                            : OnSettleTimeout::retry;
  l.settle_retries = l.on_settle_timeout == OnSettleTimeout::abort ? 0 : 1;
  if (s.has("settle_retries")) {
    if (l.on_settle_timeout == OnSettleTimeout::abort)
      s.fail("settle_retries", "has no effect with on_settle_timeout = \"abort\"");
    l.settle_retries = static_cast<int>(s.integer_in("settle_retries", 0, 10));
  }
  if (l.settle_hold_s >= l.settle_timeout_s)
    s.fail("settle_timeout_s", fmt::format("must be longer than settle_hold_s ({} s)", l.settle_hold_s));
  s.reject_unknown();
  return l;
}

BusSettings parse_bus(const std::optional<TomlSection>& s) {
  BusSettings b;
  if (!s) return b;
  b.response_timeout_s =
      s->has("response_timeout_s") ? s->number_in("response_timeout_s", 0.005, 10) : b.response_timeout_s;
  b.retries = static_cast<int>(s->has("retries") ? s->integer_in("retries", 0, 20) : b.retries);
  b.retry_backoff_s = s->has("retry_backoff_s") ? s->number_in("retry_backoff_s", 0, 10) : b.retry_backoff_s;
  if (s->has("rtu_frame_gap_s")) b.rtu_frame_gap_s = s->number_in("rtu_frame_gap_s", 0, 0.1);
  s->reject_unknown();
  return b;
}

AmbientModelSpec parse_ambient_model(const TomlSection& s) {
  AmbientModelSpec m;
  m.where = s.where("latitude_deg");
  m.latitude_deg = s.number_in("latitude_deg", -90, 90);
  m.longitude_deg = s.number_in("longitude_deg", -180, 360);
  m.height_m = s.number_in("height_m", -1000, 100000);
  m.date = s.string("date");
  if (m.date.size() != 10 || m.date[4] != '-' || m.date[7] != '-') s.fail("date", "must be an ISO date YYYY-MM-DD");
  m.model = s.string_or("model", "wmm2025");
  m.cage_x_azimuth_deg = s.number_or("cage_x_azimuth_deg", 0);
  if (s.has("cage_z")) m.cage_z_up = s.choice("cage_z", {"down", "up"}) == "up";
  s.reject_unknown();
  return m;
}

}  // namespace

std::string_view to_string(PolarityMethod method) {
  switch (method) {
    case PolarityMethod::none:
      return "none";
    case PolarityMethod::bipolar:
      return "bipolar";
    case PolarityMethod::relay:
      return "relay";
  }
  return "?";
}

double AxisConfig::decay_wait_s() const {
  return coil_inductance_H ? 5.0 * *coil_inductance_H / coil_resistance_ohm : 0.5;
}

Eigen::Vector3d CageConfig::ambient_uT() const {
  if (given_ambient_uT) return *given_ambient_uT;
  if (model_ambient_uT) return *model_ambient_uT;
  throw InputError(fmt::format(
      "{}: key 'coil.ambient': \"model\" needs the Earth-field model, which this caller did not evaluate "
      "(hh::cage::resolve_model_ambient); give the measured field as ambient_uT = [x, y, z] (µT, cage frame), or "
      "run `harness characterize` to measure it",
      where_ambient));
}

Eigen::Vector3d cage_from_ned(const AmbientModelSpec& spec, const Eigen::Vector3d& ned_uT) {
  const double az = spec.cage_x_azimuth_deg * std::acos(-1.0) / 180.0;
  const Eigen::Vector3d x(std::cos(az), std::sin(az), 0.0);
  const Eigen::Vector3d z(0.0, 0.0, spec.cage_z_up ? -1.0 : 1.0);
  const Eigen::Vector3d y = z.cross(x);
  return {x.dot(ned_uT), y.dot(ned_uT), z.dot(ned_uT)};
}

void resolve_model_ambient(CageConfig& config, const NedFieldSource& source) {
  if (!config.ambient_model || config.model_ambient_uT) return;
  const AmbientModelSpec& spec = *config.ambient_model;
  try {
    config.model_ambient_uT = cage_from_ned(spec, source(spec));
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: key 'coil.ambient_model': {}", spec.where, e.what()));
  }
}

const AuxiliaryConfig& CageConfig::auxiliary_channel(std::string_view channel) const {
  for (const auto& x : auxiliary)
    if (x.name == channel) return x;
  throw InputError(
      fmt::format("{}: no auxiliary channel {} (no [auxiliary.NAME] table of that name)", file, echo(channel)));
}

const RelayBoardConfig& CageConfig::relay_board(std::string_view board) const {
  for (const auto& b : relay_boards)
    if (b.name == board) return b;
  throw InputError(fmt::format("{}: no relay board '{}'", file, board));
}

CageConfig parse_cage_config(const TomlDocument& document) {
  const TomlSection root = document.root();
  CageConfig c;
  c.file = document.file_name();
  c.name = root.string_or("name", std::filesystem::path(c.file).stem().string());
  c.bus = parse_bus(root.optional_section("bus"));
  c.limits = parse_limits(root.section("limits"));

  const TomlSection axes = root.section("axes");
  for (int i = 0; i < 3; ++i) c.axes[static_cast<std::size_t>(i)] = parse_axis(axes, i, c.limits);
  axes.reject_unknown();

  if (const auto boards = root.optional_section("relay_boards")) {
    for (const auto& key : boards->keys()) {
      const TomlSection b = boards->section(key);
      RelayBoardConfig r;
      r.name = key;
      r.where = b.where("connection");
      r.endpoint = endpoint_at(b, "connection");
      const std::string profile = b.string_or("profile", "modbus-coils");
      if (profile != "modbus-coils")
        b.fail("profile", "must be \"modbus-coils\" (relays as Modbus coils: FC 0x01 read, FC 0x05 write)");
      r.relay_count = static_cast<int>(b.has("relays") ? b.integer_in("relays", 1, 256) : 16);
      r.min_query_interval_s = b.has("min_query_interval_s") ? b.number_in("min_query_interval_s", 0, 10) : 0.02;
      b.reject_unknown();
      c.relay_boards.push_back(std::move(r));
    }
  }

  if (const auto table = root.optional_section("auxiliary")) {
    const auto names = table->keys();
    if (names.size() > kMaxAuxiliaryChannels)
      throw InputError(fmt::format("{}: [auxiliary]: {} channels, at most {}",
                                   table->section(names.back()).where("connection"), names.size(),
                                   kMaxAuxiliaryChannels));
    for (const auto& name : names) c.auxiliary.push_back(parse_auxiliary(*table, name, c.limits));
  }

  // Relays: every board named exists, every relay is on the board, no relay serves two axes or channels.
  std::vector<std::pair<const AxisConfig*, TomlSection>> relayed;
  for (const auto& a : c.axes)
    if (a.relays) relayed.emplace_back(&a, axes.section(a.name));
  for (const auto& x : c.auxiliary)
    if (x.driver == AuxiliaryDriver::modbus_supply && x.supply.relays)
      relayed.emplace_back(&x.supply, root.section("auxiliary").section(x.name));
  std::set<std::pair<std::string, int>> used;
  for (const auto& [axis, s] : relayed) {
    const AxisConfig& a = *axis;
    const auto board = std::find_if(c.relay_boards.begin(), c.relay_boards.end(),
                                    [&](const RelayBoardConfig& b) { return b.name == a.relays->board; });
    if (board == c.relay_boards.end())
      s.fail("relay_board", fmt::format("no [relay_boards.{}] table", a.relays->board));
    for (const auto& [key, pair] :
         {std::pair{"relay_positive", a.relays->positive}, std::pair{"relay_negative", a.relays->negative}}) {
      for (const int relay : pair) {
        if (relay >= board->relay_count)
          s.fail(key, fmt::format("relay {} is not on board '{}' (relays 0..{})", relay, board->name,
                                  board->relay_count - 1));
        if (!used.emplace(board->name, relay).second)
          s.fail(key, fmt::format("relay {} is already used by another axis or auxiliary channel", relay));
      }
    }
  }
  // No two devices at the same address.
  std::set<std::string> addresses;
  for (const auto& a : c.axes)
    if (!addresses.insert(a.endpoint.text()).second)
      axes.section(a.name).fail("connection", fmt::format("'{}' is already used by another axis", a.endpoint.text()));
  for (const auto& x : c.auxiliary)
    if (x.driver == AuxiliaryDriver::modbus_supply && !addresses.insert(x.supply.endpoint.text()).second)
      root.section("auxiliary")
          .section(x.name)
          .fail("connection", fmt::format("'{}' is already used by another device", x.supply.endpoint.text()));
  for (const auto& b : c.relay_boards)
    if (!addresses.insert(b.endpoint.text()).second)
      throw InputError(fmt::format("{}: relay board '{}' uses the address of another device ({})", b.where, b.name,
                                   b.endpoint.text()));

  const TomlSection coil = root.section("coil");
  c.coil_matrix_uT_per_A = matrix3_at(coil, "matrix_uT_per_A");
  {
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(c.coil_matrix_uT_per_A);
    const auto& sv = svd.singularValues();
    if (!(sv(2) > 0) || sv(0) / sv(2) > 1e4)
      coil.fail("matrix_uT_per_A",
                fmt::format("is singular or nearly so (singular values {:.4g}, {:.4g}, {:.4g} µT/A): "
                            "the three axes must produce independent fields",
                            sv(0), sv(1), sv(2)));
  }
  if (coil.has("matrix_sigma_uT_per_A")) {
    c.coil_matrix_sigma_uT_per_A = matrix3_at(coil, "matrix_sigma_uT_per_A");
    if ((c.coil_matrix_sigma_uT_per_A->array() < 0).any())
      coil.fail("matrix_sigma_uT_per_A", "uncertainties must be >= 0");
  }
  const bool given = coil.has("ambient_uT");
  const bool model = coil.has("ambient");
  if (given == model)
    coil.fail(given ? "ambient" : "ambient_uT",
              "give either ambient_uT = [x, y, z] (µT, cage frame) or ambient = \"model\" with a "
              "[coil.ambient_model] table");
  if (given) {
    c.given_ambient_uT = vector3_at(coil, "ambient_uT");
    c.where_ambient = coil.where("ambient_uT");
    if (coil.has("ambient_model")) coil.fail("ambient_model", "only with ambient = \"model\"");
  } else {
    (void)coil.choice("ambient", {"model"});
    c.where_ambient = coil.where("ambient");
    c.ambient_model = parse_ambient_model(coil.section("ambient_model"));
  }
  if (coil.has("ambient_sigma_uT")) {
    c.ambient_sigma_uT = vector3_at(coil, "ambient_sigma_uT");
    if ((c.ambient_sigma_uT->array() < 0).any()) coil.fail("ambient_sigma_uT", "uncertainties must be >= 0");
  }
  coil.reject_unknown();
  if (const auto uncertainty = root.optional_section("uncertainty"))
    c.uncertainty = parse_cage_uncertainty(*uncertainty, c.coil_matrix_uT_per_A);

  for (const auto& a : c.axes)
    if (c.limits.settle_tolerance_A < 2 * a.profile.current_step_A())
      throw InputError(fmt::format("{}: settle_tolerance_A = {} A is below 2 read-back steps of axis {} ({} A)",
                                   c.limits.where.at("settle_tolerance_A"), c.limits.settle_tolerance_A, a.name,
                                   a.profile.current_step_A()));
  check_slew(c);
  root.reject_unknown();
  return c;
}

CageConfig load_cage_config(const std::filesystem::path& file) { return parse_cage_config(TomlDocument::load(file)); }

}  // namespace hh::cage
