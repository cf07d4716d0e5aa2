// SPDX-License-Identifier: MIT
#include "analysis/sensor_samples.hpp"

#include <algorithm>

#include "analysis/drift.hpp"
#include "common/sample_flags.hpp"

namespace hh::analysis {
namespace {

using store::SetpointRole;

Eigen::Vector3d vec(const store::Vec3& v) { return {v[0], v[1], v[2]}; }

calib::Samples to_matrix(const std::vector<Eigen::Vector3d>& v) {
  calib::Samples m(3, static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = v[i];
  return m;
}

bool has_role(const store::SetpointRecord* p, SetpointRole role) { return p && p->role == role; }

void count_flags(FlaggedCounts& c, std::uint32_t flags) {
  ++c.total;
  if (flags & kSampleSaturated) ++c.saturated;
  if (flags & kSampleStale) ++c.stale;
  if (flags & kSampleFrozen) ++c.frozen;
}

}  // namespace

SensorSamples sort_samples(const std::vector<store::SampleRecord>& samples, const RunRecord& run,
                           const std::map<int, Eigen::Vector3d>& commanded, bool correct_drift) {
  SensorSamples d;
  // The ambient checks: mean reading per check, and whether they agree within their noise.
  std::map<int, std::vector<Eigen::Vector3d>> ambient;
  for (const auto& s : samples)
    if (s.flags == 0 && has_role(run.setpoint(s.setpoint), SetpointRole::ambient))
      ambient[s.setpoint].push_back(vec(s.field_uT));
  for (const auto& [index, raws] : ambient) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const auto& r : raws) m += r / static_cast<double>(raws.size());
    d.ambient_raw[index] = m;
  }
  d.drift_p = drift_significance(ambient);
  // Corrected only when the checks show a drift beyond their noise: otherwise a correction adds noise.
  DriftModel drift;
  if (correct_drift && d.drift_p && *d.drift_p < kDriftSignificance) {
    std::vector<std::pair<double, Eigen::Vector3d>> checks;
    for (const auto& [index, raw] : d.ambient_raw) {
      const auto* p = run.setpoint(index);
      checks.emplace_back(0.5 * (p->t_start_s + p->t_end_s), raw);
    }
    drift = DriftModel(std::move(checks));
  }
  if (drift.active()) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::size_t count = 0;
    for (const auto& s : samples)
      if (s.flags == 0 && has_role(run.setpoint(s.setpoint), SetpointRole::fit)) {
        sum += drift.at(s.t_s);
        ++count;
      }
    if (count) drift.set_reference(sum / static_cast<double>(count));
    d.drift_degree = drift.degree();
  }

  std::vector<Eigen::Vector3d> fr, fc, hr, hc;
  std::vector<double> fm;
  for (const auto& s : samples) {
    ++d.n;
    if (s.flags != 0) {
      count_flags(d.flagged, s.flags);
      continue;
    }
    const auto* p = run.setpoint(s.setpoint);
    if (!p) continue;
    Eigen::Vector3d raw = vec(s.field_uT);
    const auto override_cmd = commanded.find(s.setpoint);
    const Eigen::Vector3d cmd = override_cmd != commanded.end() ? override_cmd->second : vec(p->commanded_uT);
    if (p->role != SetpointRole::ambient && drift.active()) {
      const Eigen::Vector3d c = drift.at(s.t_s);
      d.drift_correction_max_uT = std::max(d.drift_correction_max_uT, c.norm());
      raw -= c;
    }
    d.raw_by_setpoint[s.setpoint].push_back(raw);
    d.t_by_setpoint[s.setpoint].push_back(s.t_s);
    if (p->role == SetpointRole::fit) {
      fr.push_back(raw);
      fc.push_back(cmd);
      const auto reference = run.reference.find(s.setpoint);
      fm.push_back(reference != run.reference.end() ? reference->second.magnitude_uT : cmd.norm());
    } else if (p->role == SetpointRole::holdout) {
      hr.push_back(raw);
      hc.push_back(cmd);
      d.hold_setpoint.push_back(s.setpoint);
    }
  }
  d.fit_raw = to_matrix(fr);
  d.fit_cmd = to_matrix(fc);
  d.fit_mag = Eigen::Map<const Eigen::VectorXd>(fm.data(), static_cast<Eigen::Index>(fm.size()));
  d.hold_raw = to_matrix(hr);
  d.hold_cmd = to_matrix(hc);
  return d;
}

}  // namespace hh::analysis
