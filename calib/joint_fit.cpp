// SPDX-License-Identifier: MIT
#include "calib/joint_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>
#include <set>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>

#include "calib/errors.hpp"
#include "calib/joint_model.hpp"
#include "calib/joint_outputs.hpp"
#include "calib/joint_solver.hpp"
#include "calib/temperature_vector_fit.hpp"
#include "calib/vector_fit.hpp"

namespace hh::calib {
namespace {

using joint::Layout;
using joint::Problem;
using joint::SensorTerms;
using joint::Solution;

constexpr double kArcsecPerRad = 180.0 * 3600.0 / std::numbers::pi;

// "chi-square X for D dof, p = P".
std::string test_text(double chi2, int dof, double p) {
  char buf[96];
  if (p < 1e-6)
    std::snprintf(buf, sizeof buf, "chi-square %.1f for %d dof, p < 1e-6", chi2, dof);
  else
    std::snprintf(buf, sizeof buf, "chi-square %.1f for %d dof, p = %.3g", chi2, dof, p);
  return buf;
}

std::vector<std::string> names_of(const std::vector<JointSensor>& sensors) {
  std::vector<std::string> n;
  for (const auto& s : sensors) n.push_back(s.name);
  return n;
}

// Every dwell carries a board temperature, and it varies enough to tell a temperature coefficient from the
// scale and offset themselves (kMinTemperatureSpreadC, the temperature vector fit's own limit).
bool sensor_has_temperature(const JointSensor& s) {
  int with = 0, without = 0;
  double sum = 0, sum2 = 0;
  for (const auto& d : s.dwells)
    if (d) {
      if (!std::isfinite(d->temperature_C)) {
        ++without;
        continue;
      }
      ++with;
      sum += d->temperature_C;
      sum2 += d->temperature_C * d->temperature_C;
    }
  if (with < 2 || without > 0) return false;
  const double var = (sum2 - sum * sum / with) / (with - 1);
  return std::sqrt(std::max(0.0, var)) >= kMinTemperatureSpreadC;
}

// The campaign as the model sees it; sensors' white variances pooled from their dwells' scatter.
Problem build_problem(const std::vector<JointSetpoint>& setpoints, const std::vector<JointSensor>& sensors,
                      const JointOptions& options, int max_degree) {
  Problem p;
  p.setpoints = setpoints;
  p.sensors = static_cast<int>(sensors.size());
  const auto M = setpoints.size();
  p.time_order.resize(M);
  std::iota(p.time_order.begin(), p.time_order.end(), 0);
  std::stable_sort(p.time_order.begin(), p.time_order.end(),
                   [&](int a, int b) { return setpoints[std::size_t(a)].t_s < setpoints[std::size_t(b)].t_s; });
  p.t_first_s = setpoints[std::size_t(p.time_order.front())].t_s;
  p.t_last_s = setpoints[std::size_t(p.time_order.back())].t_s;
  p.legendre.resize(static_cast<Eigen::Index>(M), max_degree + 1);
  for (std::size_t k = 0; k < M; ++k)
    p.legendre.row(static_cast<Eigen::Index>(k)) =
        joint::legendre_at(setpoints[k].t_s, p.t_first_s, p.t_last_s, max_degree).transpose();
  std::vector<Eigen::Vector3d> white(sensors.size(), Eigen::Vector3d::Zero());
  for (std::size_t s = 0; s < sensors.size(); ++s) {
    Eigen::Vector3d ss = Eigen::Vector3d::Zero();
    double dof = 0;
    for (const auto& d : sensors[s].dwells)
      if (d && d->scatter_dof > 0) {
        ss += d->scatter_ss_uT2;
        dof += d->scatter_dof;
      }
    if (dof > 0) white[s] = ss / dof;
    std::vector<double> dT(M, std::numeric_limits<double>::quiet_NaN());
    for (std::size_t k = 0; k < M; ++k)
      if (const auto& d = sensors[s].dwells[k]) dT[k] = d->temperature_C - options.reference_temperature_C;
    p.delta_T.push_back(std::move(dT));
  }
  for (std::size_t k = 0; k < M; ++k) {
    const JointSetpoint& sp = setpoints[k];
    if (sp.reference_uT)
      p.observations.push_back({int(k), 0, *sp.reference_uT, sp.reference_sigma_uT * sp.reference_sigma_uT});
    for (std::size_t s = 0; s < sensors.size(); ++s)
      if (const auto& d = sensors[s].dwells[k])
        for (int a = 0; a < 3; ++a)
          p.observations.push_back(
              {int(k), 1 + 3 * int(s) + a, d->mean_uT(a), white[s](a) / std::max(1, d->samples)});
  }
  return p;
}

void validate(const std::vector<JointSetpoint>& setpoints, const std::vector<JointSensor>& sensors,
              const JointOptions& o) {
  if (setpoints.empty()) throw CalibrationRefused("joint fit: no set points");
  int references = 0;
  for (std::size_t k = 0; k < setpoints.size(); ++k) {
    const auto& sp = setpoints[k];
    if (!std::isfinite(sp.t_s) || !sp.currents_A.allFinite())
      throw CalibrationRefused("joint fit: set point " + std::to_string(k + 1) +
                               " has a time or current that is not finite");
    if (sp.reference_uT) {
      if (!std::isfinite(*sp.reference_uT) || !(*sp.reference_uT > 0) || !(sp.reference_sigma_uT > 0) ||
          !std::isfinite(sp.reference_sigma_uT))
        throw CalibrationRefused("joint fit: set point " + std::to_string(k + 1) +
                                 ": the reference's |B| must be finite and > 0 with a σ > 0");
      ++references;
    }
  }
  if (references == 0)
    throw CalibrationRefused("joint fit: no scalar-reference readings: |B| is what fixes the cage's scale");
  if (references < 12)
    throw CalibrationRefused("joint fit: " + std::to_string(references) +
                             " scalar-reference readings cannot determine the cage (at least 12)");
  if (!(o.configured_coil_matrix_uT_per_A.determinant() > 0) || !o.configured_coil_matrix_uT_per_A.allFinite())
    throw CalibrationRefused("joint fit: the configured coil matrix must be finite with a positive determinant");
  for (const auto& s : sensors) {
    if (s.dwells.size() != setpoints.size())
      throw CalibrationRefused("joint fit: sensor " + s.name + " has " + std::to_string(s.dwells.size()) +
                               " dwells for " + std::to_string(setpoints.size()) + " set points");
    int n = 0;
    for (const auto& d : s.dwells)
      if (d) {
        if (!d->mean_uT.allFinite() || d->samples < 1 || !d->scatter_ss_uT2.allFinite() || d->scatter_dof < 0)
          throw CalibrationRefused("joint fit: sensor " + s.name +
                                   " has a dwell that is not finite or has no samples");
        ++n;
      }
    if (n < 20)
      throw CalibrationRefused("joint fit: sensor " + s.name + " has " + std::to_string(n) +
                               " dwells, too few for its calibration (at least 20)");
  }
}

// Offsets per polarity the design can separate: points at zero current on the axis (the ambient without them), at
// least two current magnitudes in that polarity (else the offset is a scale), and sensors: |B| alone cannot tell
// an offset common to both polarities from the ambient (a shift of A across |A| changes no coils-off reading), the
// vector readings at the coils-off points can.
std::array<std::array<bool, 2>, 3> separable_offsets(const Problem& p, bool wanted) {
  std::array<std::array<bool, 2>, 3> out{};
  if (!wanted || p.sensors == 0) return out;
  std::vector<bool> observed(p.setpoints.size(), false);
  for (const auto& o : p.observations) observed[std::size_t(o.setpoint)] = true;
  for (std::size_t a = 0; a < 3; ++a) {
    bool zero = false;
    std::array<std::set<double>, 2> magnitudes;
    for (std::size_t k = 0; k < p.setpoints.size(); ++k) {
      if (!observed[k]) continue;
      const double i = p.setpoints[k].currents_A(static_cast<Eigen::Index>(a));
      if (i == 0)
        zero = true;
      else
        magnitudes[i > 0 ? 0 : 1].insert(std::abs(i));
    }
    for (std::size_t s = 0; s < 2; ++s) out[a][s] = zero && magnitudes[s].size() >= 2;
  }
  return out;
}

// Start: the configured cage in the gauge (C = Q0·R0, R0 upper triangular), each sensor from a linear fit of its
// dwell means against the fields that cage makes.
struct Start {
  Eigen::Matrix3d Q0;
  Eigen::VectorXd theta;
};
Start start_values(const Problem& p, const Layout& layout, const JointOptions& o,
                   const std::vector<JointSensor>& sensors) {
  const Eigen::HouseholderQR<Eigen::Matrix3d> qr(o.configured_coil_matrix_uT_per_A);
  Eigen::Matrix3d Q = qr.householderQ();
  Eigen::Matrix3d R = qr.matrixQR().triangularView<Eigen::Upper>();
  for (int k = 0; k < 3; ++k)
    if (R(k, k) < 0) {
      R.row(k) *= -1;
      Q.col(k) *= -1;
    }
  Start s;
  s.Q0 = Q;
  s.theta = Eigen::VectorXd::Zero(layout.size);
  for (std::size_t k = 0; k < 6; ++k)
    s.theta(static_cast<Eigen::Index>(k)) = R(joint::kUpper[k][0], joint::kUpper[k][1]);
  s.theta.segment<3>(layout.ambient) = Q.transpose() * o.configured_ambient_uT;
  for (std::size_t si = 0; si < sensors.size(); ++si) {
    std::vector<Eigen::Index> rows;
    for (std::size_t k = 0; k < p.setpoints.size(); ++k)
      if (sensors[si].dwells[k]) rows.push_back(static_cast<Eigen::Index>(k));
    Eigen::MatrixXd X(static_cast<Eigen::Index>(rows.size()), 4);
    Eigen::MatrixXd Y(static_cast<Eigen::Index>(rows.size()), 3);
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const auto k = static_cast<std::size_t>(rows[r]);
      const Eigen::Vector3d B = R * p.setpoints[k].currents_A + s.theta.segment<3>(layout.ambient);
      X.row(static_cast<Eigen::Index>(r)) << B.transpose(), 1.0;
      Y.row(static_cast<Eigen::Index>(r)) = sensors[si].dwells[k]->mean_uT.transpose();
    }
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> lq(X);
    if (lq.rank() < 4)
      throw CalibrationRefused("joint fit: the fields at sensor " + sensors[si].name +
                               "'s dwells do not span three dimensions");
    const Eigen::MatrixXd beta = lq.solve(Y);  // 4 x 3: reading = Kᵀ-rows
    const int base = layout.sensors[si].base;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) s.theta(base + 3 * r + c) = beta(c, r);
      s.theta(base + 9 + r) = beta(3, r);
    }
  }
  return s;
}

