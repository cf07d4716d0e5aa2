// SPDX-License-Identifier: MIT
#include "analysis/truth_comparison.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "calib/vector_fit.hpp"

namespace hh::analysis {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

Eigen::Vector3d vec(const store::Vec3& v) { return {v[0], v[1], v[2]}; }

double scale_error_ppm(const ModelCalibration& m, const Eigen::Matrix3d& K) {
  const Eigen::Vector3d s = Eigen::JacobiSVD<Eigen::Matrix3d>(m.Kc * K).singularValues();
  return 1e6 *
         (has_absolute_scale(m.kind) ? (s.array() - 1.0).abs().maxCoeff() : (s.maxCoeff() - s.minCoeff()) / s.mean());
}

}  // namespace

std::optional<CageDeparture> cage_departure(const RunRecord& run) {
  const auto& t = run.truth.cage;
  if (!t || !t->configured_coil_matrix_uT_per_A || !t->configured_ambient_uT) return std::nullopt;
  CageDeparture c;
  c.M = t->coil_matrix_uT_per_A * t->supply_gain.asDiagonal() * t->configured_coil_matrix_uT_per_A->inverse();
  // The ambient the fit window really had: B_true − M·B_commanded averaged over the fit set points (the
  // simulator records the true field of every dwell); the base ambient when there is no such record.
  c.offset_uT = t->ambient_base_uT - c.M * *t->configured_ambient_uT;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
  for (const auto& p : run.setpoints)
    if (const auto tf = run.true_fields.find(p.index);
        p.role == store::SetpointRole::fit && tf != run.true_fields.end()) {
      sum += vec(tf->second) - c.M * vec(p.commanded_uT);
      ++count;
    }
  if (count) c.offset_uT = sum / count;
  const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3d>(c.M).singularValues();
  c.scale_error_ppm = 1e6 * (sv.array() - 1.0).abs().maxCoeff();
  return c;
}

std::optional<SensorTruthView> sensor_truth_view(const RunRecord& run, const std::string& sensor,
                                                 const std::optional<CageDeparture>& cage) {
  const store::SensorTruth* s = run.truth.sensor(sensor);
  if (!s) return std::nullopt;
  SensorTruthView v;
  v.noise_uT = s->noise_uT;
  v.chip_K = v.K = s->K;
  v.chip_b_uT = v.b_uT = s->b_uT;
  if (cage) {
    v.K = s->K * cage->M;
    v.b_uT = s->K * cage->offset_uT + s->b_uT;
    v.cage_scale_error_ppm = cage->scale_error_ppm;
    v.cage_offset_error_nT = 1e3 * cage->offset_uT.norm();
  }
  return v;
}

void compare_with_truth(ModelCalibration& m, const SensorTruthView& t) {
  if (!m.ok) return;
  TruthErrors e;
  const Eigen::Vector3d centre = -m.Kc.inverse() * m.bc;
  e.scale_error_ppm = scale_error_ppm(m, t.K);
  e.offset_error_nT = 1e3 * (centre - t.b_uT).norm();
  e.chip_scale_error_ppm = scale_error_ppm(m, t.chip_K);
  e.chip_offset_error_nT = 1e3 * (centre - t.chip_b_uT).norm();
  const Eigen::Matrix3d Kc_true = t.K.inverse();
  e.Kc_error = m.alignment * m.Kc - Kc_true;
  e.bc_error_uT = m.alignment * m.bc + Kc_true * t.b_uT;
  if (m.vector) {
    // The rotation of the effective K (the cage's tiny non-orthogonality included).
    Eigen::Matrix3d R, S;
    calib::polar_decompose(t.K, R, S);
    e.rotation_error_deg = Eigen::AngleAxisd(m.vector->rotation.transpose() * R).angle() * kRadToDeg;
  }
  m.truth = e;
}

}  // namespace hh::analysis
