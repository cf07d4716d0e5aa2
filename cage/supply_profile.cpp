// SPDX-License-Identifier: MIT
#include "cage/supply_profile.hpp"

#include <algorithm>

#include <fmt/format.h>

namespace hh::cage {
namespace {

SupplyProfile riden(std::string name, std::string model, int id_min, int id_max, double v_scale, double i_scale,
                    double max_A) {
  SupplyProfile p;
  p.name = std::move(name);
  p.model_name = std::move(model);
  p.family = SupplyFamily::riden;
  p.id_register = 0;  // model code ×10 + hardware revision
  p.id_min = id_min;
  p.id_max = id_max;
  p.voltage_set = 8;
  p.current_set = 9;
  p.voltage_out = 10;
  p.current_out = 11;
  p.protection = 16;
  p.protection_encoding = ProtectionEncoding::enumerated;
  p.cv_cc = 17;
  p.output_enable = 18;
  p.ovp = 82;  // M0 OVP/OCP are the active protection limits
  p.ocp = 83;
  p.voltage_scale = v_scale;
  p.current_scale = i_scale;
  p.max_voltage_V = 60;
  p.max_current_A = max_A;
  p.min_query_interval_s = 0.12;
  return p;
}

SupplyProfile hanmatek(std::string name, std::string model, int code, double max_V, double max_A) {
  SupplyProfile p;
  p.name = std::move(name);
  p.model_name = std::move(model);
  p.family = SupplyFamily::hanmatek;
  p.id_register = 0x0003;
  p.id_min = p.id_max = code;
  p.output_enable = 0x0001;
  p.protection = 0x0002;
  p.protection_encoding = ProtectionEncoding::bits;
  p.voltage_out = 0x0010;
  p.current_out = 0x0011;
  p.ovp = 0x0020;
  p.ocp = 0x0021;
  p.voltage_set = 0x0030;
  p.current_set = 0x0031;
  p.voltage_scale = 100;
  p.current_scale = 1000;
  p.write_multiple = false;  // the vendor documents only FC 0x03 and 0x06
  p.max_voltage_V = max_V;
  p.max_current_A = max_A;
  p.min_query_interval_s = 0.03;  // public drivers leave ~25 ms between frames
  return p;
}

const std::vector<SupplyProfile>& table() {
  static const std::vector<SupplyProfile> profiles = {
      riden("riden-rd6006", "Riden RD6006", 60060, 60064, 100, 1000, 6),
      riden("riden-rd6006p", "Riden RD6006P", 60065, 60065, 1000, 10000, 6),
      riden("riden-rd6012", "Riden RD6012", 60120, 60124, 100, 100, 12),
      riden("riden-rd6018", "Riden RD6018", 60180, 60189, 100, 100, 18),
      riden("riden-rd6024", "Riden RD6024", 60241, 60249, 100, 100, 24),
      hanmatek("hm310p", "Hanmatek HM310P", 3010, 30, 10),
      hanmatek("hm305p", "Hanmatek HM305P", 305, 30, 5),
  };
  return profiles;
}

}  // namespace

namespace {
void add_blocks(int function, std::vector<int> regs, std::vector<RegisterBlock>& blocks) {
  if (regs.empty()) return;
  std::sort(regs.begin(), regs.end());
  regs.erase(std::unique(regs.begin(), regs.end()), regs.end());
  constexpr int max_count = 125;  // FC 0x03/0x04 limit
  if (regs.back() - regs.front() + 1 <= max_count) {
    blocks.push_back({function, regs.front(), regs.back() - regs.front() + 1});
    return;
  }
  constexpr int max_gap = 8;
  const std::size_t first = blocks.size();
  for (const int r : regs) {
    if (blocks.size() > first && r - (blocks.back().start + blocks.back().count) <= max_gap &&
        r - blocks.back().start + 1 <= max_count)
      blocks.back().count = r - blocks.back().start + 1;
    else
      blocks.push_back({function, r, 1});
  }
}
}  // namespace

std::vector<RegisterBlock> SupplyProfile::status_blocks() const {
  std::vector<int> holding = {voltage_set, current_set, output_enable};
  std::vector<int> measured = {voltage_out, current_out};
  for (const auto& r : {protection, cv_cc})
    if (r) measured.push_back(*r);
  std::vector<RegisterBlock> blocks;
  if (measurement_function == 3) {
    holding.insert(holding.end(), measured.begin(), measured.end());
    add_blocks(3, holding, blocks);
  } else {
    add_blocks(3, holding, blocks);
    add_blocks(measurement_function, measured, blocks);
  }
  return blocks;
}

const SupplyProfile* builtin_profile(std::string_view name) {
  for (const auto& p : table())
    if (p.name == name) return &p;
  return nullptr;
}

std::vector<std::string> builtin_profile_names() {
  std::vector<std::string> names;
  for (const auto& p : table()) names.push_back(p.name);
  return names;
}

const SupplyProfile* detect_builtin_profile(const SupplyProfile& configured, int code) {
  if (!configured.id_register || configured.family == SupplyFamily::generic) return nullptr;
  for (const auto& p : table())
    if (p.family == configured.family && code >= p.id_min && code <= p.id_max) return &p;
  return nullptr;
}

std::string describe_model_code(const SupplyProfile& profile, int code) {
  if (profile.family == SupplyFamily::riden) {
    for (const auto& p : table())
      if (p.family == SupplyFamily::riden && code >= p.id_min && code <= p.id_max)
        return fmt::format("{} (id {})", p.model_name, code);
    return fmt::format("unknown Riden model (id {})", code);
  }
  if (profile.family == SupplyFamily::hanmatek) {
    for (const auto& p : table())
      if (p.family == SupplyFamily::hanmatek && code == p.id_min)
        return fmt::format("{} (model {})", p.model_name, code);
    return fmt::format("unknown Hanmatek model ({})", code);
  }
  return fmt::format("id {}", code);
}

}  // namespace hh::cage
