// SPDX-License-Identifier: MIT
#pragma once
// The checks that talk to the hardware (real or simulated): each supply's identity, firmware and protection
// limits; each magnetometer's identity and self-test; then, energised through the Cage at a small safe current,
// each coil's resistance and each relay pair's polarity as a magnetometer sees it, and the ambient field with
// the coils off; each auxiliary channel at a small test level, its read-back and the field the sensor sees. Whatever
// happens, the coils end de-energised (the Cage's safe stop).
#include <map>
#include <string>
#include <vector>

#include "cage/cage_config.hpp"
#include "common/clock.hpp"
#include "doctor/check.hpp"
#include "sensors/magnetometer.hpp"

namespace hh::doctor {

// Identity (model register against the profile), firmware, OVP/OCP against the configured limits, for the
// coils' supplies and the auxiliary channels' (a command channel: listed, tried when energised). `ok` is
// false when a supply failed, so that nothing gets energised.
[[nodiscard]] std::vector<Finding> supply_checks(const cage::CageConfig& config, Clock& clock, bool& ok);

// Identity and self-test of each chip.
[[nodiscard]] std::vector<Finding> sensor_checks(const std::map<std::string, sensors::Magnetometer*>& chips);

// The test current of an axis: small and safe (a tenth of its limit, at most 0.3 A), a whole register step.
[[nodiscard]] double test_current_A(const cage::AxisConfig& axis);

// The test level of an auxiliary channel: a tenth of its max_current_A, at most 0.3 A (a supply's whole step).
[[nodiscard]] double auxiliary_test_level_A(const cage::AuxiliaryConfig& channel);

// Ambient with coils off, coil resistance and polarity, through a Cage built here. `field_sensor` (may be null:
// polarity and ambient are then skipped) is read with its axes taken as the cage's. Throws only InputError.
[[nodiscard]] std::vector<Finding> energised_checks(const cage::CageConfig& config, Clock& clock,
                                                    sensors::Magnetometer* field_sensor);

}  // namespace hh::doctor
