// SPDX-License-Identifier: MIT
#pragma once
// The noise of a dwell mean, as variance components estimated from the data (docs/uncertainty-budget.md,
// "The noise model"):
//   white      σ²_w per sample, from the scatter within the dwells (pooled, after the dwell's mean and — where the
//              mains frequency is given — its first two harmonics are removed: spread sample instants average
//              pickup and ripple out of the mean, so they are not noise of it);
//   per dwell  a constant per dwell (aliased pickup and ripple, settling), independent from dwell to dwell;
//   drift      a slow part that follows from set point to set point (AR(1), coefficient ρ per set point).
// Per dwell and drift together are the excess over σ²_w/n, by the method of moments on the fit's dwell-mean
// residuals, E[r²] = (1 − h)·(σ²_w/n + excess), h the leverage; their lag-1 and lag-2 covariances split it. The
// joint fit whitens its residuals with this model (calib/joint_solver.hpp): with ρ = 0 that is the weight
// 1/(σ²_w/n + σ²_d) per dwell mean.
#include <string>
#include <vector>

#include <Eigen/Core>

namespace hh::calib {

// Within-dwell scatter of one dwell: per axis the sum of squared residuals of the samples about the dwell's mean
// and, when mains_hz > 0, sin/cos of the mains frequency and of twice it at the sample instants (those columns the
// instants cannot separate from the mean are dropped), with its degrees of freedom.
struct DwellScatter {
  Eigen::Vector3d ss_uT2 = Eigen::Vector3d::Zero();
  int dof = 0;
};
// The mains columns of a dwell's design: sin and cos of the mains frequency and of twice it (pickup and the
// rectifiers' ripple) at each instant, about the instants' mean (n x 4).
[[nodiscard]] Eigen::MatrixXd mains_columns(const Eigen::VectorXd& times_s, double mains_hz);
// times_s: n instants; values: 3 x n. mains_hz <= 0: about the mean only.
[[nodiscard]] DwellScatter dwell_scatter(const Eigen::VectorXd& times_s, const Eigen::Matrix3Xd& values,
                                         double mains_hz);

// The components, for code that acts on which one dominates.
enum class NoiseComponent { white, per_dwell, drift };
[[nodiscard]] const char* to_string(NoiseComponent c);  // "white", "per_dwell", "drift"

// One channel's components (a sensor axis, or the reference), as standard deviations in µT.
struct NoiseComponents {
  double white_per_sample_uT = 0;  // σ_w
  double white_mean_uT = 0;        // σ_w/√n̄: a typical dwell mean's white part
  double per_dwell_uT = 0;         // the constant per dwell not shared with the neighbours
  double drift_uT = 0;             // the part that follows from set point to set point (AR(1))
  double drift_correlation = 0;    // its coefficient from one set point to the next
  double flicker_uT = 0;           // √h of the 1/f part slower than the drift (flicker_level)
  double chi2_white_per_dof = 0;   // the dwell-mean residuals against the white part alone
  int dwells = 0;
  [[nodiscard]] double excess_variance_uT2() const { return per_dwell_uT * per_dwell_uT + drift_uT * drift_uT; }
  // The largest share of a dwell mean's variance (ties: per_dwell, then drift, then white).
  [[nodiscard]] NoiseComponent dominant_component() const;
  // Its name: "white", "per_dwell" or "drift".
  [[nodiscard]] std::string dominant() const { return to_string(dominant_component()); }
};

// The method-of-moments estimate of the excess variance per dwell mean, from residuals r, their white variances
// v_white and leverages h (all one channel, in any order): (Σ r² − Σ (1 − h)·v_white) / Σ (1 − h), at least 0.
[[nodiscard]] double excess_variance(const Eigen::VectorXd& r, const Eigen::VectorXd& v_white,
                                     const Eigen::VectorXd& h);

// The 1/f ("flicker") part of a channel's noise, slower than the short-range model (white, per dwell, AR(1))
// resolves, as the level h of its one-sided spectrum S(f) = h/f (µT²). A sensor's 1/f noise has variance h·ln 10
// in every decade, so its part slower than the campaign is a constant and a trend that no fit can tell from the
// offset and a temperature coefficient; h is what the campaign can measure of it.
// Estimated from the Allan variance of the residuals r (time order, instants t_s) at averaging times from
// min_block_s up to an eighth of the span in octaves, less what the covariance V of the independent parts (white,
// per dwell) predicts, pooled over every pair of neighbouring blocks: the Allan variance of 1/f noise is 2 ln 2·h
// at every averaging time. Zero unless that excess is above twice its standard error. Slow noise the noise model
// calls AR(1) over a few set points counts here too: a campaign of minutes cannot tell it from 1/f noise, and
// taking it for 1/f noise is the side that does not understate the offsets (docs/uncertainty-budget.md).
struct FlickerEstimate {
  double level_uT2 = 0;                      // h (0: not significant)
  double excess_uT2 = 0, excess_se_uT2 = 0;  // the pooled Allan excess and its standard error
  int octaves = 0;                           // averaging times used (0: the span is too short to tell)
};
[[nodiscard]] FlickerEstimate flicker_level(const Eigen::VectorXd& t_s, const Eigen::VectorXd& r,
                                            const Eigen::MatrixXd& V, double min_block_s);
// The covariance at the instants t_s of 1/f noise of level h over the band low_hz … high_hz: a sum of Lorentzians
// (Ornstein–Uhlenbeck processes) one decade apart, the standard approximation of a 1/f spectrum, each of
// variance h·ln(high/low)/decades so that the band's variance is h·ln(high/low).
[[nodiscard]] Eigen::MatrixXd flicker_covariance(const Eigen::VectorXd& t_s, double level_uT2, double low_hz,
                                                 double high_hz);

// A residual ambient field common to every instrument in the cage at one instant (the slow part of the lab's field
// the fitted drift polynomial and the step detection leave): a 3-vector x_k per set point (time rank k), each
// component an AR(1) of variance level_uT2 and coefficient correlation per set point, seen by observation o as
// gain_o·x_k (gain: the observation's derivative by the ambient). Two instruments share nothing else, so the
// products of residuals of DIFFERENT instruments measure it alone: E[r_o·r_o'] = level·ρ^|k−k'|·gain_o·gain_o'.
// The level is the regression of those products at one set point on gain_o·gain_o' (through the origin), its
// standard error Newey–West over `lags` neighbouring set points (the products follow the drift). The same
// regressions one and two set points apart (c1, c2) split it as the channels' own excess is split: ρ = c2/c1, the
// AR(1) part c1/ρ, and the rest of it a part common to the instruments but independent from set point to set point
// (the cage's own field at a dwell: ripple, eddy currents after the step). Zero unless the level is above twice
// its standard error.
struct CommonDriftEstimate {
  double level_uT2 = 0;            // the AR(1) part's variance per component (0: not significant)
  double correlation = 0;          // its ρ per set point, within 0 … 0.98
  double per_dwell_uT2 = 0;        // the part independent from set point to set point
  double raw_uT2 = 0, se_uT2 = 0;  // the regression at one set point (both parts) and its standard error
  int pairs = 0;                   // products at one set point used
};
// rank: per observation its set point's rank in time order; instrument: which instrument made it (the same number
// for one chip's axes); gain and r: its ambient gain and residual.
[[nodiscard]] CommonDriftEstimate common_drift_level(const std::vector<int>& rank, const std::vector<int>& instrument,
                                                     const std::vector<Eigen::Vector3d>& gain,
                                                     const Eigen::VectorXd& r, int lags);
// The common part's covariance per component between two set points `gap` apart in time order:
// level·ρ^gap + per_dwell·[gap = 0].
[[nodiscard]] double common_drift_at(double level_uT2, double correlation, double per_dwell_uT2, int gap);
// Its covariance between the observations: (level·ρ^|rank_i − rank_j| + per_dwell·[rank_i = rank_j])·gain_i·gain_j.
[[nodiscard]] Eigen::MatrixXd common_drift_covariance(const std::vector<int>& rank,
                                                      const std::vector<Eigen::Vector3d>& gain, double level_uT2,
                                                      double correlation, double per_dwell_uT2 = 0);

// Newey–West (Bartlett weights over `lags` neighbours) of per-set-point score vectors g (P x M, columns in time
// order): Σ_|l|≤L (1 − |l|/(L+1)) Σ_t g_t·g_(t+l)ᵀ.
[[nodiscard]] Eigen::MatrixXd newey_west(const Eigen::MatrixXd& scores, int lags);

}  // namespace hh::calib
