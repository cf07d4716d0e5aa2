// SPDX-License-Identifier: MIT
#include "calib/joint_solver.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "calib/chi_square.hpp"
#include "calib/errors.hpp"
#include "calib/noise_model.hpp"

namespace hh::calib::joint {
namespace {

constexpr Eigen::Index kChannelState = 6;  // the joint filter's state: x's AR part, its independent part, channels

Eigen::VectorXd observed(const Problem& p) {
  Eigen::VectorXd y(static_cast<Eigen::Index>(p.observations.size()));
  for (std::size_t o = 0; o < p.observations.size(); ++o) y(static_cast<Eigen::Index>(o)) = p.observations[o].value;
  return y;
}

}  // namespace

Series series_of(const Problem& p) {
  Series s;
  std::vector<int> rank_of(p.setpoints.size(), 0);
  for (std::size_t k = 0; k < p.time_order.size(); ++k) rank_of[std::size_t(p.time_order[k])] = int(k);
  s.index.resize(std::size_t(p.channels()));
  s.rank.resize(p.observations.size());
  for (std::size_t o = 0; o < p.observations.size(); ++o) {
    s.rank[o] = rank_of[std::size_t(p.observations[o].setpoint)];
    s.index[std::size_t(p.observations[o].channel)].push_back(static_cast<Eigen::Index>(o));
  }
  for (auto& v : s.index)
    std::stable_sort(v.begin(), v.end(),
                     [&](Eigen::Index a, Eigen::Index b) { return s.rank[std::size_t(a)] < s.rank[std::size_t(b)]; });
  return s;
}

double NoiseState::excess(int c) const { return empty() ? 0.0 : nugget[std::size_t(c)] + ar[std::size_t(c)]; }

std::vector<Eigen::Vector3d> ambient_gains(const Problem& p, const Layout& layout, const Eigen::VectorXd& theta) {
  Eigen::VectorXd model;
  Eigen::MatrixXd J;
  evaluate(p, layout, theta, model, &J);
  std::vector<Eigen::Vector3d> g(p.observations.size());
  for (std::size_t o = 0; o < g.size(); ++o) g[o] = J.block<1, 3>(Eigen::Index(o), layout.ambient).transpose();
  return g;
}

Whitener::Whitener(const Problem& p, const NoiseState& noise) {
  const Series s = series_of(p);
  series_ = s.index;
  const auto n = p.observations.size();
  f_.assign(n, 0);
  k_.assign(n, 0);
  step_.assign(n, 0);
  if (noise.has_common() && noise.gain.size() == n && !noise.empty()) {
    // The joint state: the common residual ambient's AR part (3) and its independent part (3), then each channel's
    // AR part. Each set point moves every part by its coefficient; its observations are taken one by one (their
    // remaining noise is independent).
    joint_ = true;
    const auto C = static_cast<Eigen::Index>(p.channels());
    const Eigen::Index D = kChannelState + C;
    transition_.resize(D);
    Eigen::VectorXd stationary(D);
    transition_.head<3>().setConstant(noise.common_rho);
    stationary.head<3>().setConstant(noise.common);
    transition_.segment<3>(3).setZero();  // the independent part: a new draw at every set point
    stationary.segment<3>(3).setConstant(noise.common_nugget);
    for (Eigen::Index c = 0; c < C; ++c) {
      transition_(kChannelState + c) = noise.rho[std::size_t(c)];
      stationary(kChannelState + c) = noise.ar[std::size_t(c)];
    }
    by_rank_.assign(p.time_order.size(), {});
    for (std::size_t o = 0; o < n; ++o) by_rank_[std::size_t(s.rank[o])].push_back(static_cast<Eigen::Index>(o));
    channel_.resize(n);
    for (std::size_t o = 0; o < n; ++o) channel_[o] = p.observations[o].channel;
    gain_ = noise.gain;
    kalman_.assign(n, Eigen::VectorXd());
    Eigen::MatrixXd P = stationary.asDiagonal();
    const Eigen::VectorXd innovation =
        (stationary.array() * (1 - transition_.array().square())).matrix();  // per step, stationary
    for (std::size_t k = 0; k < by_rank_.size(); ++k) {
      if (k > 0) {
        P = transition_.asDiagonal() * P * transition_.asDiagonal();
        P.diagonal() += innovation;
      }
      for (const Eigen::Index o : by_rank_[k]) {
        const auto oi = std::size_t(o);
        const int c = channel_[oi];
        // P·Hᵀ with H = [gainᵀ, gainᵀ, e_c].
        const Eigen::VectorXd PH =
            P.leftCols<3>() * gain_[oi] + P.middleCols<3>(3) * gain_[oi] + P.col(kChannelState + c);
        const double F = std::max(gain_[oi].dot(PH.head<3>() + PH.segment<3>(3)) + PH(kChannelState + c) +
                                      p.observations[oi].v_white + noise.nugget[std::size_t(c)],
                                  1e-12);
        kalman_[oi] = PH / F;
        f_[oi] = 1 / std::sqrt(F);
        P -= kalman_[oi] * PH.transpose();
        P = 0.5 * (P + P.transpose());
      }
    }
    return;
  }
  for (std::size_t c = 0; c < series_.size(); ++c) {
    const double nugget = noise.empty() ? 0.0 : noise.nugget[c];
    const double ar = noise.empty() ? 0.0 : noise.ar[c];
    const double rho = noise.empty() ? 0.0 : noise.rho[c];
    double predicted = ar;  // the AR part's variance before the first observation: its stationary one
    int previous = -1;
    for (const Eigen::Index o : series_[c]) {
      const auto oi = std::size_t(o);
      double step = 0;
      if (previous >= 0) {
        step = std::pow(rho, s.rank[oi] - previous);
        predicted = step * step * predicted + ar * (1 - step * step);
      }
      const double F = std::max(predicted + p.observations[oi].v_white + nugget, 1e-12);
      const double K = predicted / F;
      f_[oi] = 1 / std::sqrt(F);
      k_[oi] = K;
      step_[oi] = step;
      predicted = (1 - K) * predicted;
      previous = s.rank[oi];
    }
  }
}

// ε_t = f_t·(e_t − ρ_t·a_(t−1)),  a_t = ρ_t·(1 − K_t)·a_(t−1) + K_t·e_t   (a: the filtered AR part)
template <typename Rows>
void Whitener::forward_rows(Rows& m) const {
  Eigen::RowVectorXd a(m.cols()), e(m.cols());
  for (const auto& chain : series_) {
    a.setZero();
    for (const Eigen::Index o : chain) {
      const auto oi = std::size_t(o);
      e = m.row(o);
      const double r = step_[oi];
      m.row(o) = f_[oi] * (e - r * a);
      a = r * (1 - k_[oi]) * a + k_[oi] * e;
    }
  }
}

// The joint filter: a (state x columns) is the filtered state; ε_o = f_o·(e_o − H_o·a), a ← a + K_o·(e_o − H_o·a).
template <typename Rows>
void Whitener::forward_joint(Rows& m) const {
  const auto D = transition_.size();
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(D, m.cols());
  Eigen::RowVectorXd innovation(m.cols());
  for (std::size_t k = 0; k < by_rank_.size(); ++k) {
    if (k > 0) a = transition_.asDiagonal() * a;
    for (const Eigen::Index o : by_rank_[k]) {
      const auto oi = std::size_t(o);
      innovation = m.row(o) - gain_[oi].transpose() * (a.topRows<3>() + a.middleRows<3>(3)) -
                   a.row(kChannelState + channel_[oi]);
      m.row(o) = f_[oi] * innovation;
      a += kalman_[oi] * innovation;
    }
  }
}

void Whitener::forward(Eigen::VectorXd& e) const {
  Eigen::Map<Eigen::MatrixXd> m(e.data(), e.size(), 1);
  if (joint_)
    forward_joint(m);
  else
    forward_rows(m);
}

void Whitener::forward(Eigen::MatrixXd& J) const {
  if (joint_)
    forward_joint(J);
  else
    forward_rows(J);
}

// The transpose, by reverse accumulation: x_t = f_t·z_t + K_t·λ_t,  λ_(t−1) = ρ_t·(1 − K_t)·λ_t − ρ_t·f_t·z_t.
void Whitener::adjoint(Eigen::MatrixXd& Z) const {
  if (joint_) {
    // Reverse of forward_joint: μ = f_o·z_o + K_oᵀ·λ is the adjoint of e_o; λ ← λ − H_oᵀ·μ, then Φ·λ per step.
    Eigen::MatrixXd lambda = Eigen::MatrixXd::Zero(transition_.size(), Z.cols());
    Eigen::RowVectorXd mu(Z.cols());
    for (std::size_t k = by_rank_.size(); k-- > 0;) {
      const auto& obs = by_rank_[k];
      for (auto it = obs.rbegin(); it != obs.rend(); ++it) {
        const auto oi = std::size_t(*it);
        mu = f_[oi] * Z.row(*it) + kalman_[oi].transpose() * lambda;
        Z.row(*it) = mu;
        lambda.topRows<3>() -= gain_[oi] * mu;
        lambda.middleRows<3>(3) -= gain_[oi] * mu;
        lambda.row(kChannelState + channel_[oi]) -= mu;
      }
      if (k > 0) lambda = transition_.asDiagonal() * lambda;
    }
    return;
  }
  Eigen::RowVectorXd lambda(Z.cols()), z(Z.cols());
  for (const auto& chain : series_) {
    lambda.setZero();
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      const auto oi = std::size_t(*it);
      z = Z.row(*it);
      Z.row(*it) = f_[oi] * z + k_[oi] * lambda;
      const double r = step_[oi];
      lambda = r * (1 - k_[oi]) * lambda - r * f_[oi] * z;
    }
  }
}

