// SPDX-License-Identifier: MIT
#include "calib/geometric_fit.hpp"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "calib/outer_product.hpp"

namespace hh::calib {

Params pack(Shape shape, const Eigen::Matrix3d& Kc, const Eigen::Vector3d& bc) {
  Params p = Params::Zero();
  if (shape == Shape::diagonal) {
    p << Kc(0, 0), Kc(1, 1), Kc(2, 2), bc.x(), bc.y(), bc.z(), 0, 0, 0;
  } else {
    p << Kc(0, 0), Kc(1, 1), Kc(2, 2), Kc(0, 1), Kc(0, 2), Kc(1, 2), bc.x(), bc.y(), bc.z();
  }
  return p;
}

void unpack(Shape shape, const Params& p, Eigen::Matrix3d& Kc, Eigen::Vector3d& bc) {
  if (shape == Shape::diagonal) {
    Kc = Eigen::Vector3d(p[0], p[1], p[2]).asDiagonal();
    bc = Eigen::Vector3d(p[3], p[4], p[5]);
  } else {
    Kc << p[0], p[3], p[4],  //
        p[3], p[1], p[5],    //
        p[4], p[5], p[2];
    bc = Eigen::Vector3d(p[6], p[7], p[8]);
  }
}

namespace {

// Jacobian row of r = |Kc x + bc| − H0 with respect to the parameters, n = h/|h|.
template <int P>
inline Eigen::Matrix<double, P, 1> jacobian_row(const Eigen::Vector3d& n, const Eigen::Vector3d& x) {
  Eigen::Matrix<double, P, 1> j;
  if constexpr (P == 6) {
    j << n.x() * x.x(), n.y() * x.y(), n.z() * x.z(), n.x(), n.y(), n.z();
  } else {
    j << n.x() * x.x(), n.y() * x.y(), n.z() * x.z(), n.x() * x.y() + n.y() * x.x(), n.x() * x.z() + n.z() * x.x(),
        n.y() * x.z() + n.z() * x.y(), n.x(), n.y(), n.z();
  }
  return j;
}

template <int P>
NoiseWeights accumulate_weights(const Samples& raw, const Eigen::Matrix3d& Kc, const Eigen::Vector3d& bc) {
  using Mat = Eigen::Matrix<double, P, P>;
  Mat m = Mat::Zero();
  double sum_w = 0;
  for (Eigen::Index i = 0; i < raw.cols(); ++i) {
    const Eigen::Vector3d x = raw.col(i);
    const Eigen::Vector3d h = Kc * x + bc;
    const double rho = h.norm();
    if (!(rho > 0)) continue;
    const Eigen::Vector3d n = h / rho;
    const double w = (Kc.transpose() * n).squaredNorm();
    add_outer_upper<P>(m, jacobian_row<P>(n, x), w);
    sum_w += w;
  }
  NoiseWeights out;
  out.JtWJ.template topLeftCorner<P, P>() = symmetric_from_upper<P>(m);
  out.sum_w = sum_w;
  return out;
}

// Jacobian rows are gathered into blocks of kBlock columns and multiplied as one matrix product: a rank-256
// update of JᵀJ runs at matrix-multiply speed, where 256 rank-1 updates would not (see bench_calib).
constexpr Eigen::Index kBlock = 256;

template <int P>
NormalEquations accumulate(const Samples& raw, const Eigen::Matrix3d& Kc, const Eigen::Vector3d& bc,
                           const Radius& H0) {
  using Mat = Eigen::Matrix<double, P, P>;
  using Vec = Eigen::Matrix<double, P, 1>;
  Mat jtj = Mat::Zero();
  Vec jtr = Vec::Zero();
  double rss = 0;
  Eigen::Matrix<double, P, kBlock> J;
  Eigen::Matrix<double, kBlock, 1> r;
  for (Eigen::Index start = 0; start < raw.cols(); start += kBlock) {
    const Eigen::Index m = std::min<Eigen::Index>(kBlock, raw.cols() - start);
    for (Eigen::Index k = 0; k < m; ++k) {
      const Eigen::Vector3d x = raw.col(start + k);
      const Eigen::Vector3d h = Kc * x + bc;
      const double rho = h.norm();
      const Eigen::Vector3d n = rho > 0 ? Eigen::Vector3d(h / rho) : Eigen::Vector3d::Zero();
      J.col(k) = jacobian_row<P>(n, x);
      r[k] = rho - H0[start + k];
    }
    // Per-block partial sums also keep the rounding of the totals independent of N.
    jtj.noalias() += J.leftCols(m) * J.leftCols(m).transpose();
    jtr.noalias() += J.leftCols(m) * r.head(m);
    rss += r.head(m).squaredNorm();
  }
  NormalEquations out;
  out.JtJ.template topLeftCorner<P, P>() = jtj;
  out.Jtr.template head<P>() = jtr;
  out.rss = rss;
  return out;
}

}  // namespace

NormalEquations normal_equations(const Samples& raw, Shape shape, const Eigen::Matrix3d& Kc,
                                 const Eigen::Vector3d& bc, const Radius& H0) {
  return shape == Shape::diagonal ? accumulate<6>(raw, Kc, bc, H0) : accumulate<9>(raw, Kc, bc, H0);
}

NoiseWeights noise_weights(const Samples& raw, Shape shape, const Eigen::Matrix3d& Kc, const Eigen::Vector3d& bc) {
  return shape == Shape::diagonal ? accumulate_weights<6>(raw, Kc, bc) : accumulate_weights<9>(raw, Kc, bc);
}

GeometricFit refine_geometric(const Samples& raw, Shape shape, const Eigen::Matrix3d& Kc0, const Eigen::Vector3d& bc0,
                              const Radius& H0, int max_iterations) {
  const int P = parameter_count(shape);
  Params p = pack(shape, Kc0, bc0);
  Eigen::Matrix3d Kc;
  Eigen::Vector3d bc;
  unpack(shape, p, Kc, bc);
  NormalEquations ne = normal_equations(raw, shape, Kc, bc, H0);
  double lambda = 1e-4;
  int iterations = 0;
  bool converged = false;
  while (iterations < max_iterations && !converged) {
    const Eigen::MatrixXd a = ne.JtJ.topLeftCorner(P, P);
    const Eigen::VectorXd g = ne.Jtr.head(P);
    // The Gauss–Newton decrement gᵀ(JᵀJ)⁻¹g is the most the RSS can still fall: once it is at rounding
    // level the fit is done, and no pass over the data is spent on steps that cannot succeed.
    const Eigen::VectorXd gn = a.ldlt().solve(g);
    const double decrement = g.dot(gn);
    if (!(decrement > 1e-12 * ne.rss)) {
      converged = std::isfinite(decrement);
      break;
    }
    ++iterations;
    bool accepted = false;
    // Marquardt's damping scaled by the diagonal: steps stay sensible whatever the units of a parameter.
    for (int attempt = 0; attempt < 12 && !accepted; ++attempt) {
      Eigen::MatrixXd damped = a;
      damped.diagonal() *= 1.0 + lambda;
      const Eigen::VectorXd step = damped.ldlt().solve(-g);
      if (!step.allFinite()) {
        lambda *= 10;
        continue;
      }
      Params trial = p;
      trial.head(P) += step;
      Eigen::Matrix3d Kc_t;
      Eigen::Vector3d bc_t;
      unpack(shape, trial, Kc_t, bc_t);
      NormalEquations ne_t = normal_equations(raw, shape, Kc_t, bc_t, H0);
      if (std::isfinite(ne_t.rss) && ne_t.rss <= ne.rss) {
        p = trial;
        ne = std::move(ne_t);
        lambda = std::max(lambda / 10, 1e-12);
        accepted = true;
      } else {
        lambda *= 10;
      }
    }
    if (!accepted) {
      converged = true;  // no downhill step at any damping: at the minimum to rounding
      break;
    }
  }
  GeometricFit fit;
  unpack(shape, p, fit.Kc, fit.bc);
  fit.H0 = H0.nominal;
  fit.rss = ne.rss;
  fit.iterations = iterations;
  fit.converged = converged;
  return fit;
}

Eigen::VectorXd residuals(const Samples& raw, const Eigen::Matrix3d& Kc, const Eigen::Vector3d& bc,
                          const Radius& H0) {
  Eigen::VectorXd r(raw.cols());
  for (Eigen::Index i = 0; i < raw.cols(); ++i) r[i] = (Kc * raw.col(i) + bc).norm() - H0[i];
  return r;
}

Scaled normalise_scale(const Eigen::Matrix3d& Kc, const Eigen::Vector3d& bc, double H0) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(Kc, Eigen::EigenvaluesOnly);
  const double c = eig.eigenvalues().cwiseInverse().mean();
  return {c * Kc, c * bc, c * H0};
}

}  // namespace hh::calib
