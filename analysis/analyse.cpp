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

// What every sensor's analysis reads from the run: the record, the thresholds, the cage as simulated and as
// stated, the reference's analysis and the joint fit (null without a reference).
struct RunInputs {
  const RunRecord& run;
  const std::map<std::string, Thresholds>& thresholds;
  const std::optional<CageDeparture>& cage;
  const CageContext& stated;
  const std::optional<ReferenceAnalysis>& reference;
  const JointRun* joint;
};

// What one sensor's analysis gives the run: its analysis, its warnings, its hold-out dwell means (for the
// sensor comparison) and its sorted samples (for the run's diagnostics).
struct SensorOutputs {
  SensorAnalysis analysis;
  std::vector<std::string> warnings;
  std::map<int, Eigen::Vector3d> holdout;
  SensorSamples samples;
};

// The sensor's samples sorted into fit and hold-out, with the counts and the drift correction they carry.
SensorAnalysis counted(const std::string& name, const SensorSamples& d, std::vector<std::string>& warnings) {
  SensorAnalysis a;
  a.name = name;
  a.n_samples = d.n;
  a.flagged = d.flagged;
  a.n_fit = static_cast<std::size_t>(d.fit_raw.cols());
  a.n_holdout = static_cast<std::size_t>(d.hold_raw.cols());
  a.drift.checks_agree_p = d.drift_p;
  a.drift.correction_degree = d.drift_degree;
  a.drift.correction_max_uT = d.drift_correction_max_uT;
  if (d.flagged.total > 0)
    warnings.push_back(name + ": " + describe_flagged(d.flagged) + " excluded from every fit and score");
  return a;
}

// The models fitted against the commanded fields, scored on the hold-out, against the truth where simulated,
// with their budgets. Returns the scale temperature coefficients the diagnostics report.
TemperatureCoefficients fit_commanded_models(SensorOutputs& out, const RunInputs& in) {
  SensorAnalysis& a = out.analysis;
  const SensorSamples& d = out.samples;
  a.models = fit_models(d, a.name, out.warnings);
  a.truth = sensor_truth_view(in.run, a.name, in.cage);
  for (auto& m : a.models) {
    if (!m.ok) continue;
    if (a.n_holdout > 0) m.scores = score(m, d.hold_raw, d.hold_cmd);
    if (a.truth) compare_with_truth(m, *a.truth);
  }
  out.holdout = score_setpoints(a, d, in.run);
  // The board temperature and the scale coefficients first: the budgets' temperature line uses them.
  const auto& records = in.run.samples.at(a.name);
  const std::optional<BoardTemperature> temperature = board_temperature(records, in.run);
  TemperatureCoefficients tempco;
  fit_temperature_scale(tempco, temperature, d, in.run, in.stated.commanded);
  propagate_budgets(a, d, in.run, in.stated, out.warnings,
                    SensorTemperature{temperature ? &*temperature : nullptr, &tempco});
  for (auto& m : a.models)
    if (!in.run.truth.empty()) m.scores_true = true_scores(m, records, in.run, a.name);
  return tempco;
}

// The joint model, scored on its own view (the fitted cage's fields, the readings with its terms removed).
// Returns that view; none without a joint fit of this sensor.
std::optional<JointView> add_joint_model(SensorAnalysis& a, const RunInputs& in) {
  if (!in.joint) return std::nullopt;
  for (const auto& r : in.joint->fit.sensors) {
    if (r.name != a.name) continue;
    JointView view = joint_view(*in.joint, r, in.run, in.stated);
    if (auto m = joint_calibration(*in.joint, a.name, view, in.run, in.stated)) {
      if (a.n_holdout > 0) m->scores = score(*m, view.samples.hold_raw, view.samples.hold_cmd);
      if (!in.run.truth.empty()) m->scores_true = true_scores(*m, view.records, in.run, a.name);
      a.models.push_back(std::move(*m));
    }
    return view;
  }
  return std::nullopt;
}

// The verdict model's step scores, the accuracy claim, the checks (the cage's included) and the verdict. The
// joint model is judged on its own view; every other model on the samples against the commanded fields.
void judge(SensorOutputs& out, const RunInputs& in, const std::optional<JointView>& view,
           TemperatureCoefficients tempco) {
  SensorAnalysis& a = out.analysis;
  const auto t = in.thresholds.find(a.name);
  const Model verdict_model = t != in.thresholds.end() ? t->second.model : Model::vector;
  const bool joint_verdict = verdict_model == Model::joint && view;
  const SensorSamples& dv = joint_verdict ? view->samples : out.samples;
  const CageContext& cv = joint_verdict ? view->context : in.stated;
  if (const ModelCalibration* m = a.model(verdict_model); m && m->ok) {
    score_steps(a, *m, dv, in.run, cv, out.warnings);
    a.verdict_basis = m->accuracy
                          ? m->accuracy->basis
                          : metrology::basis_sentence(accuracy_basis(in.stated), "the calibration's fit points");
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
  a.diagnostics = diagnose_sensor(a, out.samples, in.run, in.stated.commanded, std::move(tempco));
  if (t != in.thresholds.end()) a.checks = evaluate_checks(a, t->second);
  if (in.reference) {
    // Every sensor's claims rest on the cage: a cage the reference contradicts fails them all, naming it.
    if (const ModelCalibration* m = a.model(verdict_model))
      a.reference_magnitude_uT = score_against_reference(*m, dv, in.run);
    const Check c = cage_consistency_check(*in.reference, verdict_model);
    if (!c.pass) a.verdict_basis = "Fails on the cage: " + c.detail + ". " + a.verdict_basis;
    a.checks.push_back(c);
  }
  if (t != in.thresholds.end()) a.truth_checks = truth_checks(a, out.samples, in.run, t->second);
  a.verdict = sensor_verdict(a.checks);
}

// One sensor: fits, scores, truth, drift and orbit, checks and verdict, in that order (each phase reads what
// the one before it produced).
SensorOutputs analyse_sensor(const std::string& name, const RunInputs& in) {
  SensorOutputs out;
  out.samples = sort_samples(in.run.samples.at(name), in.run, in.stated.commanded);
  out.analysis = counted(name, out.samples, out.warnings);
  TemperatureCoefficients tempco = fit_commanded_models(out, in);
  const std::optional<JointView> view = add_joint_model(out.analysis, in);
  judge(out, in, view, std::move(tempco));
  return out;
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
  const RunInputs in{r, thresholds, cage, stated, run.reference, joint ? &*joint : nullptr};
  for (const auto& [name, samples] : r.samples) {
    SensorOutputs out = analyse_sensor(name, in);
    run.sensors.push_back(std::move(out.analysis));
    run.warnings.insert(run.warnings.end(), out.warnings.begin(), out.warnings.end());
    if (!out.holdout.empty()) holdout_means.emplace(name, std::move(out.holdout));
    sorted.emplace(name, std::move(out.samples));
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