struct Fit {
  Layout layout;
  Solution solution;
  joint::NoiseState noise;  // as estimated after the last solve
  joint::NoiseState used;   // the one the last solve was whitened with
  joint::Robust robust;
};

// Solve, update the noise model from the residuals, again, up to `rounds` times; the covariance at the end.
Fit fit_with_noise(const Problem& p, const Layout& layout, Eigen::VectorXd theta, joint::NoiseState noise, int rounds,
                   const JointOptions& o, const std::vector<std::string>& names, int& iterations) {
  Fit f;
  f.layout = layout;
  for (int r = 0; r < rounds; ++r) {
    f.used = noise;
    f.solution = joint::solve(p, layout, theta, joint::Whitener(p, noise), o.max_iterations, names);
    iterations += f.solution.iterations;
    theta = f.solution.theta;
    joint::NoiseState next =
        o.common_drift ? joint::estimate_noise(p, f.solution, joint::ambient_gains(p, layout, theta), o.hac_lags)
                       : joint::estimate_noise(p, f.solution);
    double change = 0;
    {
      const double a = std::sqrt(next.common + next.common_nugget), b = std::sqrt(noise.common + noise.common_nugget);
      change = std::abs(a - b) / std::max({a, b, 1e-6});
    }
    for (int c = 0; c < p.channels(); ++c) {
      const double a = std::sqrt(next.excess(c)), b = std::sqrt(noise.excess(c));
      change = std::max(change, std::abs(a - b) / std::max({a, b, 1e-6}));
    }
    noise = std::move(next);
    if (change < 0.02 && r > 0) break;
  }
  f.noise = std::move(noise);
  f.robust = joint::robust_covariance(p, f.solution, o.hac_lags);
  return f;
}

