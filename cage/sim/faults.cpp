// SPDX-License-Identifier: MIT
#include "cage/sim/faults.hpp"

#include <fmt/format.h>

#include "common/echo.hpp"
#include "common/errors.hpp"
#include "vocabulary/axis.hpp"

namespace hh::cage::sim {

std::string_view to_string(FaultKind kind) {
  switch (kind) {
    case FaultKind::no_reply:
      return "no_reply";
    case FaultKind::late_reply:
      return "late_reply";
    case FaultKind::bad_crc:
      return "bad_crc";
    case FaultKind::exception:
      return "exception";
    case FaultKind::drop_connection:
      return "drop_connection";
    case FaultKind::trip:
      return "trip";
    case FaultKind::frozen_readback:
      return "frozen_readback";
  }
  return "?";
}

FaultSpec parse_fault(const TomlSection& t) {
  FaultSpec f;
  const std::string kind = t.choice(
      "kind", {"no_reply", "late_reply", "bad_crc", "exception", "drop_connection", "trip", "frozen_readback"});
  for (const FaultKind k : {FaultKind::no_reply, FaultKind::late_reply, FaultKind::bad_crc, FaultKind::exception,
                            FaultKind::drop_connection, FaultKind::trip, FaultKind::frozen_readback})
    if (to_string(k) == kind) f.kind = k;
  f.target = t.has("target") ? t.string("target") : "x";
  // An auxiliary supply by its channel's name (which the simulated cage resolves against the cage file).
  const bool auxiliary = f.target.rfind("auxiliary.", 0) == 0 && f.target.size() > 10;
  if (!parse_axis(f.target) && f.target != "relay" && !auxiliary)
    t.fail("target", fmt::format("{}: one of x, y, z, relay or auxiliary.NAME", echo(f.target)));
  if (t.has("after_requests")) f.after_requests = static_cast<int>(t.integer_in("after_requests", 0, 100000000));
  const bool counted = f.kind != FaultKind::drop_connection && f.kind != FaultKind::trip;
  if (t.has("count")) {
    if (!counted) t.fail("count", fmt::format("has no meaning for kind = \"{}\" (it happens once)", kind));
    f.count = static_cast<int>(t.integer_in("count", 0, 100000000));
  }
  if (t.has("delay_s")) {
    if (f.kind != FaultKind::late_reply) t.fail("delay_s", "only for kind = \"late_reply\"");
    f.delay_s = t.number_in("delay_s", 0, 60);
  }
  if (t.has("code")) {
    if (f.kind != FaultKind::exception) t.fail("code", "only for kind = \"exception\"");
    f.code = static_cast<int>(t.integer_in("code", 1, 255));
  }
  if (t.has("protection")) {
    if (f.kind != FaultKind::trip) t.fail("protection", "only for kind = \"trip\"");
    f.protection = t.choice("protection", {"ocp", "ovp"});
  }
  if (f.kind == FaultKind::trip && f.target == "relay") t.fail("target", "a relay board cannot trip");
  if (f.kind == FaultKind::frozen_readback && f.target == "relay") t.fail("target", "a relay board has no read-back");
  t.reject_unknown();
  return f;
}

std::vector<FaultSpec> load_faults(const std::filesystem::path& file) {
  const TomlDocument doc = TomlDocument::load(file);
  const TomlSection root = doc.root();
  std::vector<FaultSpec> out;
  if (root.has("fault"))
    for (const auto& t : root.sections("fault")) out.push_back(parse_fault(t));
  root.reject_unknown();
  return out;
}

FaultSpec parse_fault_flag(std::string_view flag) {
  // Re-written as TOML so that the same strict reader checks it (and names the key at fault).
  std::string toml;
  std::string_view rest = flag;
  while (!rest.empty()) {
    const auto comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
    const auto eq = item.find('=');
    if (eq == std::string_view::npos || eq == 0)
      throw InputError(fmt::format("--fault '{}': '{}' is not key=value", flag, item));
    const std::string_view key = item.substr(0, eq);
    const std::string_view value = item.substr(eq + 1);
    for (const char c : key)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_'))
        throw InputError(fmt::format("--fault '{}': bad key '{}'", flag, key));
    const bool numeric = !value.empty() && value.find_first_not_of("0123456789.eE+-") == std::string_view::npos;
    if (!numeric && value.find_first_of("\"\\\n") != std::string_view::npos)
      throw InputError(fmt::format("--fault '{}': bad value '{}'", flag, value));
    toml += numeric ? fmt::format("{} = {}\n", key, value) : fmt::format("{} = \"{}\"\n", key, value);
  }
  const TomlDocument doc = TomlDocument::parse(toml, fmt::format("--fault '{}'", flag));
  return parse_fault(doc.root());
}

}  // namespace hh::cage::sim
