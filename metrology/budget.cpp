// SPDX-License-Identifier: MIT
#include "metrology/budget.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include <Eigen/Eigenvalues>

namespace hh::metrology {
namespace {

using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Jacobian = Eigen::Matrix<double, 12, Eigen::Dynamic>;

std::string str(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("uncertainty budget: " + what);
}

void check_sigma(const Eigen::Ref<const Eigen::MatrixXd>& s, const char* name) {
  for (Eigen::Index c = 0; c < s.cols(); ++c)
    for (Eigen::Index r = 0; r < s.rows(); ++r)
      require(std::isfinite(s(r, c)) && s(r, c) >= 0,
              std::string(name) + " must be finite and >= 0, got " + str(s(r, c)));
}

void check_inputs(const CampaignPoints& p, const CageUncertainty& u, const PropagationOptions& o) {
  const Eigen::Index n = p.raw_uT.cols();
  require(n > 0, "no set points");
  require(p.raw_sigma_uT.cols() == n,
          "raw_sigma_uT has " + std::to_string(p.raw_sigma_uT.cols()) + " set points, raw_uT " + std::to_string(n));
  require(p.current_A.cols() == n,
          "current_A has " + std::to_string(p.current_A.cols()) + " set points, raw_uT " + std::to_string(n));
  require(p.raw_uT.allFinite() && p.current_A.allFinite() && p.coil_uT_per_A.allFinite() && p.ambient_uT.allFinite(),
          "raw, currents, coil matrix and ambient must be finite");
  check_sigma(p.raw_sigma_uT, "raw_sigma_uT");
  if (p.reference_magnitude_uT) {
    require(p.reference_magnitude_uT->size() == n, "reference_magnitude_uT has " +
                                                       std::to_string(p.reference_magnitude_uT->size()) +
                                                       " set points, raw_uT " + std::to_string(n));
    require(p.reference_magnitude_uT->allFinite(), "reference magnitudes must be finite");
  }
  require(u.coil_matrix_covariance.allFinite() &&
              u.coil_matrix_covariance.isApprox(u.coil_matrix_covariance.transpose(), 1e-12),
          "coil_matrix_covariance must be finite and symmetric");
  require(Eigen::SelfAdjointEigenSolver<Matrix9d>(u.coil_matrix_covariance).eigenvalues().minCoeff() >=
              -1e-12 * std::max(1e-300, u.coil_matrix_covariance.cwiseAbs().maxCoeff()),
          "coil_matrix_covariance must be positive semi-definite");
  check_sigma(u.ambient_sigma_uT, "ambient_sigma_uT");
  check_sigma(u.current_gain_sigma, "current_gain_sigma");
  check_sigma(u.current_offset_sigma_A, "current_offset_sigma_A");
  check_sigma(u.current_polarity_offset_sigma_A, "current_polarity_offset_sigma_A");
  check_sigma(u.current_resolution_sigma_A, "current_resolution_sigma_A");
  check_sigma(u.drift_sigma_uT, "drift_sigma_uT");
  check_sigma(Eigen::Vector3d(u.reference_sigma_uT, u.reference_scale_sigma, u.coil_temperature_scale_sigma),
              "reference_sigma_uT, reference_scale_sigma and coil_temperature_scale_sigma");
  check_sigma(u.sensor_scale_tempco_sigma_per_C, "sensor_scale_tempco_sigma_per_C");
  if (!u.sensor_scale_tempco_sigma_per_C.isZero()) {
    require(p.temperature_change_C.has_value(),
            "sensor_scale_tempco_sigma_per_C is stated but the set points carry no temperature change");
    require(p.temperature_change_C->size() == n, "temperature_change_C has " +
                                                     std::to_string(p.temperature_change_C->size()) +
                                                     " set points, raw_uT " + std::to_string(n));
    require(p.temperature_change_C->allFinite() && p.zero_field_raw_uT.allFinite(),
            "temperature changes and the zero-field reading must be finite");
  }
  if (!u.drift_sigma_uT.isZero()) {
    require(static_cast<Eigen::Index>(p.drift_interval.size()) == n,
            "drift_sigma_uT is stated but drift_interval has " + std::to_string(p.drift_interval.size()) +
                " entries for " + std::to_string(n) + " set points");
    for (int k : p.drift_interval) require(k >= 0, "drift_interval entries must be >= 0, got " + std::to_string(k));
  }
  require(o.step_uT > 0 && std::isfinite(o.step_uT), "step_uT must be > 0, got " + str(o.step_uT));
  require(o.draws >= 2, "draws must be >= 2, got " + std::to_string(o.draws));
}

int interval_count(const std::vector<int>& intervals) {
  return intervals.empty() ? 0 : *std::max_element(intervals.begin(), intervals.end()) + 1;
}

Eigen::Vector3d polarity(const Eigen::Vector3d& current, bool follows) {
  if (!follows) return Eigen::Vector3d::Ones();
  return current.unaryExpr([](double v) { return v < 0 ? -1.0 : 1.0; });
}

// 1 where the current is negative: the set points that carry the negative polarity's own offset.
Eigen::Vector3d negative(const Eigen::Vector3d& current) {
  return current.unaryExpr([](double v) { return v < 0 ? 1.0 : 0.0; });
}

Matrix12d outer(const Jacobian& w) { return w * w.transpose(); }

// ---- Linearised propagation --------------------------------------------------------------------------

struct Sensitivities {
  Jacobian d_raw, d_B, d_m;  // 12 x 3N, 12 x 3N, 12 x N
  Jacobian e_B;              // 12 x 3N: d_B plus the magnitude's dependence on B when |B| is commanded
};

Sensitivities sensitivities(const FitFunction& fit, const CampaignPoints& p, const Samples& B0,
                            const Eigen::VectorXd& m0, double h, bool need_B, bool need_m) {
  const Eigen::Index n = p.raw_uT.cols();
  Sensitivities s;
  Samples raw = p.raw_uT, B = B0;
  Eigen::VectorXd m = m0;
  auto derivative = [&](double& x) -> Vector12d {
    const double x0 = x;
    x = x0 + h;
    const Vector12d plus = pack(fit(raw, B, m));
    x = x0 - h;
    const Vector12d minus = pack(fit(raw, B, m));
    x = x0;
    return (plus - minus) / (2 * h);
  };
  s.d_raw.resize(12, 3 * n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) s.d_raw.col(3 * i + a) = derivative(raw(a, i));
  s.d_B = Jacobian::Zero(12, 3 * n);
  if (need_B)
    for (Eigen::Index i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a) s.d_B.col(3 * i + a) = derivative(B(a, i));
  s.d_m = Jacobian::Zero(12, n);
  if (need_m)
    for (Eigen::Index i = 0; i < n; ++i) s.d_m.col(i) = derivative(m[i]);
  s.e_B = s.d_B;
  if (!p.reference_magnitude_uT && need_m)
    for (Eigen::Index i = 0; i < n; ++i) {
      const double norm = B0.col(i).norm();
      if (norm > 0)
        for (int a = 0; a < 3; ++a) s.e_B.col(3 * i + a) += s.d_m.col(i) * (B0(a, i) / norm);
    }
  return s;
}

std::vector<Matrix12d> linearised(const FitFunction& fit, const CampaignPoints& p, const CageUncertainty& u,
                                  const PropagationOptions& o, const Samples& B0, const Eigen::VectorXd& m0) {
  const Eigen::Index n = p.raw_uT.cols();
  const bool cage = !u.coil_matrix_covariance.isZero() || !u.ambient_sigma_uT.isZero() ||
                    !u.current_gain_sigma.isZero() || !u.current_offset_sigma_A.isZero() ||
                    !u.current_polarity_offset_sigma_A.isZero() || !u.current_resolution_sigma_A.isZero() ||
                    !u.drift_sigma_uT.isZero() || u.coil_temperature_scale_sigma > 0;
  const bool reference = p.reference_magnitude_uT && (u.reference_sigma_uT > 0 || u.reference_scale_sigma > 0);
  const bool need_m = reference || (cage && !p.reference_magnitude_uT);
  const Sensitivities s = sensitivities(fit, p, B0, m0, o.step_uT, cage, need_m);
  std::vector<Matrix12d> cov(kSourceCount, Matrix12d::Zero());

  // noise: each raw value independent with its own standard error.
  Jacobian w = s.d_raw;
  for (Eigen::Index i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) w.col(3 * i + a) *= p.raw_sigma_uT(a, i);
  cov[0] = outer(w);

  // cage_coil_matrix: δB_i = δC·I_i, so ∂θ/∂C_pq = Σ_i e_B(i, p)·I_q,i.
  Eigen::Matrix<double, 12, 9> jc = Eigen::Matrix<double, 12, 9>::Zero();
  for (Eigen::Index i = 0; i < n; ++i)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) jc.col(3 * r + c) += s.e_B.col(3 * i + r) * p.current_A(c, i);
  cov[1] = jc * u.coil_matrix_covariance * jc.transpose();

