// SPDX-License-Identifier: MIT
#include "analysis/diagnose.hpp"

#include <cmath>

#include <fmt/format.h>

#include "analysis/ambient_steps.hpp"
#include "analysis/model_warnings.hpp"
#include "analysis/settle_check.hpp"
#include "analysis/temperature_coefficients.hpp"

namespace hh::analysis {
namespace {

void settle_warnings(const SettleCheck& s, std::vector<ModelWarning>& w) {
  if (!s.pass())
    w.push_back({WarningKind::settle,
                 fmt::format("a settling transient follows the commanded steps: the dwell's first third differs "
                             "from its last by {:.2e} ± {:.1e} of the step into the set point ({:.0f}σ); the "
                             "settle time is too short for this cage ({} of {} set points fail on their own)",
                             *s.transient_fraction, *s.transient_sigma,
                             std::abs(*s.transient_fraction) / *s.transient_sigma, s.failed.size(), s.n_checked)});
  else if (!s.failed.empty())
    w.push_back({WarningKind::settle,
                 fmt::format("{} of {} set points move during their dwell beyond the noise (first set point {}); "
                             "no transient follows the commanded steps: a disturbance, not the settle time",
                             s.failed.size(), s.n_checked, s.failed.front())});
}

void step_warnings(const AmbientSteps& a, std::vector<ModelWarning>& w) {
  for (const auto& s : a.steps)
    w.push_back(
        {WarningKind::ambient_step,
         fmt::format("the ambient field stepped by {:.3f} µT ({:.1f}σ) between the ambient checks at "
                     "t = {:.0f} s and {:.0f} s (set points {} and {}); the set points between them are "
                     "marked, their offsets may be off by up to the step",
                     s.jump_uT.norm(), s.sigma_multiple, s.t_before_s, s.t_after_s, s.check_before, s.check_after)});
}

void structure_warnings(const std::vector<ResidualStructure>& r, std::vector<ModelWarning>& w) {
  for (const auto& s : r)
    if (s.p < kStructureSignificance)
      w.push_back({WarningKind::residual_structure,
                   fmt::format("the {} set points' residuals (RMS {:.4f} µT) are {:.1f}× their noise (χ² = {:.0f} "
                               "for {:.0f} degrees of freedom, p = {:.1e}): structure the linear model does not "
                               "describe (nonlinearity, supply offsets that change with polarity, mains pickup "
                               "aliased by the sampling, settling, drift)",
                               to_string(s.step_kind), s.rms_uT, std::sqrt(s.chi2 / s.dof), s.chi2, s.dof, s.p)});
}

const SensorAnalysis* other_with_vector(const RunAnalysis& run, const std::string& name) {
  for (const auto& s : run.sensors)
    if (s.name != name)
      if (const auto* m = s.model(Model::vector); m && m->ok) return &s;
  return nullptr;
}

}  // namespace

const char* to_string(WarningKind kind) {
  switch (kind) {
    case WarningKind::settle:
      return "settle";
    case WarningKind::ambient_step:
      return "ambient_step";
    case WarningKind::linearity:
      return "linearity";
    case WarningKind::residual_structure:
      return "residual_structure";
    case WarningKind::inhomogeneity:
      return "inhomogeneity";
    case WarningKind::truth_fails:
      return "truth_fails";
  }
  return "?";
}

SensorDiagnostics diagnose_sensor(const SensorAnalysis& a, const SensorSamples& d, const RunRecord& run,
                                  const std::map<int, Eigen::Vector3d>& commanded,
                                  TemperatureCoefficients temperature) {
  SensorDiagnostics g;
  const ModelCalibration* m = a.model(a.scores_model);
  if (m && !m->ok) m = nullptr;
  g.settle = settle_check(d, run, m);
  settle_warnings(g.settle, g.warnings);
  if (a.linearity)
    if (const auto p = linearity_deviation_p(*a.linearity); p && *p < kStructureSignificance)
      g.warnings.push_back({WarningKind::linearity,
                            fmt::format("the scale error changes with the magnitude beyond the noise (χ² p = "
                                        "{:.1e}; largest deviation from a straight line {:.1f} nT, slope {:.0f} ± "
                                        "{:.0f} ppm per 10 µT): a nonlinearity the calibration does not model",
                                        *p, a.linearity->max_deviation_nT, a.linearity->slope_ppm_per_10uT,
                                        a.linearity->slope_sigma_ppm_per_10uT)});
  if (m) {
    g.residual_structure = residual_structure(*m, d, run, commanded);
    structure_warnings(g.residual_structure, g.warnings);
  }
  g.temperature = std::move(temperature);
  return g;
}

void diagnose_run(RunAnalysis& run, const std::map<std::string, SensorSamples>& samples) {
  const RunRecord& r = run.record;
  for (auto& s : run.sensors) {
    TemperatureCoefficients& c = s.diagnostics.temperature;
    const ModelCalibration* m = s.model(Model::vector);
    const SensorAnalysis* other = other_with_vector(run, s.name);
    if (c.estimated && m && m->ok && other && samples.count(s.name) && samples.count(other->name))
      if (const auto T = board_temperature(r.samples.at(s.name), r))
        fit_temperature_offset(c, *T, *m, samples.at(s.name).ambient_raw, other->name, *other->model(Model::vector),
                               samples.at(other->name).ambient_raw, r);
    if (c.estimated)
      if (const store::SensorTruth* t = r.truth.sensor(s.name))
        temperature_truth(c, *t, other ? r.truth.sensor(other->name) : nullptr);
  }
  std::vector<CalibratedSensor> calibrated;
  for (const auto& s : run.sensors) calibrated.push_back({&r.samples.at(s.name), s.model(s.scores_model)});
  run.diagnostics.ambient_steps = ambient_steps(calibrated, r);
  step_warnings(run.diagnostics.ambient_steps, run.diagnostics.warnings);
  if (run.sensors.size() == 2) {
    const SensorAnalysis& a = run.sensors[0];
    const SensorAnalysis& b = run.sensors[1];
    const auto* ma = a.model(Model::vector);
    const auto* mb = b.model(Model::vector);
    if (ma && ma->ok && mb && mb->ok && samples.count(a.name) && samples.count(b.name)) {
      run.diagnostics.sensors_difference = sensors_difference(a.name, calibrated_holdout(*ma, samples.at(a.name), r),
                                                              b.name, calibrated_holdout(*mb, samples.at(b.name), r));
      if (const auto& d = run.diagnostics.sensors_difference; d && d->p < kStructureSignificance)
        run.diagnostics.warnings.push_back(
            {WarningKind::inhomogeneity,
             fmt::format("the two sensors' calibrated fields differ by {:.4f} µT RMS over {} hold-out set points, "
                         "{:.1f}× their noise (χ² p = {:.1e}; mean difference ({:.4f}, {:.4f}, {:.4f}) µT): the "
                         "field is not the same at their positions beyond what each calibration absorbs, or a "
                         "calibration does not hold; a field gradient linear in the coil currents is absorbed in "
                         "each calibration and cannot be seen here",
                         d->rms_uT, d->setpoints, std::sqrt(d->chi2 / d->dof), d->p, d->mean_difference_uT.x(),
                         d->mean_difference_uT.y(), d->mean_difference_uT.z())});
    }
  }
  for (auto& s : run.sensors)
    if (s.truth_checks.size() == s.checks.size())
      for (std::size_t i = 0; i < s.checks.size(); ++i)
        if (s.checks[i].pass && !s.truth_checks[i].pass) {
          // The pass is narrowed to what it measured, not failed: the truth exists only in simulation, and the
          // same data must give the same verdict in the lab (docs/simulation.md, "The truth through the same
          // thresholds").
          Check& c = s.checks[i];
          c.detail = fmt::format(
              "{}passes at the set points it was scored on only: the simulation's true linear calibration fails it "
              "({:.4g} against {:.4g}), so a linear calibration of this sensor does not meet it in general",
              c.detail.empty() ? "" : c.detail + "; ", s.truth_checks[i].value, c.threshold);
          s.diagnostics.warnings.push_back(
              {WarningKind::truth_fails,
               fmt::format("{} passes ({:.4g} against {:.4g}) where the simulation's true calibration fails it "
                           "({:.4g}): the fit absorbs part of what the linear model does not describe (at these "
                           "fields), so the pass says less than it seems",
                           to_string(s.checks[i].name), s.checks[i].value, s.checks[i].threshold,
                           s.truth_checks[i].value)});
        }
  for (const auto& s : run.sensors)
    for (const auto& w : s.diagnostics.warnings)
      run.warnings.push_back(s.name + ": " + to_string(w.kind) + ": " + w.message);
  for (const auto& w : run.diagnostics.warnings)
    run.warnings.push_back(std::string(to_string(w.kind)) + ": " + w.message);
}

}  // namespace hh::analysis