std::vector<int> block(int first, int n) {
  std::vector<int> v;
  if (first < 0) return v;
  for (int k = 0; k < n; ++k) v.push_back(first + k);
  return v;
}

// A sensor channel's 1/f noise: its observations in time order, their instants, the level measured from the
// residuals (noise_model.hpp, flicker_level) and the band it is carried over, 1/horizon … the frequency where
// the short-range model's AR(1) part takes over.
struct FlickerChannel {
  std::vector<Eigen::Index> index;
  Eigen::VectorXd t_s;
  double level_uT2 = 0, low_hz = 0, high_hz = 0;
};

std::vector<FlickerChannel> flicker_channels(const Problem& p, const Fit& f, const JointOptions& o) {
  std::vector<FlickerChannel> out(std::size_t(p.channels()));
  if (!(o.flicker_horizon_s > 0) || f.noise.empty()) return out;
  const joint::Series series = joint::series_of(p);
  for (std::size_t c = 1; c < out.size(); ++c) {  // the sensors' channels; the reference's is its statement
    auto& fc = out[c];
    fc.index = series.index[c];
    const auto n = static_cast<Eigen::Index>(fc.index.size());
    if (n < 16) continue;
    fc.t_s.resize(n);
    Eigen::VectorXd r(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& ob = p.observations[std::size_t(fc.index[std::size_t(i)])];
      fc.t_s(i) = p.setpoints[std::size_t(ob.setpoint)].t_s;
      r(i) = f.solution.residual(fc.index[std::size_t(i)]);
    }
    const double span = fc.t_s(n - 1) - fc.t_s(0);
    if (!(span > 0)) continue;
    const double spacing = span / double(n - 1);
    const double nugget = f.noise.nugget[c], ar = f.noise.ar[c], rho = f.noise.rho[c];
    // The level from the Allan variance above what the independent parts (white, per dwell) explain: the drift
    // the AR(1) part describes over a few set points is, at longer times, that same slow noise.
    Eigen::MatrixXd V = Eigen::MatrixXd::Zero(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
      V(i, i) = p.observations[std::size_t(fc.index[std::size_t(i)])].v_white + nugget + (rho > 0 ? 0.0 : ar);
    const double tau_s = rho > 0 ? spacing / -std::log(rho) : spacing;
    fc.level_uT2 = flicker_level(fc.t_s, r, V, 2 * spacing).level_uT2;
    fc.low_hz = 1.0 / o.flicker_horizon_s;
    fc.high_hz = 1.0 / (2 * std::numbers::pi * tau_s);
  }
  return out;
}

// The budget lines in θ-space (P x P each, kJointLines order; cage_coil_matrix is added in output space).
std::array<Eigen::MatrixXd, kJointLines.size()> theta_lines(const Problem& p, const Fit& f, const JointOptions& o,
                                                            const std::vector<FlickerChannel>& flicker) {
  const Layout& L = f.layout;
  const auto P = static_cast<Eigen::Index>(L.size);
  std::array<Eigen::MatrixXd, kJointLines.size()> lines;
  for (auto& l : lines) l = Eigen::MatrixXd::Zero(P, P);
  std::vector<int> nonlinear, thermal;
  for (const auto& s : L.sensors) {
    for (int i : block(s.quadratic, 3)) nonlinear.push_back(i);
    for (int i : block(s.cubic, 3)) nonlinear.push_back(i);
    for (int i : block(s.alpha, 3)) thermal.push_back(i);
    for (int i : block(s.beta, 3)) thermal.push_back(i);
  }
  std::vector<bool> is_kappa(std::size_t(P), false);
  for (int i : nonlinear) is_kappa[std::size_t(i)] = true;
  for (int i : thermal) is_kappa[std::size_t(i)] = true;
  std::vector<int> psi;
  for (int i = 0; i < P; ++i)
    if (!is_kappa[std::size_t(i)]) psi.push_back(i);
  const auto np = static_cast<Eigen::Index>(psi.size());
  const Eigen::MatrixXd& H = f.solution.H;
  const bool correlated = f.robust.correlated;
  // X = Σ⁻¹·J: the estimator is δθ = H⁻¹·Xᵀ·δy, so a source of covariance V gives H⁻¹·Xᵀ·V·X·H⁻¹.
  Eigen::MatrixXd Xp(f.solution.J.rows(), np), Hpp(np, np), Spp = Eigen::MatrixXd::Zero(np, np);
  for (Eigen::Index a = 0; a < np; ++a) {
    Xp.col(a) = f.solution.J.col(psi[std::size_t(a)]);
    for (Eigen::Index b = 0; b < np; ++b) {
      Hpp(a, b) = H(psi[std::size_t(a)], psi[std::size_t(b)]);
      if (correlated) Spp(a, b) = f.robust.S(psi[std::size_t(a)], psi[std::size_t(b)]);
    }
  }
  joint::Whitener(p, f.used).adjoint(Xp);
  const Eigen::MatrixXd Hc = Hpp.ldlt().solve(Eigen::MatrixXd::Identity(np, np));
  auto embed = [&](const Eigen::MatrixXd& m) {
    Eigen::MatrixXd out = Eigen::MatrixXd::Zero(P, P);
    for (Eigen::Index a = 0; a < np; ++a)
      for (Eigen::Index b = 0; b < np; ++b) out(psi[std::size_t(a)], psi[std::size_t(b)]) = m(a, b);
    return out;
  };
  auto diagonal_source = [&](auto variance_of) {
    Eigen::VectorXd v(Xp.rows());
    for (std::size_t k = 0; k < p.observations.size(); ++k)
      v(static_cast<Eigen::Index>(k)) = variance_of(p.observations[k]);
    const Eigen::MatrixXd Xv = Xp.array().colwise() * v.cwiseMax(0.0).cwiseSqrt().array();
    return Eigen::MatrixXd(Hc * (Xv.transpose() * Xv) * Hc);
  };
  // White and per-dwell parts as modelled; the drift line is the rest: the AR part of the noise model (the lines
  // then add up to H⁻¹), or — when the whitened residuals still correlate — the robust covariance's excess.
  const auto& nm = f.used;
  const Eigen::MatrixXd noise =
      diagonal_source([](const joint::Observation& ob) { return ob.channel ? ob.v_white : 0.0; });
  Eigen::MatrixXd reference =
      diagonal_source([](const joint::Observation& ob) { return ob.channel ? 0.0 : ob.v_white; });
  const Eigen::MatrixXd dwell = diagonal_source(
      [&](const joint::Observation& ob) { return nm.empty() ? 0.0 : nm.nugget[std::size_t(ob.channel)]; });
  const double N = static_cast<double>(p.observations.size());
  const Eigen::MatrixXd total_c =
      correlated ? Eigen::MatrixXd((N / std::max(1.0, N - double(P))) * Hc * Spp * Hc) : Hc;
  // The common residual ambient as modelled: Hc·Xᵀ·U·Q·Uᵀ·X·Hc, U the gains per set point, Q = level·ρ^|k−k'|.
  Eigen::MatrixXd common = Eigen::MatrixXd::Zero(np, np);
  if (nm.has_common()) {
    const auto M = static_cast<Eigen::Index>(p.time_order.size());
    const std::vector<int> rank = joint::series_of(p).rank;  // per observation
    Eigen::MatrixXd T(M, M);
    for (Eigen::Index i = 0; i < M; ++i)
      for (Eigen::Index j = 0; j < M; ++j)
        T(i, j) = common_drift_at(nm.common, nm.common_rho, nm.common_nugget, static_cast<int>(std::abs(i - j)));
    for (int a = 0; a < 3; ++a) {
      Eigen::MatrixXd G = Eigen::MatrixXd::Zero(np, M);
      for (std::size_t k = 0; k < p.observations.size(); ++k)
        G.col(rank[k]) += nm.gain[k](a) * Xp.row(static_cast<Eigen::Index>(k)).transpose();
      common += G * T * G.transpose();
    }
    common = Hc * common * Hc;
  }
  Eigen::MatrixXd drift = total_c - noise - reference - dwell - common;
  drift = 0.5 * (drift + drift.transpose());
  if (o.reference_scale_sigma > 0) {
    Eigen::VectorXd dm = Eigen::VectorXd::Zero(Xp.rows());
    for (std::size_t k = 0; k < p.observations.size(); ++k)
      if (p.observations[k].channel == 0) dm(static_cast<Eigen::Index>(k)) = p.observations[k].value;
    const Eigen::VectorXd d = Hc * (Xp.transpose() * dm);
    reference += o.reference_scale_sigma * o.reference_scale_sigma * d * d.transpose();
  }
  lines[0] = embed(noise);
  lines[1] = embed(dwell);
  lines[2] = embed(drift);
  lines[3] = embed(reference);
  // A group of fitted terms: its own covariance (robust) carried into the rest through B = H_ψψ⁻¹·H_ψκ.
  auto group = [&](const std::vector<int>& k) {
    Eigen::MatrixXd out = Eigen::MatrixXd::Zero(P, P);
    if (k.empty()) return out;
    const auto nk = static_cast<Eigen::Index>(k.size());
    Eigen::MatrixXd Hpk(np, nk), Skk(nk, nk);
    for (Eigen::Index a = 0; a < np; ++a)
      for (Eigen::Index b = 0; b < nk; ++b) Hpk(a, b) = H(psi[std::size_t(a)], k[std::size_t(b)]);
    for (Eigen::Index a = 0; a < nk; ++a)
      for (Eigen::Index b = 0; b < nk; ++b) Skk(a, b) = f.robust.covariance(k[std::size_t(a)], k[std::size_t(b)]);
    const Eigen::MatrixXd B = Hc * Hpk;
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(P, nk);
    for (Eigen::Index a = 0; a < np; ++a) T.row(psi[std::size_t(a)]) = -B.row(a);
    for (Eigen::Index b = 0; b < nk; ++b) T(k[std::size_t(b)], b) = 1;
    out = T * Skk * T.transpose();
    return out;
  };
  lines[7] = embed(common);
  lines[4] = group(nonlinear);
  lines[5] = group(thermal);
  // 1/f noise, not in the weights: carried through the whole estimator, δθ = H⁻¹·Xᵀ·δy over every parameter (a
  // slow part of it moves the offsets and whatever follows time: temperature coefficients, a sweep's order).
  Eigen::MatrixXd X = f.solution.J;
  joint::Whitener(p, f.used).adjoint(X);
  for (const auto& fc : flicker) {
    if (!(fc.level_uT2 > 0) || !(fc.high_hz > fc.low_hz)) continue;
    const auto n = static_cast<Eigen::Index>(fc.index.size());
    Eigen::MatrixXd G(P, n);
    for (Eigen::Index i = 0; i < n; ++i) G.col(i) = f.robust.H_inverse * X.row(fc.index[std::size_t(i)]).transpose();
    lines[6] += G * flicker_covariance(fc.t_s, fc.level_uT2, fc.low_hz, fc.high_hz) * G.transpose();
  }
  return lines;
}

NoiseComponents components(const Problem& p, const Fit& f, const Eigen::VectorXd& h, int channel, double white_var,
                           const std::vector<FlickerChannel>& flicker) {
  NoiseComponents n;
  double chi2 = 0, keep = 0, v_sum = 0;
  for (std::size_t k = 0; k < p.observations.size(); ++k) {
    const auto& ob = p.observations[k];
    if (ob.channel != channel) continue;
    const double r = f.solution.residual(static_cast<Eigen::Index>(k));
    ++n.dwells;
    v_sum += ob.v_white;
    if (ob.v_white > 0) chi2 += r * r / ob.v_white;
    keep += std::max(0.0, 1 - h(static_cast<Eigen::Index>(k)));
  }
  if (n.dwells == 0) return n;
  n.white_per_sample_uT = std::sqrt(std::max(0.0, white_var));
  n.white_mean_uT = std::sqrt(v_sum / n.dwells);
  n.drift_uT = std::sqrt(f.noise.ar[std::size_t(channel)]);
  n.drift_correlation = f.noise.rho[std::size_t(channel)];
  n.per_dwell_uT = std::sqrt(f.noise.nugget[std::size_t(channel)]);
  n.flicker_uT = std::sqrt(flicker[std::size_t(channel)].level_uT2);
  n.chi2_white_per_dof = keep > 0 ? chi2 / keep : 0;
  return n;
}

template <int N>
LinedCovariance<N> lined(const std::array<Eigen::MatrixXd, kJointLines.size()>& out_lines, Eigen::Index at) {
  LinedCovariance<N> l;
  for (std::size_t k = 0; k < kJointLines.size(); ++k) {
    l.lines[k] = out_lines[k].block<N, N>(at, at);
    l.total += l.lines[k];
  }
  return l;
}

joint::OutputContext output_context(const Problem& p, const Layout& L, const Eigen::VectorXd& theta,
                                    const JointOptions& o) {
  joint::OutputContext ctx;
  ctx.configured = o.configured_coil_matrix_uT_per_A;
  ctx.legendre_middle = joint::legendre_at(0.5 * (p.t_first_s + p.t_last_s), p.t_first_s, p.t_last_s, L.degree);
  const Eigen::Matrix3d Q = joint::orientation_of(joint::coil_matrix_of(theta), ctx.configured);
  for (const auto& sl : L.sensors) {
    Eigen::Matrix3d Kg;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) Kg(r, c) = theta(sl.base + 3 * r + c);
    Eigen::Matrix3d R, S;
    polar_decompose(Kg * Q.transpose(), R, S);
    ctx.rotation_at.push_back(R);
  }
  return ctx;
}

