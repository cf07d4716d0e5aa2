// SPDX-License-Identifier: MIT
#include "analysis/step_scores.hpp"

#include <array>
#include <cmath>
#include <stdexcept>

#include "analysis/calibrations.hpp"
#include "analysis/dwell_mean.hpp"

namespace hh::analysis {
namespace {

using store::SetpointRole;
using store::StepKind;

struct Dwells {
  metrology::Samples raw, sigma, cmd;  // 3 x M: mean reading, its standard error, commanded field
};

Dwells dwells_of(const SensorSamples& d, const RunRecord& run, const CageContext& ctx,
                 const std::vector<int>& indices) {
  Dwells w;
  const auto M = static_cast<Eigen::Index>(indices.size());
  w.raw.resize(3, M);
  w.sigma.resize(3, M);
  w.cmd.resize(3, M);
  for (Eigen::Index i = 0; i < M; ++i) {
    const int index = indices[std::size_t(i)];
    const DwellMean m = dwell_mean(d.raw_by_setpoint.at(index));
    w.raw.col(i) = m.mean;
    w.sigma.col(i) = m.sigma_of_mean();
    const auto over = ctx.commanded.find(index);
    w.cmd.col(i) = over != ctx.commanded.end() ? over->second : run.setpoint(index)->commanded_uT;
  }
  return w;
}

std::vector<int> points_of(const SensorSamples& d, const RunRecord& run, StepKind kind) {
  std::vector<int> out;
  for (const auto& [index, samples] : d.raw_by_setpoint)
    if (const auto* p = run.setpoint(index); p && p->step_kind == kind && !p->coils_off && !samples.empty())
      out.push_back(index);
  return out;
}

}  // namespace

void score_steps(SensorAnalysis& a, const ModelCalibration& m, const SensorSamples& d, const RunRecord& run,
                 const CageContext& ctx, std::vector<std::string>& warnings) {
  if (!m.ok) return;
  a.scores_model = m.kind;
  const Eigen::Matrix3d A = m.alignment * m.Kc;  // calibrated = A·raw + R·bc
  auto calibrated_sigma = [&](const metrology::Samples& sigma) {
    metrology::Samples out(3, sigma.cols());
    for (Eigen::Index i = 0; i < sigma.cols(); ++i)
      out.col(i) = (A * sigma.col(i).cwiseAbs2().asDiagonal() * A.transpose()).diagonal().cwiseSqrt();
    return out;
  };
  const std::string who = a.name + ": " + to_string(m.kind) + ": ";

  if (const auto steps = points_of(d, run, StepKind::magnitude_steps); !steps.empty()) {
    const Dwells w = dwells_of(d, run, ctx, steps);
    try {
      a.linearity =
          metrology::linearity(metrology::magnitude_steps(w.cmd, apply(m, w.raw), calibrated_sigma(w.sigma)));
    } catch (const std::invalid_argument& e) {
      warnings.push_back(who + "no linearity score: " + e.what());
    }
  }
  if (const auto nulls = points_of(d, run, StepKind::null_field); !nulls.empty()) {
    const Dwells w = dwells_of(d, run, ctx, nulls);
    // Only the sources that do not cancel against the same commanded fields (noise and drift).
    const metrology::Matrix12d cov = m.budget
                                         ? metrology::restrict_budget(*m.budget, {"noise", "drift"}).total_covariance
                                         : metrology::Matrix12d::Zero();
    try {
      a.zero_field = metrology::zero_field_offset(w.raw, w.sigma, w.cmd, {A, m.alignment * m.bc}, cov);
    } catch (const std::invalid_argument& e) {
      warnings.push_back(who + "no zero-field score: " + e.what());
    }
  }
  if (const auto sweep = points_of(d, run, StepKind::axis_sweeps); !sweep.empty()) {
    // Each sweep point belongs to the axis of its largest commanded component.
    std::array<std::vector<int>, 3> by_axis;
    for (const int index : sweep) {
      Eigen::Index axis = 0;
      run.setpoint(index)->commanded_uT.cwiseAbs().maxCoeff(&axis);
      by_axis[std::size_t(axis)].push_back(index);
    }
    std::array<metrology::AxisSweep, 3> sweeps;
    for (std::size_t k = 0; k < 3; ++k) {
      const Dwells w = dwells_of(d, run, ctx, by_axis[k]);
      sweeps[k] = {w.cmd, apply(m, w.raw)};
    }
    try {
      a.axis_sweeps = metrology::axis_sweep_scores(sweeps);
    } catch (const std::invalid_argument& e) {
      warnings.push_back(who + "no axis-sweep score: " + e.what());
    }
  }
}

}  // namespace hh::analysis