void check_rank(const Eigen::MatrixXd& H, const Layout& layout, const std::vector<std::string>& names) {
  const Eigen::VectorXd d = H.diagonal().cwiseMax(0.0).cwiseSqrt();
  for (Eigen::Index j = 0; j < d.size(); ++j)
    if (!(d(j) > 0))
      throw CalibrationRefused("joint fit: the design does not determine " + layout.name(static_cast<int>(j), names) +
                               " (no observation depends on it)");
  const Eigen::MatrixXd Hs = d.cwiseInverse().asDiagonal() * H * d.cwiseInverse().asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Hs);
  const double smallest = eig.eigenvalues()(0), largest = eig.eigenvalues().maxCoeff();
  if (smallest > 1e-12 * largest) return;
  // Name the parameters the undetermined direction moves most.
  const Eigen::VectorXd v = eig.eigenvectors().col(0);
  std::vector<int> order(static_cast<std::size_t>(v.size()));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return std::abs(v(a)) > std::abs(v(b)); });
  std::string which;
  for (std::size_t k = 0; k < order.size() && k < 3; ++k) {
    if (k > 0 && std::abs(v(order[k])) < 0.25 * std::abs(v(order[0]))) break;
    which += (which.empty() ? "" : " against ") + layout.name(order[k], names);
  }
  throw CalibrationRefused("joint fit: the design does not determine " + which +
                           ": the set points do not separate them (drive every axis in each polarity at more "
                           "than one current, include coils-off points and several field magnitudes)");
}

