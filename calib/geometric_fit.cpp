#include "calib/geometric_fit.hpp"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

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
Eigen::Matrix<double, P, 1> jacobian_row(const Eigen::Vector3d& n, const Eigen::Vector3d& x) {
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
    m.template selfadjointView<Eigen::Upper>().rankUpdate(jacobian_row<P>(n, x), w);
    sum_w += w;
  }
  NoiseWeights out;
  out.JtWJ.template topLeftCorner<P, P>() = m.template selfadjointView<Eigen::Upper>();
  out.sum_w = sum_w;
  return out;
}

template <int P>
NormalEquations accumulate(const Samples& raw, const Eigen::Matrix3d& Kc, const Eigen::Vector3d& bc, double H0) {
  using Mat = Eigen::Matrix<double, P, P>;
  using Vec = Eigen::Matrix<double, P, 1>;
  Mat jtj = Mat::Zero();
  Vec jtr = Vec::Zero();
  double rss = 0;
  constexpr Eigen::Index block = 4096;  // partial sums keep rounding independent of N
  for (Eigen::Index start = 0; start < raw.cols(); start += block) {
    const Eigen::Index end = std::min<Eigen::Index>(raw.cols(), start + block);
    Mat jtj_b = Mat::Zero();
    Vec jtr_b = Vec::Zero();
    double rss_b = 0;
    for (Eigen::Index i = start; i < end; ++i) {
      const Eigen::Vector3d x = raw.col(i);
      const Eigen::Vector3d h = Kc * x + bc;
      const double rho = h.norm();
      const double r = rho - H0;
      const Eigen::Vector3d n = rho > 0 ? Eigen::Vector3d(h / rho) : Eigen::Vector3d::Zero();
      const Vec j = jacobian_row<P>(n, x);
      jtj_b.template selfadjointView<Eigen::Upper>().rankUpdate(j);
      jtr_b += r * j;
      rss_b += r * r;
    }
    jtj += jtj_b;
    jtr += jtr_b;
    rss += rss_b;
  }
  NormalEquations out;
  out.JtJ.template topLeftCorner<P, P>() = jtj.template selfadjointView<Eigen::Upper>();
  out.Jtr.template head<P>() = jtr;
  out.rss = rss;
  return out;
}

}  // namespace

NormalEquations normal_equations(const Samples& raw, Shape shape, const Eigen::Matrix3d& Kc,
                                 const Eigen::Vector3d& bc, double H0) {
  return shape == Shape::diagonal ? accumulate<6>(raw, Kc, bc, H0) : accumulate<9>(raw, Kc, bc, H0);
}

NoiseWeights noise_weights(const Samples& raw, Shape shape, const Eigen::Matrix3d& Kc, const Eigen::Vector3d& bc) {
  return shape == Shape::diagonal ? accumulate_weights<6>(raw, Kc, bc) : accumulate_weights<9>(raw, Kc, bc);
}

GeometricFit refine_geometric(const Samples& raw, Shape shape, const Eigen::Matrix3d& Kc0,
                              const Eigen::Vector3d& bc0, double H0, int max_iterations) {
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
    ++iterations;
    const Eigen::MatrixXd a = ne.JtJ.topLeftCorner(P, P);
    const Eigen::VectorXd g = ne.Jtr.head(P);
    bool accepted = false;
    // Marquardt's damping scaled by the diagonal: steps stay sensible whatever the units of a parameter.
    for (int attempt = 0; attempt < 30 && !accepted; ++attempt) {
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
        const double gain = ne.rss - ne_t.rss;
        const double step_rel = step.norm() / std::max(1e-300, p.head(P).norm());
        p = trial;
        ne = std::move(ne_t);
        lambda = std::max(lambda / 10, 1e-12);
        accepted = true;
        converged = gain <= 1e-13 * ne.rss || step_rel < 1e-13;
      } else {
        lambda *= 10;
      }
    }
    if (!accepted) converged = true;  // no downhill step left: at the minimum to rounding
  }
  GeometricFit fit;
  unpack(shape, p, fit.Kc, fit.bc);
  fit.H0 = H0;
  fit.rss = ne.rss;
  fit.iterations = iterations;
  fit.converged = converged;
  return fit;
}

Eigen::VectorXd residuals(const Samples& raw, const Eigen::Matrix3d& Kc, const Eigen::Vector3d& bc, double H0) {
  Eigen::VectorXd r(raw.cols());
  for (Eigen::Index i = 0; i < raw.cols(); ++i) r[i] = (Kc * raw.col(i) + bc).norm() - H0;
  return r;
}

Scaled normalise_scale(const Eigen::Matrix3d& Kc, const Eigen::Vector3d& bc, double H0) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(Kc, Eigen::EigenvaluesOnly);
  const double c = eig.eigenvalues().cwiseInverse().mean();
  return {c * Kc, c * bc, c * H0};
}

}  // namespace hh::calib
