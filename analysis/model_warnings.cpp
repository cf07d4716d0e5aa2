// SPDX-License-Identifier: MIT
#include "analysis/model_warnings.hpp"

#include <cmath>

#include "analysis/dwell_mean.hpp"
#include "calib/chi_square.hpp"

namespace hh::analysis {
namespace {

using store::SetpointRole;
using store::StepKind;

// Calibrated mean and σ of one dwell: h = A·raw + c, σ through A.
std::pair<Eigen::Vector3d, Eigen::Vector3d> calibrated(const ModelCalibration& m, const DwellMean& w) {
  const Eigen::Matrix3d A = m.alignment * m.Kc;
  const Eigen::Vector3d s = w.sigma_of_mean();
  const Eigen::Matrix3d cov = A * s.cwiseAbs2().asDiagonal() * A.transpose();
  return {A * w.mean + m.alignment * m.bc, cov.diagonal().cwiseSqrt()};
}

}  // namespace

std::optional<double> linearity_deviation_p(const metrology::Linearity& l) {
  const std::size_t n = l.scale_error_ppm.size();
  if (n < 3) return std::nullopt;
  double sw = 0, swx = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!(l.scale_error_sigma_ppm[i] > 0)) return std::nullopt;
    const double w = 1 / (l.scale_error_sigma_ppm[i] * l.scale_error_sigma_ppm[i]);
    sw += w;
    swx += w * l.scale_error_ppm[i];
  }
  const double mean = swx / sw;
  double chi2 = 0;
  for (std::size_t i = 0; i < n; ++i) chi2 += std::pow((l.scale_error_ppm[i] - mean) / l.scale_error_sigma_ppm[i], 2);
  return calib::chi_square_upper_tail(chi2, double(n - 1));
}

std::vector<ResidualStructure> residual_structure(const ModelCalibration& model, const SensorSamples& d,
                                                  const RunRecord& run,
                                                  const std::map<int, Eigen::Vector3d>& commanded) {
  std::map<StepKind, ResidualStructure> by_kind;
  for (const auto& [index, samples] : d.raw_by_setpoint) {
    const auto* p = run.setpoint(index);
    if (!p || p->coils_off || p->role == SetpointRole::ambient || samples.size() < 2) continue;
    const auto [h, sigma] = calibrated(model, dwell_mean(samples));
    if ((sigma.array() <= 0).any()) continue;
    const auto over = commanded.find(index);
    const Eigen::Vector3d B = over != commanded.end() ? over->second : p->commanded_uT;
    ResidualStructure& r = by_kind[p->step_kind];
    r.step_kind = p->step_kind;
    ++r.setpoints;
    r.chi2 += ((h - B).array() / sigma.array()).square().sum();
    r.dof += 3;
    r.rms_uT += (h - B).squaredNorm();
  }
  std::vector<ResidualStructure> out;
  for (auto& [kind, r] : by_kind) {
    if (kind == StepKind::sphere_sweep) r.dof -= 12;  // the calibration was fitted on them
    if (r.dof <= 0) continue;
    r.rms_uT = std::sqrt(r.rms_uT / double(r.setpoints));
    r.p = calib::chi_square_upper_tail(r.chi2, r.dof);
    out.push_back(r);
  }
  return out;
}

CalibratedDwells calibrated_holdout(const ModelCalibration& model, const SensorSamples& d, const RunRecord& run) {
  CalibratedDwells out;
  for (const auto& [index, samples] : d.raw_by_setpoint)
    if (const auto* p = run.setpoint(index); p && p->role == SetpointRole::holdout && samples.size() >= 2)
      out.by_setpoint[index] = calibrated(model, dwell_mean(samples));
  return out;
}

std::optional<SensorsDifference> sensors_difference(const std::string& name_a, const CalibratedDwells& a,
                                                    const std::string& name_b, const CalibratedDwells& b) {
  SensorsDifference s;
  s.sensor_a = name_a;
  s.sensor_b = name_b;
  for (const auto& [index, ha] : a.by_setpoint) {
    const auto hb = b.by_setpoint.find(index);
    if (hb == b.by_setpoint.end()) continue;
    const Eigen::Vector3d diff = ha.first - hb->second.first;
    const Eigen::Vector3d var = ha.second.cwiseAbs2() + hb->second.second.cwiseAbs2();
    if ((var.array() <= 0).any()) continue;
    ++s.setpoints;
    s.mean_difference_uT += diff;
    s.rms_uT += diff.squaredNorm();
    s.chi2 += (diff.cwiseAbs2().array() / var.array()).sum();
  }
  if (s.setpoints < 2) return std::nullopt;
  s.mean_difference_uT /= double(s.setpoints);
  s.rms_uT = std::sqrt(s.rms_uT / double(s.setpoints));
  s.dof = 3.0 * double(s.setpoints);
  s.p = calib::chi_square_upper_tail(s.chi2, s.dof);
  return s;
}

}  // namespace hh::analysis