Solution solve(const Problem& problem, const Layout& layout, Eigen::VectorXd theta, const Whitener& wh,
               int max_iterations, const std::vector<std::string>& names) {
  const Eigen::VectorXd y = observed(problem);
  Solution s;
  Eigen::VectorXd model;
  auto linearise = [&] {
    evaluate(problem, layout, theta, model, &s.J);
    s.residual = y - model;
    s.white = s.residual;
    wh.forward(s.white);
    wh.forward(s.J);
    s.cost = s.white.squaredNorm();
    s.H.setZero(s.J.cols(), s.J.cols());
    s.H.selfadjointView<Eigen::Lower>().rankUpdate(s.J.transpose());
    s.H.triangularView<Eigen::StrictlyUpper>() = s.H.transpose();
  };
  linearise();
  check_rank(s.H, layout, names);
  double lambda = 1e-4;
  for (int it = 0; it < max_iterations; ++it) {
    s.iterations = it + 1;
    const Eigen::VectorXd d = s.H.diagonal().cwiseMax(1e-300).cwiseSqrt();
    const Eigen::MatrixXd Hs = d.cwiseInverse().asDiagonal() * s.H * d.cwiseInverse().asDiagonal();
    const Eigen::VectorXd gs = d.cwiseInverse().asDiagonal() * (s.J.transpose() * s.white);
    bool accepted = false;
    Eigen::VectorXd step_s;
    for (int tries = 0; tries < 12 && !accepted; ++tries) {
      Eigen::MatrixXd A = Hs;
      A.diagonal().array() += lambda;
      step_s = A.ldlt().solve(gs);
      const Eigen::VectorXd trial = theta + d.cwiseInverse().asDiagonal() * step_s;
      Eigen::VectorXd m;
      evaluate(problem, layout, trial, m, nullptr);
      Eigen::VectorXd r = y - m;
      wh.forward(r);
      const double c = r.squaredNorm();
      if (std::isfinite(c) && c <= s.cost * (1 + 1e-14)) {
        accepted = true;
        theta = trial;
        lambda = std::max(lambda / 10, 1e-12);
      } else {
        lambda *= 10;
      }
    }
    if (!accepted) break;
    const double previous = s.cost;
    linearise();
    // In units of each parameter's own σ (the scaled step): far below any uncertainty.
    if (step_s.cwiseAbs().maxCoeff() < 1e-7 || previous - s.cost < 1e-12 * previous) break;
  }
  s.theta = theta;
  return s;
}