  // temperature: δC = ε·C.
  Vector12d jt = Vector12d::Zero();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) jt += jc.col(3 * r + c) * p.coil_uT_per_A(r, c);
  cov[6] = jt * jt.transpose() * (u.coil_temperature_scale_sigma * u.coil_temperature_scale_sigma);
  // ... and the sensor's own sensitivity change: δr_i,a = ε_a·ΔT_i·(r_i,a − r0_a), ε_a common to the campaign.
  if (!u.sensor_scale_tempco_sigma_per_C.isZero()) {
    Eigen::Matrix<double, 12, 3> js = Eigen::Matrix<double, 12, 3>::Zero();
    for (Eigen::Index i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a)
        js.col(a) +=
            s.d_raw.col(3 * i + a) * ((*p.temperature_change_C)[i] * (p.raw_uT(a, i) - p.zero_field_raw_uT[a]));
    cov[6] += js * u.sensor_scale_tempco_sigma_per_C.cwiseAbs2().asDiagonal() * js.transpose();
  }

  // cage_ambient: one δA for every set point.
  Eigen::Matrix<double, 12, 3> ja = Eigen::Matrix<double, 12, 3>::Zero();
  for (Eigen::Index i = 0; i < n; ++i) ja += s.e_B.middleCols<3>(3 * i);
  cov[2] = ja * u.ambient_sigma_uT.cwiseAbs2().asDiagonal() * ja.transpose();

