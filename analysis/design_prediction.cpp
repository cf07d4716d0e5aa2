// SPDX-License-Identifier: MIT
#include "analysis/design_prediction.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include <fmt/format.h>

#include "analysis/uncertainty_budget.hpp"
#include "calib/errors.hpp"
#include "common/errors.hpp"
#include "metrology/currents.hpp"
#include "metrology/symmetric_gauge.hpp"

namespace hh::analysis {
namespace {

// The cage's stated uncertainty as the campaign's budget will take it (uncertainty_budget.cpp, cage_context and
// propagate_budgets): the per-element coil matrix, the ambient, and the supplies' gain, offset, polarity offset
// and resolution of the current the commanded field is computed from (read-backs assumed recorded, as every
// supported supply gives them).
metrology::CageUncertainty stated_uncertainty(const StatedCage& cage) {
  metrology::CageUncertainty u;
  u.offset_follows_polarity = cage.offset_follows_polarity;
  if (!cage.uncertainty) return u;
  const cage::CageUncertainty& s = *cage.uncertainty;
  std::array<metrology::SupplyAxis, 3> axes = cage.supplies;
  for (std::size_t a = 0; a < 3; ++a) {
    const auto i = static_cast<Eigen::Index>(a);
    axes[a].setpoint_gain_sigma = axes[a].readback_gain_sigma = s.current_gain_sigma_relative(i);
    axes[a].setpoint_offset_sigma_A = axes[a].readback_offset_sigma_A = s.current_offset_sigma_A(i);
    axes[a].setpoint_polarity_offset_sigma_A = s.current_polarity_offset_sigma_A(i);
  }
  const metrology::CurrentChoice currents = metrology::choose_currents(axes);
  u.coil_matrix_covariance = metrology::coil_covariance_per_element(s.matrix_sigma_uT_per_A);
  u.ambient_sigma_uT = s.ambient_sigma_uT;
  u.current_gain_sigma = currents.gain_sigma;
  u.current_offset_sigma_A = currents.offset_sigma_A;
  u.current_polarity_offset_sigma_A = currents.polarity_offset_sigma_A;
  u.current_resolution_sigma_A = currents.resolution_sigma_A;
  return u;
}

metrology::AccuracyBasis basis_of(const Design& d) {
  metrology::AccuracyBasis b;
  if (d.cage && d.cage->uncertainty) b.cage_uncertainty_source = d.cage->uncertainty->source;
  return b;
}

// The parameters' σ a ratio is taken over: Kc and bc as scored (vector), the symmetric gauge's (known
// magnitude: a magnitude fit determines nothing else).
Eigen::Matrix<double, 12, 1> sigmas(const ModelPrediction& m) {
  Eigen::Matrix<double, 12, 1> s;
  const Eigen::Matrix3d K = m.sigma_Kc_symmetric.value_or(m.budget.sigma_total_Kc);
  const Eigen::Vector3d b = m.sigma_bc_symmetric.value_or(m.budget.sigma_total_bc);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) s(metrology::kc_index(r, c)) = K(r, c);
  s.tail<3>() = b;
  return s;
}

double worst_ratio(const std::optional<ModelPrediction>& without, const ModelPrediction& with) {
  if (!without) return std::numeric_limits<double>::infinity();
  const auto a = sigmas(*without), b = sigmas(with);
  double worst = 1;
  for (int k = 0; k < 12; ++k)
    if (b(k) > 0) worst = std::max(worst, a(k) / b(k));
  return worst;
}

}  // namespace