Eigen::VectorXd leverages(const Solution& s) {
  // h_o = J_o·H⁻¹·J_oᵀ (whitened) = |L⁻¹·J_oᵀ|² with H = L·Lᵀ.
  const Eigen::LLT<Eigen::MatrixXd> llt(s.H);
  Eigen::MatrixXd X = s.J.transpose();
  llt.matrixL().solveInPlace(X);
  return X.colwise().squaredNorm().transpose();
}

NoiseState estimate_noise(const Problem& problem, const Solution& s, const std::vector<Eigen::Vector3d>& gains,
                          int lags) {
  const auto channels = std::size_t(problem.channels());
  const Eigen::VectorXd h = leverages(s);
  const Series series = series_of(problem);
  NoiseState out;
  out.nugget.assign(channels, 0.0);
  out.ar.assign(channels, 0.0);
  out.rho.assign(channels, 0.0);
  if (gains.size() == problem.observations.size() && problem.sensors > 0) {
    std::vector<int> instrument(gains.size());
    for (std::size_t o = 0; o < gains.size(); ++o) {
      const int c = problem.observations[o].channel;
      instrument[o] = c == 0 ? 0 : 1 + (c - 1) / 3;
    }
    const CommonDriftEstimate common = common_drift_level(series.rank, instrument, gains, s.residual, lags);
    if (common.raw_uT2 > 2 * common.se_uT2 && common.raw_uT2 > 0) {
      out.common = common.level_uT2;
      out.common_rho = common.correlation;
      out.common_nugget = common.per_dwell_uT2;
      out.gain = gains;
    }
  }
  // The common part's share of a product of two of one channel's residuals `gap` set points apart.
  auto common_part = [&](Eigen::Index a, Eigen::Index b, int gap) {
    if (!out.has_common()) return 0.0;
    return common_drift_at(out.common, out.common_rho, out.common_nugget, gap) *
           out.gain[std::size_t(a)].dot(out.gain[std::size_t(b)]);
  };
  for (std::size_t c = 0; c < channels; ++c) {
    const auto& idx = series.index[c];
    if (idx.size() < 8) continue;
    const auto n = static_cast<Eigen::Index>(idx.size());
    Eigen::VectorXd r(n), v(n), hh(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      r(k) = s.residual(idx[std::size_t(k)]);
      v(k) = problem.observations[std::size_t(idx[std::size_t(k)])].v_white +
             common_part(idx[std::size_t(k)], idx[std::size_t(k)], 0);
      hh(k) = std::min(h(idx[std::size_t(k)]), 1.0);
    }
    const double excess = excess_variance(r, v, hh);
    // Lag covariances over pairs of observations one and two set points apart.
    double g1 = 0, g2 = 0;
    int n1 = 0, n2 = 0;
    for (std::size_t k = 1; k < idx.size(); ++k)
      for (std::size_t back = 1; back <= 2 && back <= k; ++back) {
        const int gap = series.rank[std::size_t(idx[k])] - series.rank[std::size_t(idx[k - back])];
        const double prod =
            r(Eigen::Index(k)) * r(Eigen::Index(k - back)) - common_part(idx[k], idx[k - back], std::max(gap, 0));
        if (gap == 1) {
          g1 += prod;
          ++n1;
        } else if (gap == 2) {
          g2 += prod;
          ++n2;
        }
      }
    g1 = n1 > 0 ? g1 / n1 : 0;
    g2 = n2 > 0 ? g2 / n2 : 0;
    // An AR part only where the neighbours' covariance stands out of its own scatter (2σ) and the correlation it
    // implies is more than a trace: a weak one is a constant per dwell.
    const double scale = v.mean() + excess;
    if (excess > 0 && n1 > 0 && g1 > 2 * scale / std::sqrt(double(n1))) {
      const double rho = std::clamp(g2 > 0 ? g2 / g1 : 0.0, std::min(g1 / excess, 0.98), 0.98);
      if (rho >= 0.2) {
        out.rho[c] = rho;
        out.ar[c] = std::min(excess, g1 / rho);
      }
    }
    out.nugget[c] = excess - out.ar[c];
  }
  return out;
}