// What a group of terms the test dropped may leave in the rest, in output space: its estimate in the larger model
// and that estimate's covariance, T·(κ̂·κ̂ᵀ + Σ_κ)·Tᵀ with T = [−H_ψψ⁻¹·H_ψκ; I] (the bias of leaving out terms of
// that size, which the test could not tell from zero). A real term the test missed (a cubic at 2σ) is then inside
// the budget instead of a bias outside it.
Eigen::MatrixXd dropped_group(const Problem& p, const Fit& f, const std::vector<int>& idx, const JointOptions& o) {
  const Layout& L = f.layout;
  const auto P = static_cast<Eigen::Index>(L.size);
  std::vector<bool> in(std::size_t(P), false);
  for (int i : idx) in[std::size_t(i)] = true;
  std::vector<int> psi;
  for (int i = 0; i < P; ++i)
    if (!in[std::size_t(i)]) psi.push_back(i);
  const auto np = static_cast<Eigen::Index>(psi.size()), nk = static_cast<Eigen::Index>(idx.size());
  Eigen::MatrixXd Hpp(np, np), Hpk(np, nk), S(nk, nk);
  Eigen::VectorXd k(nk);
  for (Eigen::Index a = 0; a < np; ++a) {
    for (Eigen::Index b = 0; b < np; ++b) Hpp(a, b) = f.solution.H(psi[std::size_t(a)], psi[std::size_t(b)]);
    for (Eigen::Index b = 0; b < nk; ++b) Hpk(a, b) = f.solution.H(psi[std::size_t(a)], idx[std::size_t(b)]);
  }
  for (Eigen::Index a = 0; a < nk; ++a) {
    k(a) = f.solution.theta(idx[std::size_t(a)]);
    for (Eigen::Index b = 0; b < nk; ++b) S(a, b) = f.robust.covariance(idx[std::size_t(a)], idx[std::size_t(b)]);
  }
  S += k * k.transpose();
  const Eigen::MatrixXd B = Hpp.ldlt().solve(Hpk);
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(P, nk);
  for (Eigen::Index a = 0; a < np; ++a) T.row(psi[std::size_t(a)]) = -B.row(a);
  for (Eigen::Index b = 0; b < nk; ++b) T(idx[std::size_t(b)], b) = 1;
  const Eigen::MatrixXd F = joint::outputs_jacobian(L, f.solution.theta, output_context(p, L, f.solution.theta, o));
  const Eigen::MatrixXd FT = F * T;
  return FT * S * FT.transpose();
}

