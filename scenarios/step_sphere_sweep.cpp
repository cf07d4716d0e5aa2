// SPDX-License-Identifier: MIT
// `kind = "sphere_sweep"`: directions on a Fibonacci lattice at one magnitude, some held out of the fit, in a
// low-slew order.
#include "common/errors.hpp"
#include "scenarios/orbit_toml.hpp"
#include "scenarios/scenario_steps.hpp"
#include "scenarios/sphere_sweep.hpp"

namespace hh::scenarios {
namespace {

// The magnitude of a sweep: `magnitude_uT = 50`, or `magnitude = "model"` with lat_deg, lon_deg, height_m and
// date: the main-field total intensity there and then.
double sweep_magnitude(const TomlSection& step, ModelCache& models) {
  if (step.has("magnitude_uT")) {
    if (step.has("magnitude")) step.fail("magnitude", "give either magnitude_uT or magnitude = \"model\", not both");
    return step.positive_number("magnitude_uT");
  }
  if (!step.has("magnitude")) step.fail("magnitude_uT", "is required (a number of µT, or magnitude = \"model\")");
  (void)step.choice("magnitude", {"model"});  // the only word accepted
  const double lat = step.number_in("lat_deg", -90, 90), lon = step.number_in("lon_deg", -180, 360);
  const double height = step.number_or("height_m", 0.0);
  const ModelTime t = parse_time_key(step, "date");
  try {
    return models.get().total_field_uT(lat, lon, height, t.decimal_year);
  } catch (const InputError& e) {
    step.fail("date", e.what());
  }
}

}  // namespace

void expand_sphere_sweep(const StepContext& c) {
  const TomlSection& s = c.step;
  const int n = static_cast<int>(s.integer_in("directions", 12, 100000));
  c.reserve("directions", n, c.timing.settle_s + c.timing.dwell_s);
  const double magnitude = sweep_magnitude(s, c.models);
  const double holdout = s.has("holdout") ? s.number_in("holdout", 0.0, 0.9) : c.campaign.default_holdout;
  // passes: how many times the sweep visits every region of the sphere (2: down through half, up through the other).
  const int passes = s.has("passes") ? static_cast<int>(s.integer_in("passes", 1, std::max(1, n / 6))) : 2;
  const auto dirs = fibonacci_lattice(n);
  const auto held = holdout_mask(n, holdout);
  for (int k : low_slew_order(dirs, passes))
    c.add(held[static_cast<std::size_t>(k)] ? SetpointRole::holdout : SetpointRole::fit,
          magnitude * dirs[static_cast<std::size_t>(k)]);
}

}  // namespace hh::scenarios
