// SPDX-License-Identifier: MIT
#include "runner/characterize_cage_scalar.hpp"

#include "cage/cage.hpp"
#include "cage/sim/simulated_cage.hpp"
#include "common/clock.hpp"
#include "common/errors.hpp"
#include "common/toml_config.hpp"
#include "runner/campaign_sim_config.hpp"
#include "sensors/scalar_reference.hpp"

namespace hh::runner {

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

  result.fit = cage::fit_scalar_coil_model(result.points, config.coil_matrix_uT_per_A);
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