JointResult assemble(const Problem& p, const Fit& f, const JointOptions& o, const std::vector<JointSensor>& sensors,
                     const std::vector<SensorTerms>& available, const std::array<Eigen::MatrixXd, 2>& dropped) {
  const Layout& L = f.layout;
  const Eigen::VectorXd& theta = f.solution.theta;
  JointResult res;
  res.observations = static_cast<int>(p.observations.size());
  res.parameters = L.size;
  res.setpoints = static_cast<int>(p.setpoints.size());
  res.chi2 = f.solution.cost;
  res.dof = res.observations - res.parameters;

  const joint::OutputContext ctx = output_context(p, L, theta, o);
  const Eigen::Matrix3d Cg = joint::coil_matrix_of(theta);
  const Eigen::Matrix3d Q = joint::orientation_of(Cg, ctx.configured);
  const Eigen::VectorXd out = joint::outputs(L, theta, ctx);
  const Eigen::MatrixXd F = joint::outputs_jacobian(L, theta, ctx);
  const Eigen::MatrixXd Fc = joint::orientation_jacobian(L, theta, ctx);
  const std::vector<FlickerChannel> flicker = flicker_channels(p, f, o);
  const auto lines_theta = theta_lines(p, f, o, flicker);
  std::array<Eigen::MatrixXd, kJointLines.size()> lines_out;
  for (std::size_t k = 0; k + 1 < kJointLines.size(); ++k) lines_out[k] = F * lines_theta[k] * F.transpose();
  lines_out.back() = Fc * o.coil_matrix_covariance * Fc.transpose();
  for (std::size_t k = 0; k < 2; ++k)
    if (dropped[k].rows() == lines_out[4 + k].rows()) lines_out[4 + k] += dropped[k];

  // The cage.
  JointCageResult& cage = res.cage;
  cage.coil_matrix_gauge_uT_per_A = Cg;
  cage.orientation = Q;
  cage.coil_matrix_uT_per_A = Q * Cg;
  const Eigen::Matrix<double, 3, 9> jr = joint::orientation_rotation_jacobian(Cg, ctx.configured);
  cage.orientation_sigma_arcsec = kArcsecPerRad * std::sqrt((jr * o.coil_matrix_covariance * jr.transpose()).trace());
  cage.shape.coil_constant_uT_per_A = out.segment<3>(joint::kShapeAt);
  cage.shape.orthogonality_arcsec = out.segment<3>(joint::kShapeAt + 3);
  cage.shape_covariance = lined<6>(lines_out, joint::kShapeAt);
  cage.ambient_uT = out.segment<3>(9);
  LinedCovariance<12> model = lined<12>(lines_out, 0);
  cage.model_covariance = model.total;
  cage.ambient_sigma_uT = model.total.diagonal().tail<3>().cwiseMax(0.0).cwiseSqrt();
  cage.drift_degree = L.degree;
  cage.t_first_s = p.t_first_s;
  cage.t_last_s = p.t_last_s;
  cage.drift_coefficients_uT.resize(3, L.degree + 1);
  for (int d = 0; d <= L.degree; ++d) cage.drift_coefficients_uT.col(d) = Q * theta.segment<3>(L.ambient + 3 * d);
  Eigen::MatrixXd total = Eigen::MatrixXd::Zero(out.size(), out.size());
  for (const auto& l : lines_out) total += l;
  for (std::size_t a = 0; a < 3; ++a)
    for (std::size_t s = 0; s < 2; ++s) {
      const auto at = static_cast<Eigen::Index>(joint::kOffsetAt + 2 * a + s);
      cage.offset_fitted[a][s] = L.offset[a][s] >= 0;
      cage.offset_A[a][s] = out(at);
      cage.offset_sigma_A[a][s] = std::sqrt(std::max(0.0, total(at, at)));
    }
  const Eigen::VectorXd h = joint::leverages(f.solution);
  cage.reference_noise = components(p, f, h, 0, 0, flicker);
  // The reference's white part is its readings' own σ, per dwell.
  cage.reference_noise.white_per_sample_uT = cage.reference_noise.white_mean_uT;
  cage.reference_chi2_per_dof = cage.reference_noise.chi2_white_per_dof;
  cage.reference_points = cage.reference_noise.dwells;
  if (f.noise.has_common()) {
    cage.common_drift_uT = std::sqrt(f.noise.common);
    cage.common_drift_correlation = f.noise.common_rho;
    cage.common_per_dwell_uT = std::sqrt(f.noise.common_nugget);
  }

  // The sensors.
  for (std::size_t s = 0; s < L.sensors.size(); ++s) {
    const auto& sl = L.sensors[s];
    JointSensorResult r;
    r.name = sensors[s].name;
    const Eigen::Index at = joint::kCageOutputs + joint::kSensorOutputs * static_cast<Eigen::Index>(s);
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 3; ++c) r.Kc(i, c) = out(at + 3 * Eigen::Index(i) + c);
    r.bc_uT = out.segment<3>(at + 9);
    r.K = r.Kc.inverse();
    r.b_uT = theta.segment<3>(sl.base + 9);
    r.calibration = lined<12>(lines_out, at);
    const Eigen::Matrix<double, 9, 1> iv = out.segment<9>(at + joint::kIntrinsicAt);
    r.intrinsics.scale_error_ppm = iv.head<3>();
    r.intrinsics.nonorthogonality_arcsec = iv.segment<3>(3);
    r.intrinsics.offset_nT = iv.tail<3>();
    r.intrinsic = lined<9>(lines_out, at + joint::kIntrinsicAt);
    r.rotation = ctx.rotation_at[s];
    r.rotation_sigma_deg =
        total.block<3, 3>(at + joint::kRotationAt, at + joint::kRotationAt).diagonal().cwiseMax(0.0).cwiseSqrt();
    // The terms' own σ: their robust covariance and what 1/f noise moves them by.
    const Eigen::MatrixXd cov = f.robust.covariance + lines_theta[6];
    auto take = [&](int first, Eigen::Vector3d& value, Eigen::Vector3d& sigma) {
      if (first < 0) return false;
      value = theta.segment<3>(first);
      for (int k = 0; k < 3; ++k) sigma(k) = std::sqrt(std::max(0.0, cov(first + k, first + k)));
      return true;
    };
    r.quadratic_fitted = take(sl.quadratic, r.quadratic_per_uT, r.quadratic_sigma_per_uT);
    r.cubic_fitted = take(sl.cubic, r.cubic_per_uT2, r.cubic_sigma_per_uT2);
    r.temperature_fitted = take(sl.alpha, r.sensitivity_tempco_per_C, r.sensitivity_tempco_sigma_per_C);
    take(sl.beta, r.offset_tempco_uT_per_C, r.offset_tempco_sigma_uT_per_C);
    r.has_temperature = available[s].temperature;
    if (r.temperature_fitted) {
      r.parameters_at_C = o.reference_temperature_C;
    } else if (r.has_temperature) {
      double sum = 0;
      int n = 0;
      for (const auto& d : sensors[s].dwells)
        if (d) {
          sum += d->temperature_C;
          ++n;
        }
      r.parameters_at_C = sum / n;
    }
    for (int a = 0; a < 3; ++a) {
      const int c = 1 + 3 * int(s) + a;
      double ss = 0, dof = 0;
      for (const auto& d : sensors[s].dwells)
        if (d && d->scatter_dof > 0) {
          ss += d->scatter_ss_uT2(a);
          dof += d->scatter_dof;
        }
      r.noise[std::size_t(a)] = components(p, f, h, c, dof > 0 ? ss / dof : 0.0, flicker);
    }
    r.dwells = r.noise[0].dwells;
    res.sensors.push_back(std::move(r));
  }
  return res;
}

