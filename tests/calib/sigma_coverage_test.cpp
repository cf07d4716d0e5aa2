// SPDX-License-Identifier: MIT
// The full fit's reported σ against the scatter over seeds: z = (estimate − truth)/reported σ has RMS 1 for a hand
// rotation and for uniform coverage; and the fit's scale without its second-order bias 2σ²/H, which calibrate
// removes (calib/scale_bias.hpp, docs/calibrate.md), for a free, a known and per-sample magnitudes.
#include <cmath>
#include <string>

#include <catch2/catch.hpp>

#include "calib/calibrate.hpp"
#include "synthetic.hpp"

using namespace hh::calib;
using namespace hh::calib::test;

namespace {

// Kc's six distinct entries (it is symmetric), then bc.
constexpr int kRow[6] = {0, 1, 2, 0, 0, 1}, kCol[6] = {0, 1, 2, 1, 2, 2};

struct ZStats {
  // Kc (6), bc (3), H0.
  Eigen::Matrix<double, 10, 1> sum_z = Eigen::Matrix<double, 10, 1>::Zero();
  Eigen::Matrix<double, 10, 1> sum_z2 = Eigen::Matrix<double, 10, 1>::Zero();
  int runs = 0;
  [[nodiscard]] double rms(int k) const { return std::sqrt(sum_z2[k] / runs); }
  [[nodiscard]] double mean(int k) const { return sum_z[k] / runs; }
  [[nodiscard]] double rms_kc_bc() const { return std::sqrt(sum_z2.head<9>().sum() / (9.0 * runs)); }
};

// The bias H0 would have: the geometric residual's mean, (tr Σh − uᵀΣh u)/(2H0), plus the var(ρ)/H0 that fitting
// the scale of Kc at fixed H0 adds (it minimises the residual relative to the radius); Σh = σ²KcKcᵀ averaged over
// directions.
double h0_bias(const SymmetricCalibration& truth, double sigma) {
  return 2.0 / 3.0 * (truth.Kc * truth.Kc.transpose()).trace() * sigma * sigma / truth.H0;
}

ZStats z_stats(bool walk, int n, double noise_factor, int seeds) {
  Truth t = cross_coupled_truth();
  t.sigma *= noise_factor;
  const SymmetricCalibration truth = symmetric_truth(t);
  CalibrationOptions o;
  o.compute_coverage = false;
  ZStats s;
  for (int k = 0; k < seeds; ++k) {
    const Samples d = walk ? random_walk_directions(n, 8.0, 3000 + k) : uniform_directions(n, 3000 + k);
    const CalibrationResult r = calibrate(make_raw(d, t, 4000 + k), o);
    Eigen::Matrix<double, 10, 1> z;
    for (int e = 0; e < 6; ++e)
      z[e] = (r.Kc(kRow[e], kCol[e]) - truth.Kc(kRow[e], kCol[e])) / r.sigma_Kc(kRow[e], kCol[e]);
    for (int i = 0; i < 3; ++i) z[6 + i] = (r.bc[i] - truth.bc[i]) / r.sigma_bc[i];
    z[9] = (r.H0 - truth.H0) / r.sigma_H0;
    s.sum_z += z;
    s.sum_z2 += z.cwiseAbs2();
    ++s.runs;
  }
  return s;
}

}  // namespace

TEST_CASE("full-fit sigmas match the scatter over 400 seeds, hand rotation and uniform coverage",
          "[calib][uncertainty][sigma_coverage]") {
  // 400 seeds: the RMS z of one entry has a standard error of about 1/sqrt(800) = 0.035, that of the nine entries
  // of Kc and bc together about 0.015 (they are correlated). Bounds: 0.14 per entry (4 SE), 0.05 together — σ 9 %
  // too small (RMS z 1.10) fails, and so does a covariance that misses the normalisation's correlations.
  for (const bool walk : {true, false}) {
    const ZStats s = z_stats(walk, 3000, 1.0, 400);
    INFO((walk ? "random walk of 8° steps" : "uniform directions") << ", 3000 samples, σ 0.05 µT");
    CHECK(s.rms_kc_bc() == Approx(1.0).margin(0.05));
    for (int e = 0; e < 10; ++e) {
      INFO("reported number " << e << " (K11 K22 K33 K12 K13 K23 b1 b2 b3 H0): mean z " << s.mean(e) << ", RMS z "
                              << s.rms(e));
      CHECK(s.rms(e) == Approx(1.0).margin(0.14));
      // Unbiased to 4 standard errors (1/sqrt(400) = 0.05); H0's bias would be 0.1σ here.
      CHECK(std::abs(s.mean(e)) < 0.2);
    }
  }
}

