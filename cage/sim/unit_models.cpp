// SPDX-License-Identifier: MIT
#include "cage/sim/unit_models.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <modbus/modbus.h>

namespace hh::cage::sim {
namespace {

// Riden: registers a host may write (the rest are read-only and restored after a write).
bool riden_writable(int a) {
  return a == 8 || a == 9 || a == 15 || a == 18 || a == 19 || (a >= 48 && a <= 53) || (a >= 66 && a <= 72) ||
         (a >= 80 && a <= 119) || a == 256;
}
bool hanmatek_writable(int a) {
  return a == 0x0001 || a == 0x0020 || a == 0x0021 || a == 0x0030 || a == 0x0031 || (a >= 0x1000 && a < 0x1060) ||
         (a >= 0x8801 && a <= 0x8804) || a == 0x9999;
}

bool is_write(int function) { return function == 5 || function == 6 || function == 15 || function == 16; }

}  // namespace

UnitModel::~UnitModel() {
  if (mapping_) modbus_mapping_free(mapping_);
}

SupplyModel::SupplyModel(const SupplyProfile& profile, int axis, CagePhysics& physics, double readback_noise_counts,
                         std::uint64_t seed, double start_s)
    : profile_(profile), axis_(axis), physics_(physics), noise_counts_(readback_noise_counts), rng_(seed) {
  int top = std::max({profile.voltage_set, profile.current_set, profile.voltage_out, profile.current_out,
                      profile.output_enable, profile.protection.value_or(0), profile.cv_cc.value_or(0),
                      profile.ovp.value_or(0), profile.ocp.value_or(0), profile.id_register.value_or(0)});
  if (profile.family == SupplyFamily::riden) top = std::max(top, 256);        // SYSTEM register
  if (profile.family == SupplyFamily::hanmatek) top = std::max(top, 0xC12E);  // V/I range registers
  register_count_ = top + 1;
  const int inputs = profile.measurement_function == 4 ? register_count_ : 0;
  mapping_ = modbus_mapping_new_start_address(0, 0, 0, 0, 0, register_count_, 0, inputs);
  if (!mapping_) throw std::bad_alloc();

  auto set = [&](int a, int v) { holding(a) = static_cast<std::uint16_t>(v); };
  const auto v_max = static_cast<int>(std::lround(profile.max_voltage_V * profile.voltage_scale));
  const auto i_max = static_cast<int>(std::lround(profile.max_current_A * profile.current_scale));
  if (profile.id_register) set(*profile.id_register, profile.id_min);
  if (profile.family == SupplyFamily::riden) {
    // The model code of a typical unit: the first of the profile's range (e.g. 60062 for an RD6006 is also in range).
    set(0, profile.id_min + (profile.id_max > profile.id_min ? 2 : 0));
    set(1, 0x0001);  // serial number 0001 E240 = 00123456
    set(2, 0xE240);
    set(3, 140);                                 // firmware 1.40
    set(5, 25);                                  // 25 °C
    set(7, 77);                                  // 77 °F
    set(14, 6600);                               // input 66.00 V
    set(82, static_cast<int>(v_max * 62 / 60));  // M0 OVP/OCP: the factory values, just above the rating
    set(83, static_cast<int>(i_max * 62 / 60));
    for (int n = 0; n <= 9; ++n) {
      set(80 + 4 * n, 500);                                          // M0..M9: 5 V ...
      set(81 + 4 * n, static_cast<int>(profile.current_scale / 2));  // ... 0.5 A
      if (n > 0) {
        set(82 + 4 * n, static_cast<int>(v_max * 62 / 60));
        set(83 + 4 * n, static_cast<int>(i_max * 62 / 60));
      }
    }
    set(80, 0);
    set(81, 0);
  } else if (profile.family == SupplyFamily::hanmatek) {
    set(0x0004, 0x4B50);  // class "KP"
    set(0x0005, 0x0233);  // decimals: V 2, I 3, P 3
    set(0x0020, v_max + 200);
    set(0x0021, i_max + 500);
    set(0xC110, 10);
    set(0xC11E, v_max);
    set(0xC120, 21);
    set(0xC12E, i_max + 100);
  } else {
    if (profile.ovp) set(*profile.ovp, v_max);
    if (profile.ocp) set(*profile.ocp, std::min(i_max * 105 / 100, 65535));
  }
  physics_.set_protection_limits(axis_, start_s, profile.ovp ? holding(*profile.ovp) / profile.voltage_scale : 1e9,
                                 profile.ocp ? holding(*profile.ocp) / profile.current_scale : 1e9);
}

std::uint16_t& SupplyModel::holding(int address) const { return mapping_->tab_registers[address]; }

std::uint16_t& SupplyModel::measured(int address) const {
  return profile_.measurement_function == 4 ? mapping_->tab_input_registers[address]
                                            : mapping_->tab_registers[address];
}

bool SupplyModel::writable(int a) const {
  switch (profile_.family) {
    case SupplyFamily::riden:
      return riden_writable(a);
    case SupplyFamily::hanmatek:
      return hanmatek_writable(a);
    default:
      return a == profile_.voltage_set || a == profile_.current_set || a == profile_.output_enable ||
             (profile_.ovp && a == *profile_.ovp) || (profile_.ocp && a == *profile_.ocp);
  }
}

std::uint16_t SupplyModel::noisy(double value, double scale, bool signed_value) {
  double counts = value * scale + noise_counts_ * gauss_(rng_);
  counts = std::round(counts);
  if (signed_value)
    return static_cast<std::uint16_t>(static_cast<std::int16_t>(std::clamp(counts, -32768.0, 32767.0)));
  return static_cast<std::uint16_t>(std::clamp(counts, 0.0, 65535.0));
}

void SupplyModel::refresh(double t_s) {
  const SupplyMeasurement m = physics_.measure(axis_, t_s);
  holding(profile_.output_enable) = m.output ? 1 : 0;
  const bool on = m.output;
  // A supply that is off reads exactly zero; an energised one shows its ADC's noise.
  measured(profile_.voltage_out) = on ? noisy(m.voltage_out_V, profile_.voltage_scale, false) : 0;
  // The read-back is a measurement of its own: its gain and offset errors are not the output's.
  const SupplyTruth& truth = physics_.supply_truth(axis_);
  const double read_A =
      m.current_out_A * truth.readback_gain + (m.current_out_A != 0 ? truth.readback_offset_A : 0.0);
  measured(profile_.current_out) = on ? noisy(read_A, profile_.current_scale, profile_.signed_current) : 0;
  if (profile_.cv_cc) measured(*profile_.cv_cc) = on && m.cc ? 1 : 0;
  if (profile_.protection) {
    std::uint16_t p = 0;
    if (profile_.protection_encoding == ProtectionEncoding::enumerated)
      p = m.protection == Protection::ovp    ? 1
          : m.protection == Protection::ocp  ? 2
          : m.protection == Protection::none ? 0
                                             : 3;
    else
      p = m.protection == Protection::ovp    ? 1
          : m.protection == Protection::ocp  ? 2
          : m.protection == Protection::none ? 0
                                             : 16;
    measured(*profile_.protection) = p;
  }
  const double power_W = m.voltage_out_V * std::abs(m.current_out_A);
  if (profile_.family == SupplyFamily::riden) {
    const auto p = static_cast<std::uint32_t>(std::lround(power_W * profile_.voltage_scale));
    holding(12) = static_cast<std::uint16_t>(p >> 16);
    holding(13) = static_cast<std::uint16_t>(p & 0xFFFF);
  } else if (profile_.family == SupplyFamily::hanmatek) {
    const auto p = static_cast<std::uint32_t>(std::lround(power_W * 1000));
    holding(0x12) = static_cast<std::uint16_t>(p >> 16);
    holding(0x13) = static_cast<std::uint16_t>(p & 0xFFFF);
  }
}

int SupplyModel::before(int function, int address, int count, double t_s, bool frozen) {
  // The HM310P's vendor sheet lists only FC 0x03 and 0x06, but independent tools write it with FC 0x10 and the
  // device accepts it (docs/hardware.md): so does its twin. The driver still writes one register at a time. A
  // `generic` map that says write_multiple = false is taken at its word.
  if (function == 16 && !profile_.write_multiple && profile_.family != SupplyFamily::hanmatek)
    return MODBUS_EXCEPTION_ILLEGAL_FUNCTION;
  if (function == 1 || function == 2 || function == 5 || function == 15) return MODBUS_EXCEPTION_ILLEGAL_FUNCTION;
  if (!frozen) refresh(t_s);
  snapshot_.clear();
  if (is_write(function) && address >= 0 && address + count <= register_count_) {
    snapshot_address_ = address;
    snapshot_.assign(mapping_->tab_registers + address, mapping_->tab_registers + address + count);
  }
  return 0;
}

void SupplyModel::after(int function, int address, int count, double t_s) {
  if (!is_write(function) || snapshot_.empty()) return;
  bool protection_changed = false;
  for (int a = address; a < address + count; ++a) {
    if (!writable(a)) {
      holding(a) = snapshot_[static_cast<std::size_t>(a - snapshot_address_)];
      continue;
    }
    if ((profile_.ovp && a == *profile_.ovp) || (profile_.ocp && a == *profile_.ocp)) protection_changed = true;
  }
  if (profile_.family == SupplyFamily::riden) {
    if (address <= 256 && address + count > 256 && holding(256) == 5633) vanished_ = true;  // reboot to boot loader
    holding(256) = 0;
    if (address <= 19 && address + count > 19) {
      const int n = holding(19);
      if (n >= 0 && n <= 9) {  // preset recall: Mn's V/I become the active set points
        holding(8) = holding(80 + 4 * n);
        holding(9) = holding(81 + 4 * n);
      }
      holding(19) = 0;
    }
  }
  // A real supply clamps a set point to its range.
  const auto v_max = static_cast<std::uint16_t>(std::lround(profile_.max_voltage_V * profile_.voltage_scale));
  holding(profile_.voltage_set) = std::min(holding(profile_.voltage_set), v_max);
  double current = 0;
  if (profile_.signed_current) {
    const auto i_max = static_cast<std::int16_t>(std::lround(profile_.max_current_A * profile_.current_scale));
    const auto raw = std::clamp(static_cast<std::int16_t>(holding(profile_.current_set)),
                                static_cast<std::int16_t>(-i_max), i_max);
    holding(profile_.current_set) = static_cast<std::uint16_t>(raw);
    current = raw / profile_.current_scale;
  } else {
    const auto i_max = static_cast<std::uint16_t>(std::lround(profile_.max_current_A * profile_.current_scale));
    holding(profile_.current_set) = std::min(holding(profile_.current_set), i_max);
    current = holding(profile_.current_set) / profile_.current_scale;
  }
  if (protection_changed)
    physics_.set_protection_limits(axis_, t_s, holding(*profile_.ovp) / profile_.voltage_scale,
                                   holding(*profile_.ocp) / profile_.current_scale);
  // The output follows its register only when this request wrote it: a write of other registers must not
  // switch back on a supply that has just tripped.
  const bool output_written = address <= profile_.output_enable && profile_.output_enable < address + count;
  const bool output = output_written ? holding(profile_.output_enable) != 0 : physics_.measure(axis_, t_s).output;
  holding(profile_.output_enable) = output ? 1 : 0;
  physics_.set_supply(axis_, t_s, holding(profile_.voltage_set) / profile_.voltage_scale, current, output);
}

RelayBoardModel::RelayBoardModel(int relay_count, CagePhysics& physics)
    : relay_count_(relay_count), physics_(physics) {
  mapping_ = modbus_mapping_new_start_address(0, 256, 0, 0, 0, 0, 0, 0);
  if (!mapping_) throw std::bad_alloc();
}

int RelayBoardModel::before(int function, int address, int count, double, bool) {
  switch (function) {
    case 1:
    case 15:
      return address + count <= relay_count_ ? 0 : MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;
    case 5:  // 0x00FF: all relays at once (Waveshare)
      return address < relay_count_ || address == 0xFF ? 0 : MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;
    default:
      return MODBUS_EXCEPTION_ILLEGAL_FUNCTION;
  }
}

void RelayBoardModel::after(int function, int address, int, double t_s) {
  if (function != 5 && function != 15) return;
  if (function == 5 && address == 0xFF) {
    for (int r = 0; r < relay_count_; ++r) mapping_->tab_bits[r] = mapping_->tab_bits[0xFF];
    mapping_->tab_bits[0xFF] = 0;
  }
  std::vector<bool> closed(static_cast<std::size_t>(relay_count_));
  for (int r = 0; r < relay_count_; ++r) closed[static_cast<std::size_t>(r)] = mapping_->tab_bits[r] != 0;
  physics_.set_relays(t_s, closed);
}

}  // namespace hh::cage::sim