struct Pipeline {
  Problem problem;
  std::vector<std::string> names;
  std::array<std::array<bool, 2>, 3> offsets{};
  std::vector<SensorTerms> available, terms;
};

Pipeline prepare(const std::vector<JointSetpoint>& setpoints, const std::vector<JointSensor>& sensors,
                 const JointOptions& o) {
  Pipeline pl;
  const int max_degree = o.drift_degree ? *o.drift_degree : o.max_drift_degree;
  if (max_degree < 0 || max_degree > 20)
    throw CalibrationRefused("joint fit: the drift degree must be within 0 … 20, got " + std::to_string(max_degree));
  pl.problem = build_problem(setpoints, sensors, o, max_degree);
  pl.names = names_of(sensors);
  pl.offsets = separable_offsets(pl.problem, o.supply_offsets);
  for (const auto& s : sensors) {
    SensorTerms t;
    t.quadratic = o.quadratic != TermChoice::omitted;
    t.cubic = o.cubic != TermChoice::omitted;
    t.temperature = sensor_has_temperature(s) && o.temperature != TermChoice::omitted;
    pl.available.push_back({true, true, sensor_has_temperature(s)});
    pl.terms.push_back(t);
  }
  return pl;
}

}  // namespace

Eigen::Vector3d JointCageResult::ambient_at(double t_s) const {
  const Eigen::VectorXd p = joint::legendre_at(t_s, t_first_s, t_last_s, drift_degree);
  return drift_coefficients_uT * p;
}

