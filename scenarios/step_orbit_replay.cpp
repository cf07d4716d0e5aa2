// SPDX-License-Identifier: MIT
// `kind = "orbit_replay"`: the main field along an orbit (Kepler elements or a TLE through SGP4) in the body
// frame, one set point per orbit step, played back faster than real time.
#include <cmath>

#include <fmt/format.h>

#include "common/errors.hpp"
#include "scenarios/model_time.hpp"
#include "scenarios/orbit.hpp"
#include "scenarios/orbit_toml.hpp"
#include "scenarios/scenario_steps.hpp"

namespace hh::scenarios {

void expand_orbit_replay(const StepContext& c) {
  const TomlSection& s = c.step;
  const StepTiming& t = c.timing;
  const OrbitSpec spec = parse_orbit_spec(s.section("orbit"));
  const OrbitSampling sampling = parse_orbit_sampling(s);
  const OrbitPropagator propagator = spec.propagator();
  const ModelTime start = s.has("start") ? parse_time_key(s, "start") : propagator.epoch();
  // Each orbit point lasts the playback step (below): counted before the orbit is propagated.
  c.reserve("duration_s", static_cast<double>(sampling.point_count()), sampling.playback_step_s);
  std::vector<OrbitFieldSample> orbit;
  try {
    orbit = generate_orbit_field(propagator, spec.attitude, c.models.get(), start, sampling.duration_s,
                                 sampling.step_s, Extrapolation::refuse, spec.polar_motion);
  } catch (const InputError& e) {
    s.fail("orbit", e.what());
  }
  // Each orbit point lasts exactly the playback step: settle, then dwell for the rest of it, so the time
  // compression is step_s / playback_step_s.
  StepTiming ot = t;
  ot.dwell_s = sampling.playback_step_s - t.settle_s;
  if (!(ot.dwell_s > 0))
    s.fail("settle_s",
           fmt::format("{} s leaves no dwell within playback_step_s = {} s", t.settle_s, sampling.playback_step_s));
  if (!s.has("samples") && !c.campaign.defaults.samples)
    ot.samples = std::max(1, static_cast<int>(std::floor(ot.dwell_s * c.sample_rate_Hz + 1e-9)));
  for (const auto& p : orbit) {
    PlannedSetpoint sp = c.planned(SetpointRole::orbit, p.field_body_uT, ot);
    sp.orbit_t_s = p.t_s;
    c.out.push_back(sp);
  }
}

}  // namespace hh::scenarios