std::optional<ModelPrediction> predict_model(const Design& d, const DesignSensor& sensor, Model model,
                                             const std::vector<int>& fit) {
  if (model != Model::vector && model != Model::known_magnitude)
    throw std::invalid_argument(fmt::format("predict_model: no prediction for the {} model", to_string(model)));
  if (!(sensor.noise_sigma_uT.allFinite() && sensor.noise_sigma_uT.minCoeff() >= 0))
    throw std::invalid_argument("predict_model: " + sensor.name + ": noise sigma must be finite and >= 0");
  const auto N = static_cast<Eigen::Index>(fit.size());
  if (N < 5) return std::nullopt;

  // Noise-free dwell means of the nominal chip, with the standard error of a dwell of the planned samples.
  metrology::CampaignPoints pts;
  pts.raw_uT.resize(3, N);
  pts.raw_sigma_uT.resize(3, N);
  pts.current_A.resize(3, N);
  metrology::Samples cmd(3, N);
  for (Eigen::Index i = 0; i < N; ++i) {
    const DesignSetpoint& p = d.setpoints.at(static_cast<std::size_t>(fit[static_cast<std::size_t>(i)]));
    if (p.samples < 1)
      throw std::invalid_argument(fmt::format("predict_model: fit set point {} has no samples", fit[std::size_t(i)]));
    cmd.col(i) = p.field_uT;
    pts.raw_uT.col(i) = sensor.K * p.field_uT + sensor.b_uT;
    pts.raw_sigma_uT.col(i) = sensor.noise_sigma_uT / std::sqrt(static_cast<double>(p.samples));
    pts.current_A.col(i) = p.current_A;
  }
  metrology::CageUncertainty u;
  if (d.cage) {
    pts.coil_uT_per_A = d.cage->coil_uT_per_A;
    pts.ambient_uT = (cmd - pts.coil_uT_per_A * pts.current_A).rowwise().mean();
    const double mismatch = (metrology::commanded_fields(pts) - cmd).colwise().norm().maxCoeff();
    if (mismatch > 1e-2 * cmd.colwise().norm().maxCoeff())
      throw InputError(fmt::format(
          "the design's currents do not make its commanded fields through the coil matrix (up to {:.3g} µT apart)",
          mismatch));
    u = stated_uncertainty(*d.cage);
  } else {
    pts.current_A = cmd;  // as the analysis does without a cage: B = I·"current" + 0
  }

  ModelPrediction m;
  m.model = model;
  metrology::PropagationOptions o;
  o.method = metrology::Propagation::linearised;
  try {
    m.budget = metrology::propagate_budget(budget_fit_function(model), pts, u, o);
  } catch (const calib::CalibrationRefused&) {
    return std::nullopt;  // the set points do not determine the model
  }
  const metrology::FitParams& at = m.budget.estimate;
  if (model == Model::known_magnitude) {
    const metrology::Matrix12d cov = metrology::symmetric_gauge_covariance(at, m.budget.total_covariance);
    m.sigma_Kc_symmetric = metrology::sigma_Kc_of(cov);
    m.sigma_bc_symmetric = metrology::sigma_bc_of(cov);
  }
  std::vector<Eigen::Vector3d> hold;
  for (const DesignSetpoint& p : d.setpoints)
    if (p.role == SetpointRole::holdout) hold.push_back(p.field_uT);
  if (hold.empty()) {
    m.accuracy = metrology::reading_accuracy_at_magnitude(at, m.budget.total_covariance, sensor.noise_sigma_uT,
                                                          cmd.colwise().norm().mean(), basis_of(d));
  } else {
    metrology::Samples fields(3, static_cast<Eigen::Index>(hold.size()));
    for (std::size_t k = 0; k < hold.size(); ++k) fields.col(static_cast<Eigen::Index>(k)) = hold[k];
    m.accuracy = metrology::reading_accuracy(at, m.budget.total_covariance, sensor.noise_sigma_uT, fields,
                                             basis_of(d), "hold-out set points");
  }
  return m;
}

DesignPrediction predict_design(const Design& d, bool leverage) {
  DesignPrediction out;
  std::vector<int> fit;
  std::set<int> steps;
  for (std::size_t i = 0; i < d.setpoints.size(); ++i) {
    const DesignSetpoint& p = d.setpoints[i];
    if (p.role == SetpointRole::fit) fit.push_back(static_cast<int>(i));
    if (p.role == SetpointRole::holdout) ++out.holdout_setpoints;
    steps.insert(p.step);
  }
  out.fit_setpoints = static_cast<int>(fit.size());
  if (fit.size() < 5)
    throw InputError(
        fmt::format("the scenario has {} fit set points (sphere-sweep directions not held out): a "
                    "calibration needs at least 5",
                    fit.size()));
  for (const DesignSensor& sensor : d.sensors) {
    SensorPrediction& s = out.sensors.emplace_back();
    s.name = sensor.name;
    for (const Model model : d.models) {
      auto m = predict_model(d, sensor, model, fit);
      if (!m)
        throw InputError(
            fmt::format("{}: the scenario's fit set points do not determine the {} model (they do not "
                        "span three dimensions)",
                        sensor.name, to_string(model)));
      s.models.push_back(std::move(*m));
    }
    if (!leverage) continue;
    for (const int step : steps) {
      StepLeverage& l = s.leverage.emplace_back();
      l.step = step;
      std::vector<int> without, halved;
      int in_step = 0;
      for (std::size_t i = 0; i < d.setpoints.size(); ++i) {
        const DesignSetpoint& p = d.setpoints[i];
        if (p.step != step) continue;
        l.kind = p.step_kind;
        ++l.setpoints;
        l.time_s += p.time_s;
      }
      for (const int i : fit) {
        if (d.setpoints[static_cast<std::size_t>(i)].step != step) {
          without.push_back(i);
          halved.push_back(i);
        } else if (in_step++ % 2 == 0) {
          halved.push_back(i);
        }
      }
      l.fit_setpoints = in_step;
      for (const ModelPrediction& with : s.models) {
        if (in_step == 0) {
          l.sigma_ratio_without[with.model] = l.sigma_ratio_halved[with.model] = l.U95_ratio_without[with.model] = 1;
          continue;
        }
        const auto w = predict_model(d, sensor, with.model, without);
        l.sigma_ratio_without[with.model] = worst_ratio(w, with);
        l.U95_ratio_without[with.model] =
            w ? w->accuracy.vector_U95_uT / with.accuracy.vector_U95_uT : std::numeric_limits<double>::infinity();
        l.sigma_ratio_halved[with.model] = worst_ratio(predict_model(d, sensor, with.model, halved), with);
      }
    }
  }
  return out;
}

}  // namespace hh::analysis