JointResult fit_joint(const std::vector<JointSetpoint>& setpoints, const std::vector<JointSensor>& sensors,
                      const JointOptions& o) {
  validate(setpoints, sensors, o);
  Pipeline pl = prepare(setpoints, sensors, o);
  const Problem& p = pl.problem;
  int iterations = 0;
  std::vector<std::string> selection;

  int degree = o.drift_degree ? *o.drift_degree : 0;
  Layout layout = joint::make_layout(degree, pl.offsets, pl.terms);
  const Eigen::VectorXd start = start_values(p, layout, o, sensors).theta;
  Fit fit = fit_with_noise(p, layout, start, {}, 3, o, pl.names, iterations);

  // The ambient's drift: one degree more while its terms are significant.
  if (!o.drift_degree) {
    for (int d = 1; d <= o.max_drift_degree; ++d) {
      const Layout next = joint::make_layout(d, pl.offsets, pl.terms);
      Fit trial = fit_with_noise(p, next, joint::relayout(fit.solution.theta, fit.layout, next), fit.noise, 1, o,
                                 pl.names, iterations);
      const joint::Wald w =
          joint::wald_test(trial.solution.theta, trial.robust.covariance, block(next.ambient + 3 * d, 3));
      const bool keep = w.p < o.selection_alpha;
      selection.push_back("ambient drift degree " + std::to_string(d) + ": " + test_text(w.chi2, w.dof, w.p) +
                          (keep ? " (kept)" : " (not significant: degree " + std::to_string(d - 1) + ")"));
      if (!keep) break;
      fit = std::move(trial);
    }
  }

  // The sensors' terms: cubic and temperature tested in the full model, then quadratic where the cubic went.
  std::array<Eigen::MatrixXd, 2> dropped;  // output space: nonlinearity, temperature
  auto test_terms = [&](bool quadratic_pass) {
    bool any_dropped = false;
    for (std::size_t s = 0; s < pl.terms.size(); ++s) {
      const auto& sl = fit.layout.sensors[s];
      // `dropped_line`: 0 nonlinearity, 1 temperature (the budget lines a dropped group's bias joins).
      auto test = [&](const char* what, std::size_t dropped_line, TermChoice choice, const std::vector<int>& idx,
                      bool& on) {
        if (!on || idx.empty()) return;
        const joint::Wald w = joint::wald_test(fit.solution.theta, fit.robust.covariance, idx);
        const bool keep = choice == TermChoice::fitted || w.p < o.selection_alpha;
        selection.push_back(pl.names[s] + ": " + what + " terms: " + test_text(w.chi2, w.dof, w.p) +
                            (choice == TermChoice::fitted ? " (fitted as asked)"
                             : keep                       ? " (kept)"
                                                          : " (dropped)"));
        if (!keep) {
          on = false;
          any_dropped = true;
          const Eigen::MatrixXd d = dropped_group(p, fit, idx, o);
          auto& into = dropped[dropped_line];
          into = into.size() ? Eigen::MatrixXd(into + d) : d;
        }
      };
      if (quadratic_pass) {
        if (!pl.terms[s].cubic) test("quadratic", 0, o.quadratic, block(sl.quadratic, 3), pl.terms[s].quadratic);
      } else {
        test("cubic", 0, o.cubic, block(sl.cubic, 3), pl.terms[s].cubic);
        auto t = block(sl.alpha, 3);
        for (int i : block(sl.beta, 3)) t.push_back(i);
        test("temperature", 1, o.temperature, t, pl.terms[s].temperature);
      }
    }
    if (any_dropped) {
      const Layout next = joint::make_layout(fit.layout.degree, pl.offsets, pl.terms);
      fit = fit_with_noise(p, next, joint::relayout(fit.solution.theta, fit.layout, next), fit.noise, 2, o, pl.names,
                           iterations);
    }
  };
  test_terms(false);
  test_terms(true);
  // The final fit, the noise model iterated to convergence.
  fit = fit_with_noise(p, fit.layout, fit.solution.theta, fit.noise, 6, o, pl.names, iterations);
  JointResult res = assemble(p, fit, o, sensors, pl.available, dropped);
  res.selection = std::move(selection);
  res.iterations = iterations;
  return res;
}

