// SPDX-License-Identifier: MIT
#include "analysis/settle_check.hpp"

#include <cmath>

#include "analysis/calibrations.hpp"
#include "analysis/diagnostics_math.hpp"
#include "analysis/dwell_thirds.hpp"

namespace hh::analysis {

bool SettleCheck::transient_significant() const {
  return transient_fraction && transient_sigma && *transient_sigma > 0 &&
         std::abs(*transient_fraction) > kSettleTransientSigma * *transient_sigma;
}

SettleCheck settle_check(const SensorSamples& d, const RunRecord& run, const ModelCalibration* model) {
  SettleCheck c;
  c.false_alarm = kSettleFalseAlarm;
  const double mains_hz = run.mains_hz();
  struct Thirds {
    int index;
    Eigen::Vector3d difference;  // first − last third, raw frame
    double variance_factor;
  };
  std::vector<Thirds> thirds;
  // The noise about the three thirds' levels (mains removed: analysis/dwell_thirds.hpp), pooled: a drift during
  // the dwell does not inflate it, as the whole dwell's scatter would.
  Eigen::Vector3d ss = Eigen::Vector3d::Zero();
  double dof = 0;
  for (const auto& [index, samples] : d.raw_by_setpoint) {
    if (samples.size() < 6 || !run.setpoint(index)) continue;
    const auto times = d.t_by_setpoint.find(index);
    const auto t =
        dwell_thirds(samples, times != d.t_by_setpoint.end() ? times->second : std::vector<double>{}, mains_hz);
    if (!t) continue;
    ss += t->ss;
    dof += t->dof;
    thirds.push_back({index, t->difference(), t->difference_factor()});
  }
  c.n_checked = thirds.size();
  if (thirds.empty() || dof < 1) return c;
  c.noise_uT = (ss / dof).cwiseSqrt();
  if ((c.noise_uT.array() <= 0).any()) return c;
  c.threshold_chi2 = chi_square_quantile_upper(kSettleFalseAlarm / double(thirds.size()), 3);
  for (const auto& t : thirds) {
    const Eigen::Vector3d var = c.noise_uT.cwiseAbs2() * t.variance_factor;
    const double chi2 = (t.difference.cwiseAbs2().array() / var.array()).sum();
    if (chi2 > c.threshold_chi2) c.failed.push_back(t.index);
    if (t.difference.norm() > c.worst_difference_uT) {
      c.worst_difference_uT = t.difference.norm();
      c.worst_setpoint = t.index;
    }
  }
  if (!model || !model->ok) return c;
  // The campaign-level transient, in the cage frame: difference = −f·ΔB_cmd, one f for every axis and point.
  const Eigen::Matrix3d A = model->alignment * model->Kc;
  std::map<int, Eigen::Vector3d> step;  // commanded step into each set point, execution order
  for (std::size_t i = 1; i < run.setpoints.size(); ++i) {
    const auto& a = run.setpoints[i - 1].commanded_uT;
    const auto& b = run.setpoints[i].commanded_uT;
    step[run.setpoints[i].index] = Eigen::Vector3d(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
  }
  double num = 0, den = 0, var_num = 0;
  const Eigen::Matrix3d noise_cov = A * c.noise_uT.cwiseAbs2().asDiagonal() * A.transpose();
  for (const auto& t : thirds) {
    const auto s = step.find(t.index);
    if (s == step.end() || s->second.squaredNorm() == 0) continue;
    num += -(A * t.difference).dot(s->second);
    den += s->second.squaredNorm();
    var_num += t.variance_factor * s->second.dot(noise_cov * s->second);
  }
  if (den <= 0) return c;
  c.transient_fraction = num / den;
  c.transient_sigma = std::sqrt(var_num) / den;
  return c;
}

}  // namespace hh::analysis