  // supply_current: δB_i = C·δI_i with δI = I∘g + o∘s (common) + q_i (per set point).
  Eigen::Matrix<double, 12, 3> jg = Eigen::Matrix<double, 12, 3>::Zero(), jo = jg, jp = jg;
  Matrix12d resolution = Matrix12d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Matrix<double, 12, 3> gi = s.e_B.middleCols<3>(3 * i) * p.coil_uT_per_A;
    const Eigen::Vector3d I = p.current_A.col(i);
    jg += gi * I.asDiagonal();
    jo += gi * polarity(I, u.offset_follows_polarity).asDiagonal();
    jp += gi * negative(I).asDiagonal();
    const Eigen::Matrix<double, 12, 3> wi = gi * u.current_resolution_sigma_A.asDiagonal();
    resolution += wi * wi.transpose();
  }
  cov[3] = jg * u.current_gain_sigma.cwiseAbs2().asDiagonal() * jg.transpose() +
           jo * u.current_offset_sigma_A.cwiseAbs2().asDiagonal() * jo.transpose() +
           jp * u.current_polarity_offset_sigma_A.cwiseAbs2().asDiagonal() * jp.transpose() + resolution;

  // drift: one δA per ambient-check interval.
  if (!u.drift_sigma_uT.isZero()) {
    std::vector<Eigen::Matrix<double, 12, 3>> jd(static_cast<std::size_t>(interval_count(p.drift_interval)),
                                                 Eigen::Matrix<double, 12, 3>::Zero());
    for (Eigen::Index i = 0; i < n; ++i)
      jd[static_cast<std::size_t>(p.drift_interval[static_cast<std::size_t>(i)])] += s.e_B.middleCols<3>(3 * i);
    for (const auto& j : jd) cov[4] += j * u.drift_sigma_uT.cwiseAbs2().asDiagonal() * j.transpose();
  }

  // reference: each reading independent, plus a common relative error of the reference itself.
  if (reference) {
    const Vector12d js = s.d_m * m0;
    cov[5] = outer(s.d_m) * (u.reference_sigma_uT * u.reference_sigma_uT) +
             js * js.transpose() * (u.reference_scale_sigma * u.reference_scale_sigma);
  }
  return cov;
}

