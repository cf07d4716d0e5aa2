// SPDX-License-Identifier: MIT
#include "analysis/scoring.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "analysis/calibrations.hpp"
#include "analysis/drift.hpp"

namespace hh::analysis {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

Eigen::Vector3d vec(const store::Vec3& v) { return {v[0], v[1], v[2]}; }

Eigen::Vector3d mean_of(const std::vector<Eigen::Vector3d>& v) {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (const auto& x : v) s += x;
  return v.empty() ? s : Eigen::Vector3d(s / static_cast<double>(v.size()));
}

}  // namespace

ModelScores score(const ModelCalibration& m, const calib::Samples& raw, const calib::Samples& cmd) {
  std::vector<double> mag, vecerr, ang;
  const calib::Samples h = apply(m, raw);
  for (Eigen::Index i = 0; i < raw.cols(); ++i) {
    const Eigen::Vector3d a = h.col(i), b = cmd.col(i);
    mag.push_back(a.norm() - b.norm());
    vecerr.push_back((a - b).norm());
    if (b.norm() > 0 && a.norm() > 0)
      ang.push_back(std::acos(std::clamp(a.dot(b) / (a.norm() * b.norm()), -1.0, 1.0)) * kRadToDeg);
  }
  return {error_stats(mag), error_stats(vecerr), error_stats(ang)};
}

std::map<int, Eigen::Vector3d> score_setpoints(SensorAnalysis& a, const SensorSamples& d, const RunRecord& run) {
  std::map<int, Eigen::Vector3d> holdout_means;
  const ModelCalibration* v = a.model(Model::vector);
  if (!v || !v->ok) return holdout_means;
  for (const auto& [index, raw] : d.ambient_raw)
    a.drift.ambient_track.emplace_back(run.setpoint(index)->t_start_s, v->Kc * raw + v->bc);
  for (const auto& [index, raws] : d.raw_by_setpoint) {
    const auto& p = *run.setpoint(index);
    const Eigen::Vector3d h = v->Kc * mean_of(raws) + v->bc;
    if (p.step_kind == store::StepKind::orbit_replay)
      a.orbit.push_back({p.orbit_t_s.value_or(p.t_start_s), vec(p.commanded_uT), h});
    if (p.role == store::SetpointRole::holdout) {
      a.residual_per_setpoint.emplace_back(index, (h - vec(p.commanded_uT)).norm());
      holdout_means[index] = h;
    }
  }
  const DriftSummary drift = summarise_drift(a.drift.ambient_track);
  a.drift.max_uT = drift.max_uT;
  a.drift.rate_uT_per_h = drift.rate_uT_per_h;
  if (!a.orbit.empty()) {
    std::vector<double> e;
    for (const auto& o : a.orbit) e.push_back((o.measured_uT - o.commanded_uT).norm());
    a.orbit_error_uT = error_stats(e);
  }
  return holdout_means;
}

std::optional<ErrorStats> compare_sensors(
    const std::map<std::string, std::map<int, Eigen::Vector3d>>& holdout_means) {
  if (holdout_means.size() != 2) return std::nullopt;
  const auto& a = holdout_means.begin()->second;
  const auto& b = std::next(holdout_means.begin())->second;
  std::vector<double> diff;
  for (const auto& [index, h] : a)
    if (const auto it = b.find(index); it != b.end()) diff.push_back((h - it->second).norm());
  if (diff.empty()) return std::nullopt;
  return error_stats(diff);
}

}  // namespace hh::analysis
