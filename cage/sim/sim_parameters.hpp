#pragma once
// What the simulated cage does differently from its configuration: the truth the harness must discover.
// Read from the [cage] section of a simulation config file (the same --sim-config file holds the sensors'
// sections); every key has a default, so an absent section gives the default simulation.
#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "common/toml_config.hpp"

namespace hh::cage::sim {

struct SimParameters {
  std::uint64_t seed = 1;
  // True coil matrix = configured + N(0, σ) per element, σ = this × the mean |diagonal| (cross-coupling and
  // gain errors the configuration does not know). Or give the true matrix outright.
  double coil_matrix_error_relative = 0.003;
  std::optional<Eigen::Matrix3d> true_coil_matrix_uT_per_A;
  // True ambient = configured (or lab_field_uT) + offset + drift·sin(2π t / period + phase_k).
  Eigen::Vector3d ambient_offset_uT{0.35, -0.25, 0.15};
  std::optional<Eigen::Vector3d> lab_field_uT;  // needed when the cage file says ambient = "model"
  double ambient_drift_amplitude_uT = 0.005;
  double ambient_drift_period_s = 1800;
  // Each supply's true output current = set point × (1 + gain error) + offset.
  double supply_gain_error_relative = 2e-4;
  double supply_offset_error_A = 0;
  double coil_resistance_error_relative = 0.01;  // the real coil differs from the configured resistance
  double coil_inductance_H = 0.007;              // for axes whose configuration gives none
  double readback_noise_counts = 0.5;            // σ of the supplies' V/I read-back noise, in register counts
  double reference_noise_uT = 0.005;             // σ of the ideal reference magnetometer, per axis

  // The simulated cage exactly as configured: no matrix, ambient, supply or coil deviations, no drift, no
  // read-back noise (for checking the maths to the register step).
  [[nodiscard]] static SimParameters exact();
  // Reads a [cage] section; unknown keys are refused.
  [[nodiscard]] static SimParameters from_section(const TomlSection& section);
};

}  // namespace hh::cage::sim