// ---- Monte Carlo propagation (JCGM 101) ------------------------------------------------------------------

struct Inputs {
  Eigen::Matrix3d C;
  Eigen::Vector3d A;
  Samples I, drift, raw;
  std::optional<Eigen::VectorXd> reference;
};

Vector12d refit(const FitFunction& fit, const Inputs& in) {
  Samples B = (in.C * in.I).colwise() + in.A;
  B += in.drift;
  const Eigen::VectorXd m = in.reference ? *in.reference : Eigen::VectorXd(B.colwise().norm().transpose());
  return pack(fit(in.raw, B, m));
}

Eigen::Matrix<double, 9, 9> square_root(const Matrix9d& cov) {
  const Eigen::SelfAdjointEigenSolver<Matrix9d> eig(cov);
  return eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

// The covariance term of one common input moved by ±1σ along one direction: Δ·Δᵀ, Δ = (θ(+) − θ(−)) / 2.
// Exact for a fit linear in that input and free of the second-order term otherwise (GUM 5.1.2; the ±σ
// points of an unscented transform). The common inputs are few per source, and a Monte Carlo of them carries
// a sampling error of 1/√(2·draws) per σ — with a seeded stream, the same error in every run.
template <class Move>
Matrix12d central(const FitFunction& fit, const Inputs& base, Move move) {
  Inputs up = base, down = base;
  move(up, 1.0);
  move(down, -1.0);
  const Vector12d d = (refit(fit, up) - refit(fit, down)) / 2;
  return d * d.transpose();
}

std::vector<Matrix12d> monte_carlo(const FitFunction& fit, const CampaignPoints& p, const CageUncertainty& u,
                                   const PropagationOptions& o) {
  const Eigen::Index n = p.raw_uT.cols();
  const Inputs base{p.coil_uT_per_A,     p.ambient_uT, p.current_A,
                    Samples::Zero(3, n), p.raw_uT,     p.reference_magnitude_uT};
  const bool reference = p.reference_magnitude_uT.has_value();
  const Eigen::Matrix<double, 9, 9> coil_root = square_root(u.coil_matrix_covariance);
  const int intervals = interval_count(p.drift_interval);
  std::vector<Matrix12d> cov(kSourceCount, Matrix12d::Zero());

  // The inputs of one value per set point (or per drift interval) are many: drawn, `draws` refits.
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(-0.5, 0.5);
  auto drawn = [&](int source, const auto& perturb) {
    // Each source its own stream, so that a budget line does not change when another source is stated.
    std::mt19937_64 rng(o.random_seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(source));
    Eigen::Matrix<double, 12, Eigen::Dynamic> draws(12, o.draws);
    for (int d = 0; d < o.draws; ++d) {
      Inputs in = base;
      perturb(in, rng);
      draws.col(d) = refit(fit, in);
    }
    const Vector12d mean = draws.rowwise().mean();
    const Jacobian centred = draws.colwise() - mean;
    return Matrix12d(centred * centred.transpose() / static_cast<double>(o.draws - 1));
  };

  // noise: each dwell mean's own standard error.
  if (!p.raw_sigma_uT.isZero())
    cov[0] = drawn(0, [&](Inputs& in, std::mt19937_64& rng) {
      for (Eigen::Index i = 0; i < n; ++i)
        for (int a = 0; a < 3; ++a) in.raw(a, i) += p.raw_sigma_uT(a, i) * normal(rng);
    });
  // cage_coil_matrix: ±1σ along each independent direction of Σ_C (the columns of its square root).
  for (int k = 0; k < 9; ++k)
    if (!coil_root.col(k).isZero())
      cov[1] += central(fit, base, [&](Inputs& in, double sign) {
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) in.C(r, c) += sign * coil_root(3 * r + c, k);
      });
  // cage_ambient: one δA per axis.
  for (int a = 0; a < 3; ++a)
    if (u.ambient_sigma_uT[a] > 0)
      cov[2] += central(fit, base, [&](Inputs& in, double sign) { in.A[a] += sign * u.ambient_sigma_uT[a]; });
  // supply_current: the common gain and offset per axis, then each set point's resolution (rectangular).
  for (int a = 0; a < 3; ++a) {
    if (u.current_gain_sigma[a] > 0)
      cov[3] +=
          central(fit, base, [&](Inputs& in, double sign) { in.I.row(a) *= 1 + sign * u.current_gain_sigma[a]; });
    if (u.current_offset_sigma_A[a] > 0)
      cov[3] += central(fit, base, [&](Inputs& in, double sign) {
        for (Eigen::Index i = 0; i < n; ++i)
          in.I(a, i) +=
              sign * u.current_offset_sigma_A[a] * polarity(p.current_A.col(i), u.offset_follows_polarity)[a];
      });
    if (u.current_polarity_offset_sigma_A[a] > 0)
      cov[3] += central(fit, base, [&](Inputs& in, double sign) {
        for (Eigen::Index i = 0; i < n; ++i)
          in.I(a, i) += sign * u.current_polarity_offset_sigma_A[a] * negative(p.current_A.col(i))[a];
      });
  }
  if (!u.current_resolution_sigma_A.isZero())
    cov[3] += drawn(3, [&](Inputs& in, std::mt19937_64& rng) {
      for (Eigen::Index i = 0; i < n; ++i)
        for (int a = 0; a < 3; ++a) in.I(a, i) += u.current_resolution_sigma_A[a] * std::sqrt(12.0) * uniform(rng);
    });
  // drift: one δA per ambient-check interval.
  if (!u.drift_sigma_uT.isZero())
    cov[4] = drawn(4, [&](Inputs& in, std::mt19937_64& rng) {
      Samples delta(3, intervals);
      for (int k = 0; k < intervals; ++k)
        for (int a = 0; a < 3; ++a) delta(a, k) = u.drift_sigma_uT[a] * normal(rng);
      for (Eigen::Index i = 0; i < n; ++i) in.drift.col(i) = delta.col(p.drift_interval[static_cast<std::size_t>(i)]);
    });
  // reference: each reading, then the reference's own common scale.
  if (reference && u.reference_sigma_uT > 0)
    cov[5] = drawn(5, [&](Inputs& in, std::mt19937_64& rng) {
      for (Eigen::Index i = 0; i < n; ++i) (*in.reference)[i] += u.reference_sigma_uT * normal(rng);
    });
  if (reference && u.reference_scale_sigma > 0)
    cov[5] +=
        central(fit, base, [&](Inputs& in, double sign) { *in.reference *= 1 + sign * u.reference_scale_sigma; });
  // temperature: the coil constants' common relative change, and the sensor's sensitivity per axis.
  if (u.coil_temperature_scale_sigma > 0)
    cov[6] += central(fit, base, [&](Inputs& in, double sign) { in.C *= 1 + sign * u.coil_temperature_scale_sigma; });
  for (int a = 0; a < 3; ++a)
    if (u.sensor_scale_tempco_sigma_per_C[a] > 0)
      cov[6] += central(fit, base, [&](Inputs& in, double sign) {
        for (Eigen::Index i = 0; i < n; ++i)
          in.raw(a, i) += sign * u.sensor_scale_tempco_sigma_per_C[a] * (*p.temperature_change_C)[i] *
                          (p.raw_uT(a, i) - p.zero_field_raw_uT[a]);
      });
  return cov;
}