Robust robust_covariance(const Problem& problem, const Solution& s, int lags) {
  Robust out;
  const auto N = static_cast<double>(problem.observations.size());
  const auto P = static_cast<double>(s.J.cols());
  const auto M = static_cast<int>(problem.time_order.size());
  // Fewer neighbours for a short campaign: a window of L set points needs many more than L to be estimated.
  const int L = std::max(0, std::min(lags, M / 8));
  out.lags = L;
  out.H_inverse = s.H.ldlt().solve(Eigen::MatrixXd::Identity(s.H.rows(), s.H.cols()));
  out.covariance = out.H_inverse;
  const Series series = series_of(problem);
  // Box–Pierce per channel on the whitened residuals in time order.
  for (const auto& idx : series.index) {
    const auto n = static_cast<int>(idx.size());
    if (n < 4 * L || L == 0) continue;
    double c0 = 0;
    for (const Eigen::Index o : idx) c0 += s.white(o) * s.white(o);
    if (!(c0 > 0)) continue;
    for (int l = 1; l <= L; ++l) {
      double c = 0;
      for (int t = l; t < n; ++t) c += s.white(idx[std::size_t(t)]) * s.white(idx[std::size_t(t - l)]);
      out.correlation_chi2 += n * (c / c0) * (c / c0);
    }
    out.correlation_dof += L;
  }
  if (out.correlation_dof > 0) out.correlation_p = chi_square_upper_tail(out.correlation_chi2, out.correlation_dof);
  out.correlated = out.correlation_p < 0.01;
  if (!out.correlated) return out;
  // The whitened scores per set point, in time order.
  std::vector<int> column(problem.setpoints.size(), -1);
  for (std::size_t k = 0; k < problem.time_order.size(); ++k) column[std::size_t(problem.time_order[k])] = int(k);
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(s.J.cols(), M);
  for (std::size_t o = 0; o < problem.observations.size(); ++o) {
    const auto oi = static_cast<Eigen::Index>(o);
    G.col(column[std::size_t(problem.observations[o].setpoint)]) += s.J.row(oi).transpose() * s.white(oi);
  }
  out.S = newey_west(G, L);
  out.covariance = (N / std::max(1.0, N - P)) * out.H_inverse * out.S * out.H_inverse;
  out.covariance = 0.5 * (out.covariance + out.covariance.transpose());
  return out;
}

Wald wald_test(const Eigen::VectorXd& theta, const Eigen::MatrixXd& cov, const std::vector<int>& indices) {
  Wald w;
  w.dof = static_cast<int>(indices.size());
  if (indices.empty()) return w;
  Eigen::VectorXd x(w.dof);
  Eigen::MatrixXd c(w.dof, w.dof);
  for (int i = 0; i < w.dof; ++i) {
    x(i) = theta(indices[std::size_t(i)]);
    for (int j = 0; j < w.dof; ++j) c(i, j) = cov(indices[std::size_t(i)], indices[std::size_t(j)]);
  }
  w.chi2 = x.dot(c.ldlt().solve(x));
  w.p = chi_square_upper_tail(w.chi2, w.dof);
  return w;
}

}  // namespace hh::calib::joint
