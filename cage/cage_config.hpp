// SPDX-License-Identifier: MIT
#pragma once
// The cage configuration file (TOML; examples in cage/examples/): per axis the supply's connection, profile,
// polarity method and coil resistance; the coil matrix and ambient field; the hardware limits; the bus
// behaviour; the stated uncertainty of the coil model ([uncertainty], docs/cage-uncertainty.md). Hardware limits live
// here and nowhere else (never in a scenario). Every key is checked: unknown keys, wrong types and impossible values
// are refused with file:line and the key (hh::InputError).
#include <array>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "cage/cage_uncertainty.hpp"
#include "cage/command_channel.hpp"
#include "cage/modbus_endpoint.hpp"
#include "cage/supply_profile.hpp"
#include "common/toml_config.hpp"

namespace hh::cage {

enum class PolarityMethod {
  none,     // unipolar: the axis can only drive current of one sign (positive)
  bipolar,  // the supply itself drives signed current (a `generic` profile with signed_current = true)
  relay,    // an H-bridge of four relays on a Modbus relay board: one pair for +, one for −
};
[[nodiscard]] std::string_view to_string(PolarityMethod method);

struct RelayPairs {
  std::string board;              // name of a [relay_boards.NAME] table
  std::array<int, 2> positive{};  // relay (coil) numbers closed for positive current
  std::array<int, 2> negative{};  // ... for negative current
};

struct AxisConfig {
  int index = 0;     // 0, 1, 2
  std::string name;  // "x", "y", "z"
  ModbusEndpoint endpoint;
  SupplyProfile profile;
  PolarityMethod polarity = PolarityMethod::none;
  std::optional<RelayPairs> relays;
  double coil_resistance_ohm = 0;
  std::optional<double> coil_inductance_H;  // known: the polarity switch waits 5·L/R; unknown: a fixed 0.5 s
  double max_current_A = 0;                 // effective: the axis's own limit, else [limits]
  double max_voltage_V = 0;
  double min_query_interval_s = 0;  // the profile's, unless the axis says otherwise
  // Where each item was written ("cage.toml:12"), for messages.
  std::string where_profile, where_polarity, where_max_current, where_max_voltage;