TEST_CASE("the fit's scale has no second-order bias: free, known and per-sample magnitudes, over 300 seeds",
          "[calib][uncertainty][sigma_coverage]") {
  // At 4 × the noise (0.2 µT on 50 µT) the bias removed is 1.6 nT of H0 against σ_H0 ≈ 3.3 nT, and 32 ppm of the
  // gains with a known magnitude: 300 seeds measure each to about a ninth of that, so an uncorrected fit fails
  // (before the correction these seeds gave gains of −34 ± 3.6 ppm, and H0 within 4 SE of its 1.6 nT).
  Truth t = cross_coupled_truth();
  t.sigma *= 4;
  const SymmetricCalibration truth = symmetric_truth(t);
  const double bias = h0_bias(truth, t.sigma);
  const int seeds = 300;
  struct Mean {
    double sum = 0, sum2 = 0;
    void add(double v) { sum += v, sum2 += v * v; }
    [[nodiscard]] double mean(int n) const { return sum / n; }
    [[nodiscard]] double se(int n) const { return std::sqrt((sum2 / n - mean(n) * mean(n)) / n); }
  } free, known, per_sample;
  const double c = truth.H0 / t.H;  // symmetric_truth's normalisation: Kc at the known magnitude is truth.Kc / c
  const Eigen::Matrix3d Kc_known = truth.Kc / c;
  const auto gain_error = [&](const CalibrationResult& r) { return (r.Kc - Kc_known).trace() / Kc_known.trace(); };
  double mean_square_H = 0;
  for (int k = 0; k < seeds; ++k) {
    const Samples d = uniform_directions(4000, 6000 + k);
    const Samples raw = make_raw(d, t, 7000 + k);
    CalibrationOptions o;
    o.compute_coverage = false;
    free.add(calibrate(raw, o).H0 - truth.H0);
    o.field_magnitude_uT = t.H;
    known.add(gain_error(calibrate(raw, o)));
    // A cage run over 20, 40 and 60 µT with each sample's |B| known.
    Eigen::VectorXd H(d.cols());
    Samples shells(3, d.cols());
    for (Eigen::Index i = 0; i < d.cols(); ++i) {
      H[i] = 20.0 * static_cast<double>(1 + i % 3);
      shells.col(i) = H[i] * d.col(i);
    }
    Truth unit = t;
    unit.H = 1.0;
    CalibrationOptions p;
    p.compute_coverage = false;
    p.field_magnitudes_uT = H;
    per_sample.add(gain_error(calibrate(make_raw(shells, unit, 8000 + k), p)));
    mean_square_H = H.squaredNorm() / static_cast<double>(H.size());
  }
  const double gain_bias = bias / truth.H0, shells_bias = bias * truth.H0 / mean_square_H / c / c;
  INFO("H0 error " << free.mean(seeds) * 1e3 << " ± " << free.se(seeds) * 1e3 << " nT, uncorrected bias "
                   << bias * 1e3 << " nT");
  CHECK(bias > 5 * free.se(seeds));  // the test sees the bias it asks to be gone
  CHECK(std::abs(free.mean(seeds)) < 4 * free.se(seeds));
  INFO("gain error (known magnitude) " << known.mean(seeds) * 1e6 << " ± " << known.se(seeds) * 1e6
                                       << " ppm, uncorrected bias " << -gain_bias * 1e6 << " ppm");
  CHECK(gain_bias > 5 * known.se(seeds));
  CHECK(std::abs(known.mean(seeds)) < 4 * known.se(seeds));
  INFO("gain error (20/40/60 µT per sample) " << per_sample.mean(seeds) * 1e6 << " ± " << per_sample.se(seeds) * 1e6
                                              << " ppm, uncorrected bias " << -shells_bias * 1e6 << " ppm");
  CHECK(shells_bias > 5 * per_sample.se(seeds));
  CHECK(std::abs(per_sample.mean(seeds)) < 4 * per_sample.se(seeds));
}
