// SPDX-License-Identifier: MIT
#include "analysis/truth_checks.hpp"

#include "analysis/scoring.hpp"
#include "store/sim_truth.hpp"

namespace hh::analysis {

std::vector<Check> truth_checks(const SensorAnalysis& a, const SensorSamples& d, const RunRecord& run,
                                const Thresholds& t) {
  if (!a.truth) return {};
  const store::IdealCalibration ideal = store::ideal_calibration(a.truth->K, a.truth->b_uT);
  SensorAnalysis s = a;
  for (auto& m : s.models) {
    if (!m.ok) continue;
    m.Kc = ideal.Kc;
    m.bc = ideal.bc;
    m.alignment = Eigen::Matrix3d::Identity();
    if (d.hold_raw.cols() > 0) m.scores = score(m, d.hold_raw, d.hold_cmd);
  }
  s.drift.ambient_track.clear();
  s.orbit.clear();
  s.residual_per_setpoint.clear();
  s.orbit_error_uT.reset();
  s.drift.max_uT.reset();
  (void)score_setpoints(s, d, run);
  return evaluate_checks(s, t);
}

}  // namespace hh::analysis