  // Time the coil current needs to decay to < 1 % (5 time constants) when the supply lets go.
  [[nodiscard]] double decay_wait_s() const;
};

// An auxiliary channel, `[auxiliary.NAME]`: one of the satellite's own loads (a magnetorquer rod, a heater)
// driven for the on-board disturbance campaign (docs/file-formats.md), either by a supply on the cage's buses or
// by an external command (the satellite's ground-support equipment, cage/command_channel.hpp).
// A supply is described as an axis's is — connection, profile, polarity and relays, limits — and its load's
// resistance sets the compliance voltage. Unlike an axis it makes no cage field, so it has its own max_current_A
// (the load's rating, no default) and may have its own slew limit.
enum class AuxiliaryDriver { modbus_supply, command };

struct AuxiliaryConfig {
  std::string name;  // the NAME of the table: [A-Za-z][A-Za-z0-9_]*, at most 32 characters
  AuxiliaryDriver driver = AuxiliaryDriver::modbus_supply;
  // modbus_supply: index -1, name the channel's; coil_resistance_ohm / coil_inductance_H are the load's.
  AxisConfig supply;
  double max_slew_A_per_s = 0;   // the table's own, else [limits]
  CommandChannelConfig command;  // driver command
  std::string where;             // of the table ("cage.toml:40"), for messages
  std::string where_slew;
  // The load's rating, whichever drives it.
  [[nodiscard]] double max_current_A() const {
    return driver == AuxiliaryDriver::command ? command.max_current_A : supply.max_current_A;
  }
};

// At most this many auxiliary channels (a calibration takes as many disturbance columns).
inline constexpr std::size_t kMaxAuxiliaryChannels = 16;

struct RelayBoardConfig {
  std::string name;
  ModbusEndpoint endpoint;
  int relay_count = 16;  // relays (Modbus coils 0 .. relay_count-1)
  double min_query_interval_s = 0.02;
  std::string where;
};

// `ambient = "model"`: the lab's field from the Earth-field model (evaluated by the caller: resolve_model_ambient) at
// this place and date, rotated into the cage frame.
struct AmbientModelSpec {
  double latitude_deg = 0;
  double longitude_deg = 0;
  double height_m = 0;
  std::string date;  // ISO date, e.g. "2026-06-01"
  std::string model = "wmm2025";
  double cage_x_azimuth_deg = 0;  // heading of the cage's +X axis, clockwise from true north
  bool cage_z_up = false;         // cage +Z points up (true) or down (false, the NED convention)
  std::string where;
};

enum class OnSettleTimeout { retry, abort };

struct CageLimits {
  double max_current_A = 0;
  double max_voltage_V = 0;
  double max_slew_A_per_s = 0;
  double max_field_uT = 0;         // |commanded field|
  double compliance_margin_V = 0;  // the supply's voltage compliance is |I|·R + this margin
  double settle_tolerance_A = 0;   // a read-back current within this of the set point counts as settled...
  double settle_hold_s = 0;        // ...once it stayed there this long
  double settle_timeout_s = 0;
  OnSettleTimeout on_settle_timeout = OnSettleTimeout::retry;
  int settle_retries = 1;
  std::map<std::string, std::string, std::less<>> where;  // key -> "FILE:LINE"
};

struct BusSettings {
  double response_timeout_s = 0.3;
  int retries = 3;                // after the first attempt
  double retry_backoff_s = 0.05;  // doubled after each failed attempt
  // RTU: the silence kept on the line between the end of one frame and the start of the next, whichever unit
  // it goes to. Absent: 3.5 characters of 11 bits at the port's baud, and 1.75 ms above 19 200 Bd (the Modbus
  // serial-line guide); several supplies on one RS-485 line need it to tell one frame from the next.
  std::optional<double> rtu_frame_gap_s;
};

struct CageConfig {
  std::string file;  // as given to load_cage_config
  std::string name;
  std::array<AxisConfig, 3> axes;
  std::vector<RelayBoardConfig> relay_boards;
  std::vector<AuxiliaryConfig> auxiliary;                          // in file order
  Eigen::Matrix3d coil_matrix_uT_per_A = Eigen::Matrix3d::Zero();  // B = C·I + ambient (cage frame)
  std::optional<Eigen::Matrix3d> coil_matrix_sigma_uT_per_A;
  std::optional<Eigen::Vector3d> given_ambient_uT;
  std::optional<Eigen::Vector3d> ambient_sigma_uT;
  std::optional<AmbientModelSpec> ambient_model;
  std::optional<Eigen::Vector3d> model_ambient_uT;  // set by resolve_model_ambient()
  std::string where_ambient;
  // The [uncertainty] table: what the coil matrix, ambient and currents are known to. Absent: accuracy figures
  // are relative to the configured cage.
  std::optional<CageUncertainty> uncertainty;
  CageLimits limits;
  BusSettings bus;

  // The ambient field in the cage frame (µT): given, or the model's once resolve_model_ambient() ran. Throws
  // InputError for a model ambient that nobody evaluated.
  [[nodiscard]] Eigen::Vector3d ambient_uT() const;
  [[nodiscard]] const RelayBoardConfig& relay_board(std::string_view name) const;
  // The auxiliary channel of that name; InputError naming the file when there is none.
  [[nodiscard]] const AuxiliaryConfig& auxiliary_channel(std::string_view name) const;
};

[[nodiscard]] CageConfig load_cage_config(const std::filesystem::path& file);
[[nodiscard]] CageConfig parse_cage_config(const TomlDocument& document);

// `ambient = "model"`. The Earth-field model lives in another library (scenarios), so the layer above supplies
// it: the model's field at the spec's place and date as (north, east, down) in µT.
using NedFieldSource = std::function<Eigen::Vector3d(const AmbientModelSpec&)>;
// The NED field in the cage frame: +X at cage_x_azimuth_deg clockwise from true north in the horizontal plane,
// +Z down (or up), +Y completing a right-handed frame (east when Z is down and X north).
[[nodiscard]] Eigen::Vector3d cage_from_ned(const AmbientModelSpec& spec, const Eigen::Vector3d& ned_uT);
// Evaluates a model ambient into config.model_ambient_uT (nothing to do for a given ambient). A failure of the
// model (unknown model, date outside its validity) is rethrown as InputError naming where the ambient is set.
void resolve_model_ambient(CageConfig& config, const NedFieldSource& source);

}  // namespace hh::cage
