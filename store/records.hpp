// SPDX-License-Identifier: MIT
#pragma once
// What a run records, one struct per table of run.sqlite (schema in docs/file-formats.md, "run.sqlite").
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "common/sample_flags.hpp"
#include "store/vocabulary.hpp"
#include "vocabulary/axis.hpp"
#include "vocabulary/readback.hpp"
#include "vocabulary/sensor_kind.hpp"
#include "vocabulary/severity.hpp"

namespace hh::store {

using Vec3 = std::array<double, 3>;

// One commanded state of the cage, in execution order.
struct SetpointRecord {
  int index = 0;       // 0-based execution order
  int step_index = 0;  // the scenario step it came from
  StepKind step_kind = StepKind::null_field;
  SetpointRole role = SetpointRole::check;
  Vec3 commanded_uT{};              // cage frame; what the coils were asked to make together with the ambient
  bool coils_off = false;           // ambient check: outputs off, field = ambient
  std::optional<double> orbit_t_s;  // orbit time of an orbit-replay point
  Vec3 current_A{};                 // commanded coil currents (signed)
  double settle_s = 0;              // from command to settled
  double t_start_s = 0;             // clock time of the first sample of the dwell
  double t_end_s = 0;               // clock time after the last sample
  std::string utc;                  // wall-clock UTC when the dwell started
};

struct SampleRecord {
  int setpoint = 0;
  SensorKind sensor = SensorKind::rm3100;
  double t_s = 0;  // clock time of the conversion
  std::array<std::int64_t, 3> raw_counts{};
  Vec3 field_uT{};  // the driver's µT (nominal gain), before any calibration
  std::optional<double> temperature_C;
  std::uint32_t flags = 0;  // SampleFlagBit bits (common/sample_flags.hpp); 0: good
};

// A supply's read-back at the end of settling.
struct ReadbackRecord {
  int setpoint = 0;
  Axis axis = Axis::x;
  double t_s = 0;
  double set_current_A = 0;
  double set_voltage_V = 0;
  double voltage_V = 0;
  double current_A = 0;
  Regulation mode = Regulation::unknown;  // CV, CC
  Protection protection = Protection::none;
  bool output_on = false;
};

// The scalar reference's |B| over one set point's dwell: the mean of its readings and that mean's standard
// uncertainty, max(stated σ, the readings' own scatter)/√n.
struct ReferenceRecord {
  int setpoint = 0;
  double t_s = 0;  // clock time after the last reading
  double magnitude_uT = 0;
  double sigma_uT = 0;
  int readings = 0;
  std::optional<double> scatter_uT;  // sample standard deviation of the readings (n ≥ 2)
};

struct EventRecord {
  double t_s = 0;
  std::string utc;
  std::optional<int> setpoint;
  Severity severity = Severity::info;
  std::string source;  // cage, sensors, runner, ...
  std::string message;
};

}  // namespace hh::store
