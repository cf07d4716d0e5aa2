// SPDX-License-Identifier: MIT
#include "analysis/true_scores.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "analysis/calibrations.hpp"

namespace hh::analysis {

std::optional<TrueScores> true_scores(const ModelCalibration& m, const std::vector<store::SampleRecord>& samples,
                                      const RunRecord& run, const std::string& sensor) {
  if (!m.ok) return std::nullopt;
  std::vector<double> magnitude, vector, angle;
  std::size_t within = 0;
  const bool claimed = m.accuracy.has_value();
  const double U95 = claimed ? m.accuracy->vector_U95_uT : 0.0;
  for (const auto& s : samples) {
    const store::SetpointRecord* p = run.setpoint(s.setpoint);
    if (s.flags != 0 || !p || p->role != store::SetpointRole::holdout) continue;
    const store::Vec3* t = run.true_field_seen_by(sensor, s.setpoint);
    if (!t) continue;
    const Eigen::Vector3d B((*t)[0], (*t)[1], (*t)[2]);
    calib::Samples raw(3, 1);
    raw.col(0) << s.field_uT[0], s.field_uT[1], s.field_uT[2];
    const Eigen::Vector3d h = apply(m, raw).col(0);
    const double e = (h - B).norm();
    magnitude.push_back(h.norm() - B.norm());
    vector.push_back(e);
    angle.push_back(std::atan2(h.cross(B).norm(), h.dot(B)) * 180.0 / std::numbers::pi);
    if (claimed && e <= U95) ++within;
  }
  if (vector.empty()) return std::nullopt;
  TrueScores out;
  out.magnitude_uT = error_stats(magnitude);
  out.vector_uT = error_stats(vector);
  out.angle_deg = error_stats(angle);
  out.readings = vector.size();
  if (claimed) out.within_U95 = static_cast<double>(within) / static_cast<double>(vector.size());
  return out;
}

}  // namespace hh::analysis