JointPrediction predict_joint(const std::vector<JointSetpoint>& design, const std::vector<DesignSensor>& sensors,
                              const JointOptions& o, int drift_degree) {
  // Observations at the expected values (zero residuals), weighted by the stated noise: the information matrix.
  std::vector<JointSetpoint> sp = design;
  std::vector<JointSensor> js;
  for (const auto& d : sensors) {
    JointSensor s;
    s.name = d.name;
    for (std::size_t k = 0; k < design.size(); ++k) {
      if (!d.reads.empty() && (k >= d.reads.size() || !d.reads[k])) {
        s.dwells.emplace_back();
        continue;
      }
      SensorDwell w;
      w.samples = d.samples_per_dwell;
      w.temperature_C = k < d.temperature_C.size() ? d.temperature_C[k] : std::numeric_limits<double>::quiet_NaN();
      s.dwells.emplace_back(w);
    }
    js.push_back(std::move(s));
  }
  for (auto& s : sp)
    if (s.reference_uT) s.reference_uT = 1.0;  // replaced below by the expected |B|
  JointOptions opt = o;
  opt.drift_degree = drift_degree;
  validate(sp, js, opt);
  Pipeline pl = prepare(sp, js, opt);
  for (std::size_t s = 0; s < sensors.size(); ++s) {
    pl.terms[s].quadratic = sensors[s].quadratic;
    pl.terms[s].cubic = sensors[s].cubic;
  }
  const Layout layout = joint::make_layout(drift_degree, pl.offsets, pl.terms);
  const Start st = start_values(pl.problem, layout, opt, js);
  Eigen::VectorXd theta = st.theta;
  for (std::size_t s = 0; s < sensors.size(); ++s) {
    const Eigen::Matrix3d Kg = sensors[s].K * st.Q0;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) theta(layout.sensors[s].base + 3 * r + c) = Kg(r, c);
    theta.segment<3>(layout.sensors[s].base + 9) = sensors[s].b_uT;
  }
  Eigen::VectorXd model;
  Eigen::MatrixXd J;
  joint::evaluate(pl.problem, layout, theta, model, &J);
  Eigen::VectorXd w(J.rows());
  for (std::size_t k = 0; k < pl.problem.observations.size(); ++k) {
    const auto& ob = pl.problem.observations[k];
    double v = ob.v_white;
    if (ob.channel == 0) {
      v = design[std::size_t(ob.setpoint)].reference_sigma_uT;
      v *= v;
    } else {
      const auto& d = sensors[std::size_t((ob.channel - 1) / 3)];
      const double s = d.noise_per_sample_uT((ob.channel - 1) % 3);
      v = s * s / std::max(1, d.samples_per_dwell) + d.per_dwell_uT * d.per_dwell_uT;
    }
    w(static_cast<Eigen::Index>(k)) = 1.0 / std::max(v, 1e-12);
  }
  const Eigen::MatrixXd Jw = J.array().colwise() * w.cwiseSqrt().array();
  const Eigen::MatrixXd H = Jw.transpose() * Jw;
  joint::check_rank(H, layout, pl.names);
  const Eigen::MatrixXd cov = H.ldlt().solve(Eigen::MatrixXd::Identity(H.rows(), H.cols()));
  joint::OutputContext ctx;
  ctx.configured = opt.configured_coil_matrix_uT_per_A;
  ctx.legendre_middle = joint::legendre_at(0.5 * (pl.problem.t_first_s + pl.problem.t_last_s), pl.problem.t_first_s,
                                           pl.problem.t_last_s, layout.degree);
  const Eigen::MatrixXd F = joint::outputs_jacobian(layout, theta, ctx);
  const Eigen::MatrixXd C = F * cov * F.transpose();
  JointPrediction out;
  out.parameters = layout.size;
  const Eigen::VectorXd sd = C.diagonal().cwiseMax(0.0).cwiseSqrt();
  out.shape_sigma.coil_constant_uT_per_A = sd.segment<3>(joint::kShapeAt);
  out.shape_sigma.orthogonality_arcsec = sd.segment<3>(joint::kShapeAt + 3);
  const CoilShape shape = coil_shape(joint::coil_matrix_of(theta));
  out.coil_constant_sigma_ppm =
      1e6 * out.shape_sigma.coil_constant_uT_per_A.cwiseQuotient(shape.coil_constant_uT_per_A);
  out.ambient_sigma_uT = sd.segment<3>(9);
  for (std::size_t s = 0; s < sensors.size(); ++s) {
    const Eigen::Index at = joint::kCageOutputs + joint::kSensorOutputs * static_cast<Eigen::Index>(s);
    SensorIntrinsics i;
    i.scale_error_ppm = sd.segment<3>(at + joint::kIntrinsicAt);
    i.nonorthogonality_arcsec = sd.segment<3>(at + joint::kIntrinsicAt + 3);
    i.offset_nT = sd.segment<3>(at + joint::kIntrinsicAt + 6);
    out.sensor_sigma.push_back(i);
    out.calibration.push_back(C.block<12, 12>(at, at));
  }
  return out;
}

}  // namespace hh::calib
