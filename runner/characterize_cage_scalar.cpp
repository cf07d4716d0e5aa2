// SPDX-License-Identifier: MIT
#include "runner/characterize_cage_scalar.hpp"

#include <cmath>
#include <numbers>

#include "cage/cage.hpp"
#include "cage/sim/simulated_cage.hpp"
#include "calib/chi_square.hpp"
#include "calib/errors.hpp"
#include "calib/joint_fit.hpp"
#include "common/clock.hpp"
#include "common/errors.hpp"
#include "common/toml_config.hpp"
#include "runner/campaign_sim_config.hpp"
#include "sensors/scalar_reference.hpp"

namespace hh::runner {

cage::ScalarCoilFit joint_scalar_coil_fit(const std::vector<cage::ScalarPoint>& points,
                                          const cage::CageConfig& config, int* drift_degree) {
  std::vector<calib::JointSetpoint> setpoints;
  for (std::size_t k = 0; k < points.size(); ++k) {
    calib::JointSetpoint s;
    s.t_s = static_cast<double>(k);  // the points follow at one cadence: their order is the drift's time
    s.currents_A = points[k].currents_A;
    s.reference_uT = points[k].magnitude_uT;
    s.reference_sigma_uT = points[k].sigma_uT;
    setpoints.push_back(s);
  }
  calib::JointOptions o;
  o.configured_coil_matrix_uT_per_A = config.coil_matrix_uT_per_A;
  o.configured_ambient_uT = config.ambient_uT();
  // The orientation of the whole is the configured one's and no part of the new statement (the coil matrix
  // covariance left zero), as the linear |B|² fit had it: the cage file states what |B| measured.
  calib::JointResult j;
  try {
    j = calib::fit_joint(setpoints, {}, o);
  } catch (const calib::CalibrationRefused& e) {
    throw InputError(std::string("scalar characterisation: ") + e.what());
  }
  const calib::JointCageResult& c = j.cage;
  if (drift_degree) *drift_degree = c.drift_degree;
  constexpr double rad_per_arcsec = std::numbers::pi / (180.0 * 3600.0);
  cage::ScalarCoilFit f;
  f.geometry.coil_constant_uT_per_A = c.shape.coil_constant_uT_per_A;
  f.geometry.orthogonality_rad = c.shape.orthogonality_arcsec * rad_per_arcsec;
  Eigen::Matrix<double, 6, 6> to_rad = Eigen::Matrix<double, 6, 6>::Identity();
  for (int q = 3; q < 6; ++q) to_rad(q, q) = rad_per_arcsec;
  f.geometry_covariance = to_rad * c.shape_covariance.total * to_rad;
  const Eigen::Matrix<double, 6, 1> sd = f.geometry_covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  f.coil_constant_sigma_uT_per_A = sd.head<3>();
  f.orthogonality_sigma_rad = sd.tail<3>();
  f.matrix_uT_per_A = c.coil_matrix_uT_per_A;
  f.ambient_uT = c.ambient_uT;
  f.model_covariance = c.model_covariance;
  f.points = static_cast<int>(points.size());
  f.dof = static_cast<int>(std::lround(j.dof));
  // χ² of |B| against the readings' own σ; the covariance rests on the noise model instead (a scatter beyond
  // the readings' σ widens it), so scale_applied is that χ² per degree of freedom where it exceeds 1.
  f.chi2 = c.reference_chi2_per_dof * j.dof;
  f.chi2_p = f.dof > 0 ? calib::chi_square_upper_tail(f.chi2, j.dof) : 1.0;
  f.scale_applied = std::max(1.0, c.reference_chi2_per_dof);
  double ss = 0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Eigen::Vector3d B = c.coil_matrix_uT_per_A * points[k].currents_A + c.ambient_at(setpoints[k].t_s);
    ss += std::pow(B.norm() - points[k].magnitude_uT, 2);
  }
  f.residual_rms_nT = points.empty() ? 0.0 : 1e3 * std::sqrt(ss / static_cast<double>(points.size()));
  return f;
}

ScalarCharacterizeResult characterize_cage_scalar(const ScalarCharacterizeRequest& r, cage::EventSink sink,
                                                  const cage::ScalarProgress& progress) {
  sensors::ScalarReferenceSpec spec = sensors::parse_scalar_reference_spec(r.spec);
  const bool sim = spec.kind == sensors::ScalarReferenceSpec::Kind::sim;
  if (!sim && (r.sim_config || r.sim_profile || r.seed))
    throw InputError(
        "--sim-config, --sim-profile and --seed are for a simulated scalar reference (--reference scalar:sim)");
  const cage::CageConfig& config = r.cage;

  ScalarCharacterizeResult result;
  auto measure = [&](cage::Cage& cage, sensors::ScalarReference& reference) {
    result.reference_name = reference.name();
    cage::ScalarSampler sampler;
    sampler.name = result.reference_name;
    sampler.sigma_uT = reference.stated_sigma_uT();
    sampler.read_uT = [&] { return reference.read_magnitude_uT(); };
    sampler.discard_pending = [&] { reference.discard_pending(); };
    sampler.expect_uT = [&](double magnitude_uT) { reference.expect_magnitude_uT(magnitude_uT); };
    result.points = cage::run_scalar_characterization(cage, sampler, r.samples, r.current_fraction, progress);
  };
  if (sim) {
    // The simulated cage in-process, in virtual time; the instrument reads the true field once a second.
    VirtualClock clock;
    cage::sim::SimParameters params;
    if (r.sim_profile)
      params = load_sim_cage_parameters(std::string_view(*r.sim_profile));
    else if (r.sim_config)
      if (const auto section = TomlDocument::load(*r.sim_config).root().optional_section("cage"))
        params = cage::sim::SimParameters::from_section(*section);
    if (r.seed) params.seed = *r.seed;
    spec.seed += 7919 * params.seed;  // the instrument's noise follows the simulation's seed
    cage::sim::SimulatedCage simulated(config, params, clock);
    auto reference = sensors::make_scalar_reference(spec, [&] {
      clock.sleep_s(1.0);
      return simulated.true_field_uT(clock.now_s());
    });
    {
      cage::Cage cage(simulated.client_config(config), clock, std::move(sink));
      measure(cage, *reference);
    }
    result.truth = simulated.truth();
  } else {
    auto reference = sensors::make_scalar_reference(spec);  // the port opened before anything is energised
    SteadyClock clock;
    cage::Cage cage(config, clock, std::move(sink));
    measure(cage, *reference);
  }

  result.fit = joint_scalar_coil_fit(result.points, config, &result.drift_degree);
  std::vector<cage::ScalarObservation> observations;
  for (const auto& p : result.points) {
    cage::ScalarObservation o;
    o.currents_A = p.currents_A;
    o.commanded_field_uT = config.coil_matrix_uT_per_A * p.currents_A + config.ambient_uT();
    o.reference_magnitude_uT = p.magnitude_uT;
    o.reference_sigma_uT = p.sigma_uT;
    observations.push_back(o);
  }
  result.consistency = cage::check_cage_consistency(config, observations);
  return result;
}

}  // namespace hh::runner
