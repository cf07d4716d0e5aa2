// SPDX-License-Identifier: MIT
#pragma once
// Internal to the joint fit: the noise model as a whitening filter, Levenberg–Marquardt on the whitened problem,
// the rank check that refuses an undetermined design, the noise model's update from the residuals, and the
// covariance (model-based, or Newey–West when the whitened residuals still correlate).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "calib/joint_model.hpp"

namespace hh::calib::joint {

// Each channel's observations in time order (index[channel]), and each observation's set point's rank in time.
struct Series {
  std::vector<std::vector<Eigen::Index>> index;
  std::vector<int> rank;  // per observation
};
[[nodiscard]] Series series_of(const Problem& p);

// Per channel, a dwell mean's error in time order: white (v_t, known per dwell) + a constant per dwell (nugget,
// independent) + an AR(1) over consecutive set points (variance ar, coefficient rho per set point; a gap of k set
// points correlates by rhoᵏ). Shared by every channel: a residual ambient field x (3-vector, cage gauge frame,
// each component an AR(1) of variance `common` and coefficient `common_rho` per set point, plus a part
// `common_nugget` independent from set point to set point) that enters observation
// o as gain[o]·x (its derivative by the ambient: the field's direction for the reference, the sensing axis for a
// sensor), so that it correlates the instruments at one instant (noise_model.hpp, common_drift_level).
struct NoiseState {
  std::vector<double> nugget, ar, rho;
  double common = 0, common_rho = 0, common_nugget = 0;
  std::vector<Eigen::Vector3d> gain;  // per observation (empty unless common + common_nugget > 0)
  [[nodiscard]] bool empty() const { return nugget.empty(); }
  [[nodiscard]] bool has_common() const { return common + common_nugget > 0 && !gain.empty(); }
  [[nodiscard]] double excess(int channel) const;
};

// Each observation's derivative by the ambient (its degree-0 term, gauge frame) at theta: the gains of the common
// residual ambient.
[[nodiscard]] std::vector<Eigen::Vector3d> ambient_gains(const Problem& problem, const Layout& layout,
                                                         const Eigen::VectorXd& theta);

// The whitening Σ^(-1/2) of that model (a Kalman filter over the set points in time order: its innovations are
// white), channel by channel when there is no common part, else over the joint state (x, every channel's AR part);
// applied to residuals and Jacobians; `adjoint` applies its transpose.
class Whitener {
 public:
  Whitener(const Problem& problem, const NoiseState& noise);
  void forward(Eigen::VectorXd& e) const;
  void forward(Eigen::MatrixXd& J) const;
  void adjoint(Eigen::MatrixXd& Z) const;  // Z ← Whᵀ·Z

 private:
  template <typename Rows>
  void forward_rows(Rows& m) const;
  template <typename Rows>
  void forward_joint(Rows& m) const;
  std::vector<std::vector<Eigen::Index>> series_;  // per channel: observation indices in time order
  std::vector<double> f_, k_, step_;               // per observation: 1/√F, the gain, rhoᵏ to its predecessor
  // The joint filter (common part present): observations per set point in time order, each one's channel and
  // ambient gain, the Kalman gain over the state (x's AR part 3, its independent part 3, then one AR part per
  // channel), and the state's transition.
  bool joint_ = false;
  std::vector<std::vector<Eigen::Index>> by_rank_;
  std::vector<int> channel_;
  std::vector<Eigen::Vector3d> gain_;
  std::vector<Eigen::VectorXd> kalman_;
  Eigen::VectorXd transition_;
};

struct Solution {
  Eigen::VectorXd theta;
  Eigen::VectorXd residual;  // observation − model
  Eigen::VectorXd white;     // the whitened residual
  Eigen::MatrixXd J;         // whitened Jacobian at theta
  Eigen::MatrixXd H;         // Jᵀ·J (whitened)
  double cost = 0;           // |white|²
  int iterations = 0;
};

// Throws CalibrationRefused naming the undetermined parameters when H is singular (after scaling each parameter
// to its own information).
void check_rank(const Eigen::MatrixXd& H, const Layout& layout, const std::vector<std::string>& sensor_names);

[[nodiscard]] Solution solve(const Problem& problem, const Layout& layout, Eigen::VectorXd theta,
                             const Whitener& whitener, int max_iterations,
                             const std::vector<std::string>& sensor_names);

// The components from the raw residuals: per channel the excess variance by the method of moments
// (E[r²] = (1 − h)·(v + excess), h the leverage), split by the lag-1 and lag-2 covariances into the AR(1) part
// (rho = γ₂/γ₁, ar = γ₁/rho) and the nugget.
// With gains (ambient_gains), first the common residual ambient from the products of residuals of different
// instruments (noise_model.hpp, common_drift_level; `lags` neighbours for its standard error), whose part is then
// taken out of each channel's moments.
[[nodiscard]] NoiseState estimate_noise(const Problem& problem, const Solution& s,
                                        const std::vector<Eigen::Vector3d>& gains = {}, int lags = 20);
[[nodiscard]] Eigen::VectorXd leverages(const Solution& s);

// θ's covariance: model-based H⁻¹, unless the whitened residuals still correlate over neighbouring set points (a
// Box–Pierce test per channel over `lags` neighbours, summed over the channels, p < 0.01): then Newey–West,
// c·H⁻¹·S·H⁻¹ with S the whitened scores' covariance over those neighbours, c = N/(N − P).
struct Robust {
  Eigen::MatrixXd covariance, H_inverse;
  Eigen::MatrixXd S;  // the scores' Newey–West covariance (empty unless correlated)
  bool correlated = false;
  double correlation_chi2 = 0, correlation_p = 1;
  int correlation_dof = 0, lags = 0;
};
[[nodiscard]] Robust robust_covariance(const Problem& problem, const Solution& s, int lags);

// The Wald statistic of θ[indices] = 0 against `covariance`, and its χ² p.
struct Wald {
  double chi2 = 0, p = 1;
  int dof = 0;
};
[[nodiscard]] Wald wald_test(const Eigen::VectorXd& theta, const Eigen::MatrixXd& covariance,
                             const std::vector<int>& indices);

}  // namespace hh::calib::joint
