// SPDX-License-Identifier: MIT
#include "analysis/uncertainty_budget.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <set>
#include <stdexcept>

#include <Eigen/LU>
#include <Eigen/QR>

#include "calib/calibrate.hpp"
#include "calib/vector_fit.hpp"
#include "common/sample_flags.hpp"
#include "metrology/symmetric_gauge.hpp"

namespace hh::analysis {
namespace {

using store::SetpointRole;

// Monte Carlo draws for the sources with an input per set point (noise, resolution, drift, reference
// readings). The scalar fits are iterative (a linearised budget needs 14·N + 1 of them); the vector fit is
// linear in its inputs, so its draws are cheap. 1/√(2·draws) is the relative precision of such a σ: 7 % and
// 5 %. The common inputs (coil matrix, ambient, supply gain and offset, temperature) take two refits each at
// ±1σ, without that sampling error: they dominate a stated cage's totals.
constexpr int kScalarDraws = 100;
constexpr int kVectorDraws = 200;

// Each model's own seeded stream of draws, by its place in kCampaignModels (1 diagonal, ..., 4 vector): the same
// draws in every run of every build.
std::uint64_t seed_of(Model kind) {
  const auto* at = std::find(std::begin(kCampaignModels), std::end(kCampaignModels), kind);
  return 1 + static_cast<std::uint64_t>(at - std::begin(kCampaignModels));
}

struct DwellStats {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d variance = Eigen::Vector3d::Zero();  // of one sample
  std::size_t n = 0;
};

DwellStats dwell_stats(const std::vector<Eigen::Vector3d>& samples) {
  DwellStats s;
  s.n = samples.size();
  for (const auto& x : samples) s.mean += x / static_cast<double>(s.n);
  if (s.n > 1) {
    for (const auto& x : samples) s.variance += (x - s.mean).cwiseAbs2();
    s.variance /= static_cast<double>(s.n - 1);
  }
  return s;
}

// Residual variance per axis of the check means about a polynomial in time of the drift model's degree, less
// the checks' own noise: what the drift correction leaves of the ambient, per interval between checks.
Eigen::Vector3d drift_residual_sigma(const std::vector<std::pair<double, DwellStats>>& checks, int degree) {
  const auto K = static_cast<Eigen::Index>(checks.size());
  if (K < degree + 2) return Eigen::Vector3d::Zero();
  const double t0 = checks.front().first, t1 = checks.back().first;
  const double span = t1 > t0 ? t1 - t0 : 1.0;
  Eigen::MatrixXd A(K, degree + 1);
  Eigen::MatrixXd y(K, 3);
  Eigen::Vector3d noise = Eigen::Vector3d::Zero();
  for (Eigen::Index k = 0; k < K; ++k) {
    const auto& [t, s] = checks[std::size_t(k)];
    for (int p = 0; p <= degree; ++p) A(k, p) = std::pow((t - t0) / span, p);
    y.row(k) = s.mean.transpose();
    noise += s.variance / static_cast<double>(std::max<std::size_t>(s.n, 1)) / static_cast<double>(K);
  }
  const Eigen::MatrixXd residual = y - A * A.colPivHouseholderQr().solve(y);
  const Eigen::Vector3d var =
      residual.colwise().squaredNorm().transpose() / static_cast<double>(K - degree - 1) - noise;
  return var.cwiseMax(0.0).cwiseSqrt();
}

metrology::FitParams aligned(const Eigen::Matrix3d& Kc, const Eigen::Vector3d& bc, const metrology::Samples& raw,
                             const metrology::Samples& cmd) {
  const Eigen::Matrix3d R = calib::best_rotation((Kc * raw).colwise() + bc, cmd);
  return {R * Kc, R * bc};
}

// The fit of one model as the analysis runs it, on dwell means; scalar models aligned as they are scored.
metrology::FitFunction fit_function(Model kind, double full_scale) {
  calib::CalibrationOptions o;
  o.compute_coverage = false;
  o.model = kind == Model::diagonal ? calib::Model::diagonal : calib::Model::full;
  switch (kind) {
    case Model::vector:
      return [](const metrology::Samples& raw, const metrology::Samples& cmd, const Eigen::VectorXd&) {
        const calib::VectorCalibration v = calib::fit_vector(raw, cmd);
        return metrology::FitParams{v.Kc, v.bc};
      };
    case Model::diagonal:
      return [o](const metrology::Samples& raw, const metrology::Samples& cmd, const Eigen::VectorXd&) {
        const calib::CalibrationResult r = calib::calibrate(raw, o);
        return aligned(r.Kc, r.bc, raw, cmd);
      };
    case Model::full:
    case Model::known_magnitude:
      return [o, full_scale](const metrology::Samples& raw, const metrology::Samples& cmd, const Eigen::VectorXd& m) {
        const calib::CalibrationResult r = calib::calibrate(raw, m, o);
        return aligned(full_scale * r.Kc, full_scale * r.bc, raw, cmd);
      };
    case Model::automatic:  // resolved to diagonal or full before any budget is propagated
    case Model::joint:      // the joint fit propagates its own lines (analysis/joint_calibration.cpp)
      break;
  }
  throw std::logic_error("no budget for calibration model " + std::string(to_string(kind)));
}

}  // namespace

CageContext cage_context(const RunRecord& run) {
  CageContext c;
  c.cage = stated_cage(run);
  std::array<metrology::SupplyAxis, 3> axes{};
  if (c.cage) {
    axes = c.cage->supplies;
    if (c.cage->uncertainty)
      for (int a = 0; a < 3; ++a) {
        axes[std::size_t(a)].setpoint_gain_sigma = axes[std::size_t(a)].readback_gain_sigma =
            c.cage->uncertainty->current_gain_sigma_relative(a);
        axes[std::size_t(a)].setpoint_offset_sigma_A = axes[std::size_t(a)].readback_offset_sigma_A =
            c.cage->uncertainty->current_offset_sigma_A(a);
        axes[std::size_t(a)].setpoint_polarity_offset_sigma_A =
            c.cage->uncertainty->current_polarity_offset_sigma_A(a);
      }
  }
  for (auto& a : axes) a.has_readback = a.has_readback && !run.readbacks.empty();
  // What the read-backs resolve, from their recorded values (the profile's register scale is the set point's).
  std::array<std::vector<double>, 3> recorded;
  for (const auto& r : run.readbacks) recorded[std::size_t(index_of(r.axis))].push_back(r.current_A);
  for (std::size_t a = 0; a < 3; ++a)
    if (const double step = metrology::observed_step_A(recorded[a]); axes[a].has_readback && step > 0)
      axes[a].readback_step_A = step;
  c.currents = metrology::choose_currents(axes);
  if (!run.reference.empty()) {
    c.reference_name = run.meta_value(store::meta_key::reference_name).value_or("(unnamed)");
    if (const auto scale = run.meta_value(store::meta_key::reference_scale_sigma); scale && !scale->empty())
      c.reference_scale_sigma = std::stod(*scale);
  }
  if (!c.cage) return c;
  std::map<int, Eigen::Vector3d> readback;
  for (const auto& r : run.readbacks) {
    auto [it, fresh] = readback.try_emplace(r.setpoint, Eigen::Vector3d::Constant(std::nan("")));
    it->second(index_of(r.axis)) = r.current_A;
  }
  for (const auto& p : run.setpoints) {
    Eigen::Vector3d I = p.current_A;
    const auto rb = readback.find(p.index);
    bool changed = false;
    for (int a = 0; a < 3; ++a)
      if (c.currents.use_readback[std::size_t(a)] && rb != readback.end() && std::isfinite(rb->second(a))) {
        I(a) = rb->second(a);
        changed = true;
      }
    if (changed) c.commanded[p.index] = p.commanded_uT + c.cage->coil_uT_per_A * (I - p.current_A);
    c.current_A[p.index] = I;
  }
  return c;
}

metrology::FitFunction budget_fit_function(Model kind, double full_scale) { return fit_function(kind, full_scale); }

std::string propagation_description() {
  return "Through the fits the analysis runs, on the fit set points' dwell means: the common inputs (coil matrix, "
         "ambient, supply gain and offset, temperature) by refits at ±1σ of each, the inputs of each set point "
         "by Monte Carlo (JCGM 101:2008), " +
         std::to_string(kScalarDraws) + " draws per source for diagonal, full and known_magnitude, " +
         std::to_string(kVectorDraws) + " for vector";
}

metrology::AccuracyBasis accuracy_basis(const CageContext& cage, bool uses_reference) {
  metrology::AccuracyBasis b;
  if (uses_reference) b.reference = cage.reference_name;
  if (cage.cage && cage.cage->uncertainty) b.cage_uncertainty_source = cage.cage->uncertainty->source;
  return b;
}

namespace {

// The campaign a sensor's budgets propagate through: its fit set points' dwell means and the inputs stated for
// them, gathered phase by phase (points, cage, reference, drift, temperature).
struct BudgetCampaign {
  std::vector<int> fit_points;
  metrology::CampaignPoints pts;
  metrology::Samples cmd;  // the commanded fields of the fit set points
  metrology::CageUncertainty u;
  Eigen::Vector3d raw_sigma;  // the pooled within-dwell σ of one reading
  bool referenced = false;    // a reference |B| at every fit point
};

// The fit set points' dwell means, standard errors and commanded fields. Returns false (with a warning) when no
// dwell has two samples.
bool gather_points(BudgetCampaign& c, const SensorSamples& d, const RunRecord& run, const CageContext& ctx,
                   const std::string& name, std::vector<std::string>& warnings) {
  const auto N = static_cast<Eigen::Index>(c.fit_points.size());
  c.pts.raw_uT.resize(3, N);
  c.pts.raw_sigma_uT.resize(3, N);
  c.pts.current_A.resize(3, N);
  c.cmd.resize(3, N);
  Eigen::Vector3d pooled = Eigen::Vector3d::Zero();
  double dof = 0;
  std::vector<DwellStats> stats;
  for (Eigen::Index i = 0; i < N; ++i) {
    const int index = c.fit_points[std::size_t(i)];
    stats.push_back(dwell_stats(d.raw_by_setpoint.at(index)));
    const auto over = ctx.commanded.find(index);
    c.cmd.col(i) = over != ctx.commanded.end() ? over->second : run.setpoint(index)->commanded_uT;
    c.pts.raw_uT.col(i) = stats.back().mean;
    if (stats.back().n > 1) {
      pooled += stats.back().variance * static_cast<double>(stats.back().n - 1);
      dof += static_cast<double>(stats.back().n - 1);
    }
  }
  if (dof == 0) {
    warnings.push_back(name + ": no dwell with two samples: no uncertainty budget");
    return false;
  }
  c.raw_sigma = (pooled / dof).cwiseSqrt();
  for (Eigen::Index i = 0; i < N; ++i)
    c.pts.raw_sigma_uT.col(i) = c.raw_sigma / std::sqrt(static_cast<double>(stats[std::size_t(i)].n));
  return true;
}

// The cage's coil matrix, currents and stated uncertainty. Returns false (with a warning) when the recorded
// currents do not make the recorded fields through the configured cage: the budget would be of a different
// campaign.
bool gather_cage(BudgetCampaign& c, const CageContext& ctx, const std::string& name,
                 std::vector<std::string>& warnings) {
  if (!ctx.cage) {
    // No cage configuration: the commanded fields stand for themselves (B = I·"current" + 0).
    c.pts.current_A = c.cmd;
    return true;
  }
  const auto N = static_cast<Eigen::Index>(c.fit_points.size());
  c.pts.coil_uT_per_A = ctx.cage->coil_uT_per_A;
  for (Eigen::Index i = 0; i < N; ++i) c.pts.current_A.col(i) = ctx.current_A.at(c.fit_points[std::size_t(i)]);
  c.pts.ambient_uT = (c.cmd - c.pts.coil_uT_per_A * c.pts.current_A).rowwise().mean();
  const double mismatch = (metrology::commanded_fields(c.pts) - c.cmd).colwise().norm().maxCoeff();
  if (mismatch > 1e-2 * c.cmd.colwise().norm().maxCoeff()) {
    warnings.push_back(name +
                       ": the recorded currents do not make the recorded commanded fields through the "
                       "configured coil matrix (up to " +
                       std::to_string(mismatch) + " µT apart): no uncertainty budget");
    return false;
  }
  c.u.offset_follows_polarity = ctx.cage->offset_follows_polarity;
  if (const auto& s = ctx.cage->uncertainty) {
    c.u.coil_matrix_covariance = metrology::coil_covariance_per_element(s->matrix_sigma_uT_per_A);
    c.u.ambient_sigma_uT = s->ambient_sigma_uT;
    c.u.current_gain_sigma = ctx.currents.gain_sigma;
    c.u.current_offset_sigma_A = ctx.currents.offset_sigma_A;
    c.u.current_polarity_offset_sigma_A = ctx.currents.polarity_offset_sigma_A;
    c.u.current_resolution_sigma_A = ctx.currents.resolution_sigma_A;
  }
  return true;
}

// A scalar reference's |B| at every fit point: the scalar fits' magnitudes, with its own σ (the `reference`
// line); the cage's errors then reach those fits through the directions only.
void gather_reference(BudgetCampaign& c, const RunRecord& run, const CageContext& ctx) {
  const auto N = static_cast<Eigen::Index>(c.fit_points.size());
  Eigen::VectorXd reference(N);
  double reference_var = 0;
  for (Eigen::Index i = 0; i < N; ++i) {
    const auto r = run.reference.find(c.fit_points[std::size_t(i)]);
    if (r == run.reference.end()) return;
    reference(i) = r->second.magnitude_uT;
    reference_var += r->second.sigma_uT * r->second.sigma_uT / static_cast<double>(N);
  }
  if (N == 0 || run.reference.empty()) return;
  c.referenced = true;
  c.pts.reference_magnitude_uT = reference;
  c.u.reference_sigma_uT = std::sqrt(reference_var);
  c.u.reference_scale_sigma = ctx.reference_scale_sigma;
}

// The drift correction's residual, per interval between ambient checks.
void gather_drift(BudgetCampaign& c, const SensorSamples& d, const RunRecord& run, const std::string& name) {
  std::map<int, std::vector<Eigen::Vector3d>> ambient;
  for (const auto& s : run.samples.at(name))
    if (const auto* p = run.setpoint(s.setpoint); s.flags == 0 && p && p->role == SetpointRole::ambient)
      ambient[s.setpoint].push_back(s.field_uT);
  std::vector<std::pair<double, DwellStats>> checks;
  for (const auto& [index, samples] : ambient) {
    const auto* p = run.setpoint(index);
    checks.emplace_back(0.5 * (p->t_start_s + p->t_end_s), dwell_stats(samples));
  }
  std::sort(checks.begin(), checks.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  c.u.drift_sigma_uT = drift_residual_sigma(checks, d.drift_degree);
  if (c.u.drift_sigma_uT.isZero()) return;
  for (const int index : c.fit_points) {
    const double t = run.setpoint(index)->t_start_s;
    const auto later = std::lower_bound(checks.begin(), checks.end(), t,
                                        [](const auto& check, double time) { return check.first < time; });
    c.pts.drift_interval.push_back(static_cast<int>(std::max<std::ptrdiff_t>(0, later - checks.begin() - 1)));
  }
}

// The board's temperature change over the fit set points, where it is measured.
void gather_temperature(BudgetCampaign& c, const SensorSamples& d, const RunRecord& run,
                        const SensorTemperature& temperature) {
  if (!temperature.board) return;
  const auto N = static_cast<Eigen::Index>(c.fit_points.size());
  Eigen::VectorXd dT(N);
  for (Eigen::Index i = 0; i < N; ++i) {
    const auto* p = run.setpoint(c.fit_points[std::size_t(i)]);
    dT(i) = temperature.board->smoothed(0.5 * (p->t_start_s + p->t_end_s));
  }
  dT.array() -= dT.mean();
  c.pts.temperature_change_C = dT;
  Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  for (const auto& [index, raw] : d.ambient_raw) zero += raw / static_cast<double>(d.ambient_raw.size());
  c.pts.zero_field_raw_uT = zero;
  const TemperatureCoefficients* tc = temperature.coefficients;
  c.u.sensor_scale_tempco_sigma_per_C =
      tc && tc->estimated
          ? Eigen::Vector3d((tc->scale_per_C.cwiseAbs2() + tc->scale_sigma_per_C.cwiseAbs2()).cwiseSqrt())
          : Eigen::Vector3d::Constant(kUnmodelledScaleTempcoPerC);
}

// The hold-out set points' commanded fields: where the reading accuracy is stated.
metrology::Samples holdout_fields(const SensorSamples& d, const RunRecord& run, const CageContext& ctx) {
  const std::set<int> hold(d.hold_setpoint.begin(), d.hold_setpoint.end());
  metrology::Samples fields(3, static_cast<Eigen::Index>(hold.size()));
  Eigen::Index k = 0;
  for (const int index : hold) {
    const auto over = ctx.commanded.find(index);
    fields.col(k++) = over != ctx.commanded.end() ? over->second : run.setpoint(index)->commanded_uT;
  }
  return fields;
}

// One model's budget, symmetric-gauge σ and reading accuracy through the gathered campaign.
void budget_model(ModelCalibration& m, const BudgetCampaign& c, const CageContext& ctx,
                  const metrology::Samples& hold_fields) {
  double full_scale = 1;
  if (m.kind == Model::full) {
    // The full model's scale is the free fit's (see calibrations.cpp), fixed at its nominal value.
    calib::CalibrationOptions o;
    o.compute_coverage = false;
    const Eigen::VectorXd mags = metrology::commanded_magnitudes(c.pts);
    const double free_det = calib::calibrate(c.pts.raw_uT, o).Kc.determinant();
    full_scale = std::cbrt(free_det / calib::calibrate(c.pts.raw_uT, mags, o).Kc.determinant());
  }
  metrology::PropagationOptions o;
  o.method = metrology::Propagation::monte_carlo;
  o.draws = m.kind == Model::vector ? kVectorDraws : kScalarDraws;
  o.random_seed = seed_of(m.kind);
  m.budget = metrology::propagate_budget(fit_function(m.kind, full_scale), c.pts, c.u, o);
  const metrology::FitParams at{m.alignment * m.Kc, m.alignment * m.bc};
  if (m.kind != Model::vector) {
    m.symmetric = metrology::symmetric_gauge(at);
    const metrology::Matrix12d cov = metrology::symmetric_gauge_covariance(at, m.budget->total_covariance);
    m.sigma_total_Kc_symmetric = metrology::sigma_Kc_of(cov);
    m.sigma_total_bc_symmetric = metrology::sigma_bc_of(cov);
  }
  // The scalar fits' magnitudes come from the reference where there is one.
  const bool scalar_magnitudes = m.kind == Model::full || m.kind == Model::known_magnitude;
  const metrology::AccuracyBasis b = accuracy_basis(ctx, scalar_magnitudes && c.referenced);
  m.accuracy = hold_fields.cols() == 0
                   ? metrology::reading_accuracy_at_magnitude(at, m.budget->total_covariance, c.raw_sigma, m.H0, b)
                   : metrology::reading_accuracy(at, m.budget->total_covariance, c.raw_sigma, hold_fields, b,
                                                 "hold-out set points");
}

}  // namespace

void propagate_budgets(SensorAnalysis& a, const SensorSamples& d, const RunRecord& run, const CageContext& ctx,
                       std::vector<std::string>& warnings, const SensorTemperature& temperature) {
  BudgetCampaign c;
  for (const auto& [index, samples] : d.raw_by_setpoint)
    if (const auto* p = run.setpoint(index); p && p->role == SetpointRole::fit && samples.size() > 0)
      c.fit_points.push_back(index);
  if (c.fit_points.empty()) return;
  if (!gather_points(c, d, run, ctx, a.name, warnings) || !gather_cage(c, ctx, a.name, warnings)) return;
  gather_reference(c, run, ctx);
  gather_drift(c, d, run, a.name);
  gather_temperature(c, d, run, temperature);
  const metrology::Samples hold_fields = holdout_fields(d, run, ctx);
  for (auto& m : a.models) {
    if (!m.ok || m.kind == Model::joint) continue;  // the joint fit propagates its own
    try {
      budget_model(m, c, ctx, hold_fields);
    } catch (const std::exception& e) {
      m.budget.reset();
      m.accuracy.reset();
      warnings.push_back(a.name + ": " + to_string(m.kind) + ": no uncertainty budget: " + e.what());
    }
  }
}

}  // namespace hh::analysis
