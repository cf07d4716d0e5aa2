// SPDX-License-Identifier: MIT
#include "cage/sim/sim_parameters.hpp"

#include "common/eigen_toml.hpp"

namespace hh::cage::sim {

SimParameters SimParameters::exact() {
  SimParameters p;
  p.coil_matrix_error_relative = 0;
  p.ambient_offset_uT.setZero();
  p.ambient_drift_amplitude_uT = 0;
  p.supply_gain_error_relative = 0;
  p.coil_resistance_error_relative = 0;
  p.readback_noise_counts = 0;
  return p;
}

SimParameters SimParameters::from_section(const TomlSection& s) {
  SimParameters p;
  p.seed = static_cast<std::uint64_t>(s.has("seed") ? s.integer_in("seed", 0, INT64_MAX) : 1);
  if (s.has("truth_seed")) p.truth_seed = static_cast<std::uint64_t>(s.integer_in("truth_seed", 0, INT64_MAX));
  if (s.has("coil_matrix_error_relative"))
    p.coil_matrix_error_relative = s.number_in("coil_matrix_error_relative", 0, 0.5);
  if (s.has("true_coil_matrix_uT_per_A")) {
    const auto rows = s.vec3_list("true_coil_matrix_uT_per_A");
    if (rows.size() != 3) s.fail("true_coil_matrix_uT_per_A", "must be 3 rows of 3 numbers");
    Eigen::Matrix3d m;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m(r, c) = rows[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
    p.true_coil_matrix_uT_per_A = m;
    if (s.has("coil_matrix_error_relative"))
      s.fail("coil_matrix_error_relative", "give either it or true_coil_matrix_uT_per_A, not both");
  }
  if (s.has("ambient_offset_uT")) p.ambient_offset_uT = vector3_at(s, "ambient_offset_uT");
  if (s.has("lab_field_uT")) p.lab_field_uT = vector3_at(s, "lab_field_uT");
  if (s.has("ambient_drift_amplitude_uT"))
    p.ambient_drift_amplitude_uT = s.number_in("ambient_drift_amplitude_uT", 0, 100);
  if (s.has("ambient_drift_period_s")) p.ambient_drift_period_s = s.positive_number("ambient_drift_period_s");
  if (s.has("supply_gain_error_relative"))
    p.supply_gain_error_relative = s.number_in("supply_gain_error_relative", 0, 0.1);
  if (s.has("supply_offset_error_A")) p.supply_offset_error_A = s.number_in("supply_offset_error_A", 0, 1);
  if (s.has("coil_resistance_error_relative"))
    p.coil_resistance_error_relative = s.number_in("coil_resistance_error_relative", 0, 0.5);
  if (s.has("coil_inductance_H")) p.coil_inductance_H = s.positive_number("coil_inductance_H");
  if (s.has("readback_noise_counts")) p.readback_noise_counts = s.number_in("readback_noise_counts", 0, 1000);
  if (s.has("reference_noise_uT")) p.reference_noise_uT = s.number_in("reference_noise_uT", 0, 100);
  if (s.has("ambient_sigma_uT")) p.ambient_sigma_uT = s.number_in("ambient_sigma_uT", 0, 100);
  p.draw_from_stated_uncertainty = s.boolean_or("draw_from_stated_uncertainty", p.draw_from_stated_uncertainty);
  if (s.has("truth_scale")) {
    if (s.type_of("truth_scale") == "array")
      p.truth_scale = vector3_at(s, "truth_scale");
    else
      p.truth_scale.setConstant(s.number("truth_scale"));
    if (!(p.truth_scale.minCoeff() > 0.5 && p.truth_scale.maxCoeff() < 2))
      s.fail("truth_scale", "must be between 0.5 and 2 (a number, or [x, y, z])");
  }
  if (s.has("coil_nonorthogonality_sigma_deg"))
    p.coil_nonorthogonality_sigma_deg = s.number_in("coil_nonorthogonality_sigma_deg", 0, 10);
  if (s.has("coil_shape") || s.has("coil_size_m") || s.has("coil_spacing_m")) {
    if (!s.has("coil_size_m") || !s.has("coil_spacing_m"))
      s.fail(s.has("coil_size_m") ? "coil_size_m" : "coil_spacing_m",
             "coil geometry needs coil_size_m and coil_spacing_m (and coil_shape, default \"square\")");
    CoilPairLayout g;
    g.shape = s.has("coil_shape") && s.choice("coil_shape", {"square", "circular"}) == "circular"
                  ? CoilShape::circular
                  : CoilShape::square;
    g.size_m = vector3_at(s, "coil_size_m");
    g.spacing_m = vector3_at(s, "coil_spacing_m");
    if (!(g.size_m.minCoeff() > 0)) s.fail("coil_size_m", "sizes must be > 0 m");
    if (!(g.spacing_m.minCoeff() > 0)) s.fail("coil_spacing_m", "spacings must be > 0 m");
    p.geometry = g;
  }
  if (s.has("supply_polarity_offset_error_A"))
    p.supply_polarity_offset_error_A = s.number_in("supply_polarity_offset_error_A", 0, 1);
  if (s.has("supply_ripple_A")) p.supply_ripple_A = s.number_in("supply_ripple_A", 0, 1);
  if (s.has("supply_ripple_hz")) p.supply_ripple_hz = s.positive_number("supply_ripple_hz");
  if (s.has("supply_noise_A")) p.supply_noise_A = s.number_in("supply_noise_A", 0, 1);
  if (s.has("readback_gain_error_relative"))
    p.readback_gain_error_relative = s.number_in("readback_gain_error_relative", 0, 0.1);
  if (s.has("readback_offset_error_A")) p.readback_offset_error_A = s.number_in("readback_offset_error_A", 0, 1);
  if (s.has("eddy_fraction")) p.eddy_fraction = s.number_in("eddy_fraction", 0, 0.5);
  if (s.has("eddy_tau_s")) p.eddy_tau_s = s.number_in("eddy_tau_s", 1e-6, 100);
  if (s.has("ambient_random_walk_uT_per_sqrt_h"))
    p.ambient_random_walk_uT_per_sqrt_h = s.number_in("ambient_random_walk_uT_per_sqrt_h", 0, 100);
  if (s.has("ambient_step_rate_per_h")) p.ambient_step_rate_per_h = s.number_in("ambient_step_rate_per_h", 0, 3600);
  if (s.has("ambient_step_uT")) p.ambient_step_uT = s.number_in("ambient_step_uT", 0, 100);
  if (s.has("ambient_step_horizon_h")) p.ambient_step_horizon_h = s.number_in("ambient_step_horizon_h", 0, 1e4);
  if (s.has("mains_pickup_uT")) p.mains_pickup_uT = s.number_in("mains_pickup_uT", 0, 100);
  if (s.has("mains_hz")) p.mains_hz = s.number_in("mains_hz", 1, 1000);
  s.reject_unknown();
  return p;
}

}  // namespace hh::cage::sim
