// SPDX-License-Identifier: MIT
// The budget's honesty over many simulated campaigns: the true cage is drawn, per random seed, from the
// stated uncertainty, the chip reads the true field, and the vector fit sees only the configured cage. The
// reported total σ must describe the scatter of the estimates about the chip's own calibration; the
// statistical σ alone must not.
#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "metrology/budget.hpp"
#include "synthetic_campaign.hpp"

using namespace hh::metrology;
using hh::metrology::test::make_campaign;
using hh::metrology::test::vector_fit_function;

TEST_CASE("over 150 seeded campaigns the total σ is honest for the 12 vector parameters") {
  CageUncertainty u;
  u.coil_matrix_covariance = coil_covariance_relative(hh::metrology::test::configured_coil_matrix(), 1e-3);
  u.ambient_sigma_uT = {0.3, 0.2, 0.4};
  u.current_gain_sigma = Eigen::Vector3d::Constant(3e-4);
  u.current_offset_sigma_A = Eigen::Vector3d::Constant(1e-3);
  u.current_resolution_sigma_A = Eigen::Vector3d::Constant(1e-3 / std::sqrt(12.0));
  u.drift_sigma_uT = Eigen::Vector3d::Constant(0.02);
  u.coil_temperature_scale_sigma = 4e-5;

  constexpr int kSeeds = 150;
  Vector12d sum_z2_total = Vector12d::Zero(), sum_z2_noise = Vector12d::Zero(), sum_z = Vector12d::Zero();
  const FitFunction fit = vector_fit_function();
  for (int seed = 1; seed <= kSeeds; ++seed) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
    const auto c = make_campaign(rng, u, {.directions = 30});
    const Budget b = propagate_budget(fit, c.points, u);
    const Budget noise_only = restrict_budget(b, {"noise"});
    const Vector12d error = pack(b.estimate) - pack(c.chip);
    const Vector12d z_total = error.cwiseQuotient(b.total_covariance.diagonal().cwiseSqrt());
    const Vector12d z_noise = error.cwiseQuotient(noise_only.total_covariance.diagonal().cwiseSqrt());
    sum_z2_total += z_total.cwiseAbs2();
    sum_z2_noise += z_noise.cwiseAbs2();
    sum_z += z_total;
  }
  const Vector12d rms_total = (sum_z2_total / kSeeds).cwiseSqrt();
  const Vector12d rms_noise = (sum_z2_noise / kSeeds).cwiseSqrt();
  const Vector12d mean_z = sum_z / kSeeds;
  for (int k = 0; k < 12; ++k) {
    INFO("parameter " << k << ": RMS z " << rms_total[k] << " with the total σ, " << rms_noise[k]
                      << " with the statistical σ alone; mean z " << mean_z[k]);
    CHECK(rms_total[k] >= 0.8);
    CHECK(rms_total[k] <= 1.25);
    CHECK(std::abs(mean_z[k]) < 3.0 * rms_total[k] / std::sqrt(kSeeds));
    CHECK(rms_noise[k] > 5.0);
  }
}
