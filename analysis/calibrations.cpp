// SPDX-License-Identifier: MIT
#include "analysis/calibrations.hpp"

#include <cmath>
#include <optional>

#include <Eigen/LU>

#include "calib/calibrate.hpp"
#include "calib/coverage.hpp"
#include "calib/errors.hpp"

namespace hh::analysis {
namespace {

// The shape-only full model against per-sample magnitudes: the shape from a fit holding each sample to its
// own commanded |B| (the supplies' current steps make them differ by tens of nT, and one H0 would turn that
// into a fixed error of the cross terms), brought to the free fit's overall scale, which the model cannot know.
calib::CalibrationResult full_per_sample(const calib::Samples& raw, const Eigen::VectorXd& mags,
                                         const calib::CalibrationOptions& options) {
  const calib::CalibrationResult free_fit = calib::calibrate(raw, options);
  calib::CalibrationResult r = calib::calibrate(raw, mags, options);
  const double c = std::cbrt(free_fit.Kc.determinant() / r.Kc.determinant());
  r.Kc *= c;
  r.bc *= c;
  r.H0 *= c;
  r.sigma_Kc = free_fit.sigma_Kc;
  r.sigma_bc = free_fit.sigma_bc;
  return r;
}

ModelCalibration from_scalar(Model kind, const calib::Samples& fit_raw, const calib::Samples& fit_cmd,
                             const Eigen::VectorXd& mags, const calib::CalibrationOptions& options) {
  ModelCalibration m;
  m.kind = kind;
  try {
    const calib::CalibrationResult r = kind == Model::diagonal ? calib::calibrate(fit_raw, options)
                                       : kind == Model::full   ? full_per_sample(fit_raw, mags, options)
                                                               : calib::calibrate(fit_raw, mags, options);
    m.ok = true;
    m.Kc = r.Kc;
    m.bc = r.bc;
    m.H0 = r.H0;
    m.sigma_Kc = r.sigma_Kc;
    m.sigma_bc = r.sigma_bc;
    m.residual_rms_uT = r.residual_rms_uT;
    m.predicted_sigma_offset_nT = r.predicted_sigma_offset_nT;
    m.predicted_sigma_scale_ppm = r.predicted_sigma_scale_ppm;
    // A magnitude-only fit cannot see the mounting rotation: align its output with the commanded fields on
    // the fit points (never on the hold-out points) before vector errors are scored.
    m.alignment = calib::best_rotation((m.Kc * fit_raw).colwise() + m.bc, fit_cmd);
  } catch (const calib::CalibrationRefused& e) {
    m.refusal = e.what();
  }
  return m;
}

ModelCalibration from_vector(const calib::Samples& fit_raw, const calib::Samples& fit_cmd) {
  ModelCalibration m;
  m.kind = Model::vector;
  try {
    const calib::VectorCalibration v = calib::fit_vector(fit_raw, fit_cmd);
    m.ok = true;
    m.Kc = v.Kc;
    m.bc = v.bc;
    m.H0 = fit_cmd.colwise().norm().mean();
    m.sigma_Kc = v.sigma_Kc;
    m.sigma_bc = v.sigma_bc;
    m.residual_rms_uT = v.vector_residual_rms_uT;
    m.vector = v;
  } catch (const calib::CalibrationRefused& e) {
    m.refusal = e.what();
  }
  return m;
}

}  // namespace

calib::Samples apply(const ModelCalibration& m, const calib::Samples& raw) {
  return m.alignment * ((m.Kc * raw).colwise() + m.bc);
}

std::vector<ModelCalibration> fit_models(const SensorSamples& d, const std::string& sensor,
                                         std::vector<std::string>& warnings) {
  std::vector<ModelCalibration> models;
  if (d.fit_raw.cols() == 0) {
    warnings.push_back(sensor + ": no sphere-sweep fit points: no calibration");
    return models;
  }
  calib::CalibrationOptions diag, full, known;
  diag.model = calib::Model::diagonal;
  diag.compute_coverage = full.compute_coverage = known.compute_coverage = false;
  // One hull of the fit samples serves every model's coverage factor.
  std::optional<double> hull;
  try {
    hull = calib::hull_volume(d.fit_raw);
  } catch (const calib::CalibrationRefused& e) {
    warnings.push_back(sensor + ": " + e.what());
  }
  // full and known_magnitude hold each fit sample to its own |B| (see full_per_sample): the scalar reference's
  // reading where the run has one, else the commanded magnitude.
  const Eigen::VectorXd mags =
      d.fit_mag.size() == d.fit_cmd.cols() ? d.fit_mag : Eigen::VectorXd(d.fit_cmd.colwise().norm().transpose());
  models.push_back(from_scalar(Model::diagonal, d.fit_raw, d.fit_cmd, mags, diag));
  models.push_back(from_scalar(Model::full, d.fit_raw, d.fit_cmd, mags, full));
  models.push_back(from_scalar(Model::known_magnitude, d.fit_raw, d.fit_cmd, mags, known));
  models.push_back(from_vector(d.fit_raw, d.fit_cmd));
  if (hull)
    for (auto& m : models)
      if (m.ok) m.coverage = calib::coverage_factor(*hull, m.Kc, m.H0);
  return models;
}

}  // namespace hh::analysis