BudgetLine line_of(std::string source, const Matrix12d& cov, const FitParams& at) {
  return {std::move(source), cov, figures_of(cov, at)};
}

void finish(Budget& b) {
  b.total_covariance = Matrix12d::Zero();
  for (int k = 0; k < kSourceCount; ++k) b.total_covariance += b.lines[static_cast<std::size_t>(k)].covariance;
  b.lines.resize(kSourceCount);
  b.lines.push_back(line_of("total", b.total_covariance, b.estimate));
  b.sigma_total_Kc = sigma_Kc_of(b.total_covariance);
  b.sigma_total_bc = sigma_bc_of(b.total_covariance);
}

}  // namespace

Eigen::Matrix<double, 9, 9> coil_covariance_relative(const Eigen::Matrix3d& C, double relative_sigma) {
  if (!(relative_sigma >= 0 && std::isfinite(relative_sigma)))
    throw std::invalid_argument("coil matrix relative sigma must be finite and >= 0, got " + str(relative_sigma));
  Matrix9d cov = Matrix9d::Zero();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const double s = relative_sigma * C.col(c).norm();
      cov(3 * r + c, 3 * r + c) = s * s;
    }
  return cov;
}

Eigen::Matrix<double, 9, 9> coil_covariance_per_element(const Eigen::Matrix3d& sigma) {
  Matrix9d cov = Matrix9d::Zero();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      if (!(sigma(r, c) >= 0 && std::isfinite(sigma(r, c))))
        throw std::invalid_argument("coil matrix sigma (" + std::to_string(r + 1) + "," + std::to_string(c + 1) +
                                    ") must be finite and >= 0, got " + str(sigma(r, c)));
      cov(3 * r + c, 3 * r + c) = sigma(r, c) * sigma(r, c);
    }
  return cov;
}

