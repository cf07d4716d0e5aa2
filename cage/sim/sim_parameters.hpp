// SPDX-License-Identifier: MIT
#pragma once
// What the simulated cage does differently from its configuration: the truth the harness must discover.
// Read from the [cage] section of a simulation config file (the same --sim-config file holds the sensors'
// sections); every key has a default, so an absent section gives the default simulation.
#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "cage/sim/coil_field.hpp"
#include "common/toml_config.hpp"

namespace hh::cage::sim {

struct SimParameters {
  std::uint64_t seed = 1;
  // The cage's drawn static truth (coil matrix, supplies' gain, offset and resistance, drift phases, and the
  // draws from a stated [uncertainty]) from this seed instead of `seed` (--seed): one cage in runs of different
  // --seed, as the same cage calibrates a sensor before and after a test. The run's events (ambient steps,
  // mains phase, read-back errors, a tilt drawn without a statement) still follow `seed`.
  std::optional<std::uint64_t> truth_seed;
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

  // Every effect below is off by default (the defaults above are the simulation of the `ideal` profile);
  // scenarios/sim/*.toml and docs/simulation.md give each one's unit and source.
  double ambient_sigma_uT = 0;  // stated σ of the configured ambient, per component: drawn per seed
  // Draw the true coil matrix (per element), ambient and supply gain/offset from the cage configuration's own
  // [uncertainty] table instead of the figures above, when the cage states one: a stated uncertainty is then
  // honest in simulation by construction (truth_scale still mis-states it on purpose).
  bool draw_from_stated_uncertainty = false;
  // The true matrix's columns scaled by these (a cage whose stated constants are wrong on purpose).
  Eigen::Vector3d truth_scale = Eigen::Vector3d::Ones();
  double coil_nonorthogonality_sigma_deg = 0;  // each pair's axis tilted by N(0, σ) in both directions
  std::optional<CoilPairLayout> geometry;      // none: a homogeneous field (every sensor sees the centre)
  // A further offset, N(0, σ) per supply, that only the negative polarity carries (relay contacts, a bipolar
  // supply's zero crossing).
  double supply_polarity_offset_error_A = 0;
  double supply_ripple_A = 0;  // amplitude of the coil current's ripple, at supply_ripple_hz
  double supply_ripple_hz = 100;
  double supply_noise_A = 0;                // σ of the coil current's noise, white over 0.1 ms bins
  double readback_gain_error_relative = 0;  // σ: the read-back's own gain error against the true current
  double readback_offset_error_A = 0;       // σ: and offset
  double eddy_fraction = 0;                 // eddy-current field after a step, as a fraction of the step
  double eddy_tau_s = 0.05;                 // its decay time
  double ambient_random_walk_uT_per_sqrt_h = 0;
  double ambient_step_rate_per_h = 0;
  double ambient_step_uT = 0;          // σ per component of each step
  double ambient_step_horizon_h = 48;  // steps are drawn up to this long after the start
  double mains_pickup_uT = 0;          // amplitude per component of the mains-frequency field
  double mains_hz = 50;

  // The simulated cage exactly as configured: no matrix, ambient, supply or coil deviations, no drift, no
  // read-back noise (for checking the maths to the register step).
  [[nodiscard]] static SimParameters exact();
  // Reads a [cage] section; unknown keys are refused.
  [[nodiscard]] static SimParameters from_section(const TomlSection& section);
};

}  // namespace hh::cage::sim
