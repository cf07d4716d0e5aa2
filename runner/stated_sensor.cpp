// SPDX-License-Identifier: MIT
#include "runner/stated_sensor.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "common/errors.hpp"
#include "sensors/mmc5983_registers.hpp"
#include "sensors/rm3100_registers.hpp"

namespace hh::runner {
namespace {

// The configured chip, or the population's mean where a seed draws it (sensors/sim/sensor_physics.cpp,
// draw_chip: rotation and shape about the identity, hard iron about its mean).
void nominal_chip(const sensors::sim::MountingParams& m, const sensors::sim::PopulationSpread& p, StatedSensor& s) {
  Eigen::Matrix3d R = m.sensor_from_cage, S = m.soft_iron;
  Eigen::Vector3d h = m.hard_iron_uT;
  if (p.mounting_sigma_deg > 0) R.setIdentity();
  if (p.sensitivity_sigma_relative > 0 || p.cross_axis_sigma > 0 || p.nonorthogonality_sigma_deg > 0) S.setIdentity();
  if (p.hard_iron_sigma_uT.maxCoeff() > 0 || p.hard_iron_mean_uT.cwiseAbs().maxCoeff() > 0) h = p.hard_iron_mean_uT;
  s.K = S * R;
  s.b_uT = h;
}

}  // namespace

std::vector<StatedSensor> stated_sensors(const scenarios::Scenario& scenario, const CampaignSimConfig& config) {
  std::vector<StatedSensor> out;
  for (const scenarios::SensorPlan& plan : scenario.sensors) {
    StatedSensor& s = out.emplace_back();
    s.name = std::string(to_string(plan.sensor));
    auto absent = [&] {
      return InputError(
          fmt::format("{}: the scenario reads the {}, which the simulation configuration '{}' says is "
                      "not present",
                      scenario.file.string(), s.name, config.file.empty() ? "(defaults)" : config.file));
    };
    switch (plan.sensor) {
      case SensorKind::rm3100: {
        if (!config.sensors.rm3100) throw absent();
        const auto& p = *config.sensors.rm3100;
        const auto cc = static_cast<std::uint16_t>(std::max(1, plan.cycle_count));
        // White noise × √(200/CC) (sensors/sim/rm3100_model.cpp) and the count's quantisation, LSB²/12.
        const double white = p.noise_nT_at_cc200 * 1e-3 * std::sqrt(200.0 / cc);
        const double lsb = 1.0 / sensors::rm3100::gain_counts_per_uT(cc);
        s.noise_sigma_uT.setConstant(std::sqrt(white * white + lsb * lsb / 12));
        nominal_chip(p.mounting, p.population, s);
        break;
      }
      case SensorKind::mmc5983: {
        if (!config.sensors.mmc5983) throw absent();
        const auto& p = *config.sensors.mmc5983;
        // White noise × √(BW/100 Hz) (sensors/sim/mmc5983_model.cpp); a SET/RESET sample is the half-difference
        // of two readings, each quantised: √2 less of both.
        const double white = p.noise_nT_at_100Hz * 1e-3 * std::sqrt(plan.bandwidth_Hz / 100.0);
        const double lsb = 1.0 / sensors::mmc5983::counts_per_uT;
        const double var = (white * white + lsb * lsb / 12) / (plan.set_reset ? 2.0 : 1.0);
        s.noise_sigma_uT.setConstant(std::sqrt(var));
        nominal_chip(p.mounting, p.population, s);
        break;
      }
    }
  }
  return out;
}

}  // namespace hh::runner