Samples commanded_fields(const CampaignPoints& p) { return (p.coil_uT_per_A * p.current_A).colwise() + p.ambient_uT; }

Eigen::VectorXd commanded_magnitudes(const CampaignPoints& p) {
  if (p.reference_magnitude_uT) return *p.reference_magnitude_uT;
  return commanded_fields(p).colwise().norm().transpose();
}

const char* to_string(Propagation method) {
  return method == Propagation::linearised
             ? "linearised (first-order, central differences through the fit)"
             : "Monte Carlo (JCGM 101, refits with drawn inputs) for the inputs of each set point; the common "
               "inputs by refits at ±1σ";
}

const BudgetLine& Budget::line(const std::string& source) const {
  for (const BudgetLine& l : lines)
    if (l.source == source) return l;
  throw std::out_of_range("no budget line '" + source + "'");
}

Budget propagate_budget(const FitFunction& fit, const CampaignPoints& points, const CageUncertainty& uncertainty,
                        const PropagationOptions& options) {
  check_inputs(points, uncertainty, options);
  const Samples B0 = commanded_fields(points);
  const Eigen::VectorXd m0 = commanded_magnitudes(points);
  Budget b;
  b.method = options.method;
  b.estimate = fit(points.raw_uT, B0, m0);
  const std::vector<Matrix12d> cov = options.method == Propagation::linearised
                                         ? linearised(fit, points, uncertainty, options, B0, m0)
                                         : monte_carlo(fit, points, uncertainty, options);
  for (int k = 0; k < kSourceCount; ++k)
    b.lines.push_back(line_of(kSources[k], cov[static_cast<std::size_t>(k)], b.estimate));
  finish(b);
  return b;
}

Budget budget_of_lines(const FitParams& estimate, Propagation method,
                       const std::vector<std::pair<std::string, Matrix12d>>& lines) {
  Budget b;
  b.method = method;
  b.estimate = estimate;
  for (const auto& [source, cov] : lines) {
    b.lines.push_back(line_of(source, cov, estimate));
    b.total_covariance += cov;
  }
  b.lines.push_back(line_of("total", b.total_covariance, estimate));
  b.sigma_total_Kc = sigma_Kc_of(b.total_covariance);
  b.sigma_total_bc = sigma_bc_of(b.total_covariance);
  return b;
}

Budget restrict_budget(const Budget& budget, const std::vector<std::string>& sources) {
  Budget b = budget;
  for (BudgetLine& l : b.lines)
    if (std::find(sources.begin(), sources.end(), l.source) == sources.end()) {
      l.covariance.setZero();
      l.figures = figures_of(l.covariance, b.estimate);
    }
  finish(b);
  return b;
}

}  // namespace hh::metrology
