// SPDX-License-Identifier: MIT
#include "runner/campaign_reference.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "common/errors.hpp"
#include "runner/rig.hpp"

namespace hh::runner {

void DwellInstants::start(double t_start_s, double t_end_s, int readings) {
  t0_ = t_start_s;
  t1_ = t_end_s;
  n_ = std::max(1, readings);
  k_ = 0;
}

double DwellInstants::spacing_s() const { return (t1_ - t0_) / n_; }

double DwellInstants::next() {
  const double t = t0_ + (t1_ - t0_) * (k_ + 0.5) / n_;
  k_ = (k_ + 1) % n_;
  return t;
}

sensors::ScalarReferenceSpec campaign_reference_spec(const scenarios::ReferencePlan& plan, bool sim) {
  sensors::ScalarReferenceSpec spec;
  try {
    spec = sensors::parse_scalar_reference_spec(plan.connection);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", plan.where, e.what()));
  }
  if (!sim && spec.kind == sensors::ScalarReferenceSpec::Kind::sim)
    throw InputError(
        fmt::format("{}: '{}' is a simulated reference: it needs --sim (in the lab give "
                    "serial:DEVICE?...)",
                    plan.where, plan.connection));
  return spec;
}

std::unique_ptr<CampaignReference> open_campaign_reference(const scenarios::ReferencePlan& plan, bool sim,
                                                           std::uint64_t seed, Rig& rig,
                                                           const ReferenceFactory& factory) {
  sensors::ScalarReferenceSpec spec = campaign_reference_spec(plan, sim);
  auto out = std::make_unique<CampaignReference>();
  out->plan = plan;
  out->connection = plan.connection;
  std::function<Eigen::Vector3d()> true_field;
  if (sim) {
    if (spec.kind == sensors::ScalarReferenceSpec::Kind::serial) {
      // The lab's instrument in simulation: its stated σ becomes the simulated noise.
      out->connection = fmt::format("sim?noise_nT={}", spec.sigma_uT * 1e3);
      spec.kind = sensors::ScalarReferenceSpec::Kind::sim;
      spec.seed = 1;
    }
    spec.seed += 7919 * seed;  // the instrument's noise follows the run's seed, as the chips' do
    CampaignReference* r = out.get();
    true_field = [r, &rig] {
      // A precession or Overhauser reading counts over a window (about 0.2 s); integrating the field over it
      // averages 50 and 60 Hz pickup out (40 instants 5 ms apart span whole periods of both).
      const double t = r->instants.next(), w = std::min(0.2, r->instants.spacing_s());
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      constexpr int m = 40;
      for (int k = 0; k < m; ++k) sum += rig.true_field_uT(t + w * ((k + 0.5) / m - 0.5));
      return Eigen::Vector3d(sum / m);
    };
  }
  out->instrument = factory ? factory(spec, true_field) : sensors::make_scalar_reference(spec, true_field);
  return out;
}

store::ReferenceRecord read_reference(CampaignReference& reference, int setpoint, double t_start_s, double t_end_s,
                                      double now_s) {
  const int n = reference.plan.readings;
  reference.instants.start(t_start_s, t_end_s, n);
  double sum = 0, sum2 = 0;
  for (int k = 0; k < n; ++k) {
    const double v = reference.instrument->read_magnitude_uT();
    if (!std::isfinite(v) || !(v > 0))
      throw HardwareError(fmt::format("{}: reading {} µT at set point {} is not a field magnitude",
                                      reference.instrument->name(), v, setpoint));
    sum += v;
    sum2 += v * v;
  }
  store::ReferenceRecord r;
  r.setpoint = setpoint;
  r.t_s = now_s;
  r.readings = n;
  r.magnitude_uT = sum / n;
  double spread = 0;
  if (n > 1) {
    spread = std::sqrt(std::max(0.0, (sum2 - sum * sum / n) / (n - 1)));
    r.scatter_uT = spread;
  }
  r.sigma_uT = std::max(reference.instrument->stated_sigma_uT(), spread) / std::sqrt(static_cast<double>(n));
  return r;
}

}  // namespace hh::runner
