// SPDX-License-Identifier: MIT
#include "analysis/ambient_steps.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "analysis/diagnostics_math.hpp"
#include "analysis/dwell_thirds.hpp"

namespace hh::analysis {
namespace {

struct CheckMean {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), variance = Eigen::Vector3d::Zero();  // cage frame, of the mean
  int sensors = 0;
};

// One sensor's calibrated check levels (the last third of each check, the mains removed where the run spread
// its instants over it: analysis/dwell_thirds.hpp), by set point.
std::map<int, std::pair<Eigen::Vector3d, Eigen::Vector3d>> sensor_checks(const CalibratedSensor& s,
                                                                         const RunRecord& run) {
  std::map<int, std::pair<std::vector<Eigen::Vector3d>, std::vector<double>>> by_check;
  for (const auto& x : *s.samples)
    if (const auto* p = run.setpoint(x.setpoint); x.flags == 0 && p && p->role == store::SetpointRole::ambient) {
      auto& [v, t] = by_check[x.setpoint];
      v.push_back({x.field_uT[0], x.field_uT[1], x.field_uT[2]});
      t.push_back(x.t_s);
    }
  const Eigen::Matrix3d A = s.model->alignment * s.model->Kc;
  const double mains_hz = run.mains_hz();
  std::map<int, std::pair<Eigen::Vector3d, Eigen::Vector3d>> out;
  for (const auto& [index, vt] : by_check) {
    const auto thirds = dwell_thirds(vt.first, vt.second, mains_hz);
    if (!thirds) continue;
    const Eigen::Vector3d var = thirds->sigma().cwiseAbs2() * thirds->factor(2, 2);
    const Eigen::Matrix3d cov = A * var.asDiagonal() * A.transpose();
    out[index] = {A * thirds->level.col(2) + s.model->alignment * s.model->bc, cov.diagonal()};
  }
  return out;
}

}  // namespace

AmbientSteps ambient_steps(const std::vector<CalibratedSensor>& sensors, const RunRecord& run) {
  AmbientSteps out;
  out.threshold_sigma = kAmbientStepSigma;
  std::map<int, CheckMean> combined;
  int used = 0;
  for (const auto& s : sensors) {
    if (!s.samples || !s.model || !s.model->ok) continue;
    ++used;
    for (const auto& [index, mv] : sensor_checks(s, run)) {
      CheckMean& c = combined[index];
      c.mean += mv.first;
      c.variance += mv.second;
      ++c.sensors;
    }
  }
  struct TimedCheck {
    int index;
    double t;
    Eigen::Vector3d mean, variance;
  };
  std::vector<TimedCheck> checks;
  for (const auto& [index, c] : combined) {
    if (c.sensors != used) continue;  // checks every sensor saw
    const auto* p = run.setpoint(index);
    const double S = c.sensors;
    checks.push_back({index, 0.5 * (p->t_start_s + p->t_end_s), c.mean / S, c.variance / (S * S)});
  }
  std::sort(checks.begin(), checks.end(), [](const TimedCheck& a, const TimedCheck& b) { return a.t < b.t; });
  out.n_checks = checks.size();
  if (checks.size() < 5) return out;  // too few differences for a robust scatter
  const std::size_t K = checks.size() - 1;
  std::vector<Eigen::Vector3d> diff(K), e(K);
  std::vector<double> dt(K);
  for (std::size_t k = 0; k < K; ++k) {
    diff[k] = checks[k + 1].mean - checks[k].mean;
    dt[k] = std::max(checks[k + 1].t - checks[k].t, 1e-9);
  }
  Eigen::Vector3d sigma;
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> r(K), dev(K);
    for (std::size_t k = 0; k < K; ++k) r[k] = diff[k][axis] / dt[k];
    const double rate = median(r);
    for (std::size_t k = 0; k < K; ++k) {
      e[k][axis] = diff[k][axis] - rate * dt[k];
      dev[k] = std::abs(e[k][axis]);
    }
    sigma[axis] = 1.4826 * median(dev);
  }
  out.sigma_uT = sigma;
  for (std::size_t k = 0; k < K; ++k) {
    // The noise of this difference alone: a floor for the robust σ, which a few differences estimate.
    const Eigen::Vector3d s = sigma.cwiseMax((checks[k].variance + checks[k + 1].variance).cwiseSqrt());
    const double multiple = (e[k].cwiseAbs().array() / s.array()).maxCoeff();
    if (!(multiple > kAmbientStepSigma)) continue;
    AmbientStep step;
    step.check_before = checks[k].index;
    step.check_after = checks[k + 1].index;
    step.t_before_s = checks[k].t;
    step.t_after_s = checks[k + 1].t;
    step.jump_uT = e[k];
    step.sigma_multiple = multiple;
    out.steps.push_back(step);
    for (const auto& p : run.setpoints)
      if (p.t_start_s > step.t_before_s && p.t_end_s < step.t_after_s && p.role != store::SetpointRole::ambient)
        out.affected_setpoints.push_back(p.index);
  }
  return out;
}

}  // namespace hh::analysis
