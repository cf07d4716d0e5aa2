// SPDX-License-Identifier: MIT
#include "runner/characterize_cage.hpp"

#include <memory>

#include <Eigen/LU>
#include <fmt/format.h>

#include "cage/sim/ideal_reference.hpp"
#include "cage/sim/simulated_cage.hpp"
#include "common/clock.hpp"
#include "common/errors.hpp"
#include "runner/campaign_sim_config.hpp"
#include "runner/magnetometer_reference.hpp"
#include "runner/rig.hpp"
#include "store/sim_truth.hpp"

namespace hh::runner {
namespace {

// A magnetometer reference: the same rig as a campaign's (the cage's supplies and the sensor on its bus, real
// or simulated), the sensor's readings mapped into the cage frame by an independent calibration.
CharacterizeResult characterize_with_sensor(const CharacterizeRequest& o, cage::EventSink sink,
                                            const cage::CharacterizationProgress& progress) {
  RigSpec spec;
  spec.cage = o.cage;
  spec.bus = o.bus;
  scenarios::SensorPlan plan;
  const SensorKind sensor = *o.sensor;
  const std::string name = to_string(sensor);
  plan.sensor = sensor;
  plan.address = sensor == SensorKind::rm3100 ? 0x20 : 0x30;
  spec.sensors.push_back(sensor_settings(plan));
  spec.requested_by = "--reference " + name;
  std::unique_ptr<Rig> rig;
  if (o.sim) {
    SimOptions sim;
    sim.config = o.sim_profile ? load_sim_profile(*o.sim_profile) : load_campaign_sim_config(o.sim_config);
    if (o.seed) sim.seed = *o.seed;
    rig = Rig::simulated(spec, sim, std::move(sink));
  } else {
    if (!o.sensor_calibration)
      throw InputError("--reference-calibration truth: only a simulated sensor (--sim) has a known truth");
    if (o.sim_config || o.sim_profile)
      throw InputError("--sim-config and --sim-profile describe a simulation: they need --sim");
    rig = Rig::lab(spec, std::move(sink));
  }
  ReferenceCalibration calibration;
  if (!o.sensor_calibration) {
    // What a certified reference with a known mounting gives: the chip's own K and b, inverted.
    const store::SimTruth sim_truth = rig->truth();
    const store::SensorTruth* chip = sim_truth.sensor(name);
    if (!chip) throw InputError(fmt::format("--reference {}: the simulation has no such sensor", name));
    const store::IdealCalibration ideal = store::ideal_calibration(chip->K, chip->b_uT);
    calibration.Kc = ideal.Kc;
    calibration.bc = ideal.bc;
    calibration.source = "the simulator's truth";
  } else {
    calibration = load_reference_calibration(*o.sensor_calibration, name);
  }
  MagnetometerReference reference(*rig->sensors().at(name), calibration);
  CharacterizeResult result;
  result.reference_name = reference.name();
  result.points = cage::run_characterization(rig->cage(), reference, o.options, progress);
  if (const auto* sim = rig->simulated_cage()) result.truth = sim->truth();
  result.end_time_s = rig->clock().now_s();
  return result;
}

// The simulated cage in-process, in virtual time: fast, and its truth is known.
CharacterizeResult characterize_with_ideal_reference(const CharacterizeRequest& o, cage::EventSink sink,
                                                     const cage::CharacterizationProgress& progress) {
  VirtualClock clock;
  cage::sim::SimParameters params = o.sim_profile ? load_sim_cage_parameters(std::string_view(*o.sim_profile))
                                                  : load_sim_cage_parameters(o.sim_config);
  if (o.seed) params.seed = *o.seed;
  cage::sim::SimulatedCage sim(o.cage, params, clock);
  cage::sim::IdealReference reference(sim, clock, params.reference_noise_uT, params.seed + 17);
  CharacterizeResult result;
  {
    cage::Cage cage(sim.client_config(o.cage), clock, std::move(sink));
    result.points = cage::run_characterization(cage, reference, o.options, progress);
  }
  result.reference_name = reference.name();
  result.truth = sim.truth();
  result.end_time_s = clock.now_s();
  return result;
}

}  // namespace

CharacterizeResult characterize_cage(const CharacterizeRequest& request, cage::EventSink sink,
                                     const cage::CharacterizationProgress& progress) {
  CharacterizeResult result = request.sensor ? characterize_with_sensor(request, std::move(sink), progress)
                                             : characterize_with_ideal_reference(request, std::move(sink), progress);
  result.fit = cage::fit_coil_model(result.points);
  return result;
}

FitErrors fit_errors(const cage::CoilModelFit& fit, const cage::sim::SimTruth& t, double t_s) {
  // What the fit can recover: the coil matrix as seen through each supply's gain error, and the ambient now.
  Eigen::Matrix3d seen = t.coil_matrix_uT_per_A;
  for (int j = 0; j < 3; ++j) seen.col(j) *= t.supplies[static_cast<std::size_t>(j)].gain;
  return {(fit.matrix_uT_per_A - seen).cwiseAbs().maxCoeff(),
          (fit.ambient_uT - t.ambient_uT(t_s)).cwiseAbs().maxCoeff()};
}

}  // namespace hh::runner
