// SPDX-License-Identifier: MIT
#include "analysis/analyse.hpp"

#include <fmt/format.h>

#include "analysis/cage_consistency.hpp"
#include "analysis/calibrations.hpp"
#include "analysis/checks.hpp"
#include "analysis/diagnose.hpp"
#include "analysis/joint_calibration.hpp"
#include "analysis/scoring.hpp"
#include "analysis/sensor_samples.hpp"
#include "analysis/step_scores.hpp"
#include "analysis/temperature_coefficients.hpp"
#include "analysis/true_scores.hpp"
#include "analysis/truth_checks.hpp"
#include "analysis/truth_comparison.hpp"
#include "analysis/uncertainty_budget.hpp"
#include "analysis/verdict.hpp"
#include "common/sample_flags.hpp"

namespace hh::analysis {
namespace {

// One sensor: fits, scores, truth, drift and orbit, checks and verdict. Hold-out dwell means go to `holdout`.
SensorAnalysis analyse_sensor(const std::string& name, const RunRecord& run,
                              const std::map<std::string, Thresholds>& thresholds,
                              const std::optional<CageDeparture>& cage, const CageContext& stated,
                              const std::optional<ReferenceAnalysis>& reference, const JointRun* joint,
                              std::vector<std::string>& warnings, std::map<int, Eigen::Vector3d>& holdout,
                              SensorSamples& d) {
  SensorAnalysis a;
  a.name = name;
  d = sort_samples(run.samples.at(name), run, stated.commanded);
  a.n_samples = d.n;
  a.flagged = d.flagged;
  a.n_fit = static_cast<std::size_t>(d.fit_raw.cols());
  a.n_holdout = static_cast<std::size_t>(d.hold_raw.cols());
  a.drift.checks_agree_p = d.drift_p;
  a.drift.correction_degree = d.drift_degree;
  a.drift.correction_max_uT = d.drift_correction_max_uT;
  if (d.flagged.total > 0)
    warnings.push_back(name + ": " + describe_flagged(d.flagged) + " excluded from every fit and score");

  a.models = fit_models(d, name, warnings);
  a.truth = sensor_truth_view(run, name, cage);
  for (auto& m : a.models) {
    if (!m.ok) continue;
    if (a.n_holdout > 0) m.scores = score(m, d.hold_raw, d.hold_cmd);
    if (a.truth) compare_with_truth(m, *a.truth);
  }
  holdout = score_setpoints(a, d, run);
  // The board temperature and the scale coefficients first: the budgets' temperature line uses them.
  const std::optional<BoardTemperature> temperature = board_temperature(run.samples.at(name), run);
  TemperatureCoefficients tempco;
  fit_temperature_scale(tempco, temperature, d, run, stated.commanded);
  propagate_budgets(a, d, run, stated, warnings, SensorTemperature{temperature ? &*temperature : nullptr, &tempco});
  for (auto& m : a.models)
    if (!run.truth.empty()) m.scores_true = true_scores(m, run.samples.at(name), run, name);

  // The joint model: scored on its own view (the fitted cage's fields, the readings with its terms removed).
  std::optional<JointView> view;
  if (joint)
    for (const auto& r : joint->fit.sensors)
      if (r.name == name) {
        view = joint_view(*joint, r, run, stated);
        if (auto m = joint_calibration(*joint, name, *view, run, stated)) {
          if (a.n_holdout > 0) m->scores = score(*m, view->samples.hold_raw, view->samples.hold_cmd);
          if (!run.truth.empty()) m->scores_true = true_scores(*m, view->records, run, name);
          a.models.push_back(std::move(*m));
        }
      }

  const auto t = thresholds.find(name);
  const Model verdict_model = t != thresholds.end() ? t->second.model : Model::vector;
  // The joint model is judged on its own view; every other model on the samples against the commanded fields.
  const bool joint_verdict = verdict_model == Model::joint && view;
  const SensorSamples& dv = joint_verdict ? view->samples : d;
  const CageContext& cv = joint_verdict ? view->context : stated;
  if (const ModelCalibration* m = a.model(verdict_model); m && m->ok) {
    score_steps(a, *m, dv, run, cv, warnings);
    a.verdict_basis = m->accuracy ? m->accuracy->basis
                                  : metrology::basis_sentence(accuracy_basis(stated), "the calibration's fit points");
  }
  // With a reference the accuracy claim is the joint model's, whatever the thresholds judge.
  a.claim_model = verdict_model;
  if (const ModelCalibration* m = a.model(Model::joint); m && m->ok && m->accuracy) {
    a.claim_model = Model::joint;
    a.verdict_basis = m->accuracy->basis;
  }
  if (const ModelCalibration* m = a.model(verdict_model); m && m->ok && a.n_holdout > 0) {
    const calib::Samples h = apply(*m, dv.hold_raw);
    for (Eigen::Index i = 0; i < h.cols(); ++i)
      a.magnitude_residuals_uT.push_back(h.col(i).norm() - dv.hold_cmd.col(i).norm());
  }
  a.diagnostics = diagnose_sensor(a, d, run, stated.commanded, std::move(tempco));
  if (t != thresholds.end()) a.checks = evaluate_checks(a, t->second);
  if (reference) {
    // Every sensor's claims rest on the cage: a cage the reference contradicts fails them all, naming it.
    if (const ModelCalibration* m = a.model(verdict_model))
      a.reference_magnitude_uT = score_against_reference(*m, dv, run);
    const Check c = cage_consistency_check(*reference, verdict_model);
    if (!c.pass) a.verdict_basis = "Fails on the cage: " + c.detail + ". " + a.verdict_basis;
    a.checks.push_back(c);
  }
  if (t != thresholds.end()) a.truth_checks = truth_checks(a, d, run, t->second);
  a.verdict = sensor_verdict(a.checks);
  return a;
}

}  // namespace

const ModelCalibration* SensorAnalysis::model(Model kind) const {
  for (const auto& m : models)
    if (m.kind == kind) return &m;
  return nullptr;
}

std::string flag_kinds(const FlaggedCounts& f) {
  std::string kinds;
  for (const auto& [n, kind] :
       {std::pair{f.saturated, kSampleSaturated}, {f.stale, kSampleStale}, {f.frozen, kSampleFrozen}})
    if (n) kinds += fmt::format("{}{} {}", kinds.empty() ? "" : ", ", n, sample_flag_name(kind));
  return kinds;
}

std::string describe_flagged(const FlaggedCounts& f) {
  return fmt::format("{} flagged samples ({})", f.total, flag_kinds(f));
}

RunAnalysis analyse(RunRecord record) {
  RunAnalysis run;
  run.record = std::move(record);
  const RunRecord& r = run.record;
  const auto thresholds = parse_thresholds(r);
  const auto cage = cage_departure(r);
  const CageContext stated = cage_context(r);
  run.propagation = propagation_description();
  run.current_choice = stated.currents.explanation;
  if (stated.cage && stated.cage->uncertainty) run.cage_uncertainty_source = stated.cage->uncertainty->source;
  run.reference = analyse_reference(r, stated, run.warnings);
  // The joint fit of the cage and every sensor, where the run has reference readings; its cage takes the place of
  // the linear |B|² fit in the consistency check.
  std::string joint_refusal;
  const std::optional<JointRun> joint = fit_joint_run(r, stated, run.warnings, joint_refusal);
  if (joint) {
    // The noise component that dominates each channel's dwell means, where it is not the white noise.
    if (auto w =
            noise_warning("the scalar reference", std::span(&joint->fit.cage.reference_noise, 1), joint->mains_hz))
      run.warnings.push_back(std::move(*w));
    for (const auto& s : joint->fit.sensors)
      if (auto w = noise_warning(s.name, s.noise, joint->mains_hz)) run.warnings.push_back(std::move(*w));
  }
  if (run.reference) {
    run.reference->joint_refusal = joint_refusal;
    if (joint) {
      run.reference->joint = joint_cage_analysis(*joint, stated, r);
      run.reference->consistency =
          joint_consistency(*run.reference->joint, stated, run.reference->cage_name, run.reference->scale_sigma);
      run.reference->consistency_refusal.clear();
    }
  }
  std::map<std::string, std::map<int, Eigen::Vector3d>> holdout_means;  // for the sensor comparison
  std::map<std::string, SensorSamples> sorted;                          // for the run's diagnostics
  for (const auto& [name, samples] : r.samples) {
    std::map<int, Eigen::Vector3d> holdout;
    run.sensors.push_back(analyse_sensor(name, r, thresholds, cage, stated, run.reference, joint ? &*joint : nullptr,
                                         run.warnings, holdout, sorted[name]));
    if (!holdout.empty()) holdout_means.emplace(name, std::move(holdout));
  }
  run.sensors_compared_uT = compare_sensors(holdout_means);
  diagnose_run(run, sorted);
  run.verdict = run_verdict(r.status(), run.sensors);
  // A sensor of a run that did not finish has not been through the whole plan: its checks are shown, but it
  // neither passes nor fails.
  if (r.status() != store::RunStatus::complete)
    for (auto& s : run.sensors) s.verdict = Verdict::incomplete;
  return run;
}

RunAnalysis analyse(const store::RunStore& store) { return analyse(load_run(store)); }

}  // namespace hh::analysis
