// SPDX-License-Identifier: MIT
// Statistical behaviour of the models against synthetic truth. Tolerances come from σ and N: offsets
// σ·√(3/N), scales (σ/H)·√(6/N) for isotropic directions (synthetic.hpp), with 6 of those sigmas as the bound.
#include "calib/calibrate.hpp"

#include <algorithm>
#include <set>

#include <catch2/catch.hpp>

#include "synthetic.hpp"

using namespace hh::calib;
using namespace hh::calib::test;

namespace {

// The standard deviation the radial residual should have: the raw noise σ carried through Kc and projected
// on each calibrated direction u: σ·|Kcᵀu|.
double expected_residual_sigma(const Samples& raw, const CalibrationResult& r, double sigma) {
  double sum = 0;
  for (Eigen::Index i = 0; i < raw.cols(); ++i) {
    const Eigen::Vector3d u = (r.Kc * raw.col(i) + r.bc).normalized();
    sum += (r.Kc.transpose() * u).squaredNorm();
  }
  return sigma * std::sqrt(sum / static_cast<double>(raw.cols()));
}

double spread(const Eigen::Vector3d& s) { return (s.maxCoeff() - s.minCoeff()) / s.mean(); }

}  // namespace

TEST_CASE("diagonal on the published slide's data recovers K and b to the noise", "[calib][diagonal]") {
  const Truth t = hu2019_slide_truth();
  const int n = 3000;
  const Samples raw = make_raw(random_walk_directions(n, 6.0, 11), t, 12);
  const CalibrationResult r = calibrate(raw, with_model(Model::diagonal));
  // Kc = diag(H0/Rᵢ) with Rᵢ = H·Kᵢᵢ, so Kc·K = (H0/H)·I.
  const Eigen::Matrix3d KcK = r.Kc * t.K / (r.H0 / t.H);
  const double scale_tol = 6 * scale_sigma_theory(t.sigma, t.H * 0.8, n);
  CHECK((KcK - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < scale_tol);
  CHECK(r.H0 == Approx(t.H * t.K.diagonal().mean()).epsilon(scale_tol));
  CHECK((r.centre_uT - t.b).cwiseAbs().maxCoeff() < 6 * offset_sigma_theory(t.sigma * 1.5, n));
  CHECK(r.fitted_model == Model::diagonal);
}

TEST_CASE("full reaches the noise on 0.8 % cross-coupling and 4° misalignment, diagonal cannot", "[calib][full]") {
  const Truth t = cross_coupled_truth();
  const int n = 4000;
  const Samples raw = make_raw(uniform_directions(n, 21), t, 22);

  const CalibrationResult full = calibrate(raw, with_model(Model::full));
  const double sigma_res = expected_residual_sigma(raw, full, t.sigma);
  CHECK(full.residual_rms_uT <= 1.10 * sigma_res);
  // Kc·K is proportional to a rotation: equal singular values.
  CHECK(spread(singular_values(full.Kc * t.K)) < 3e-3);
  CHECK((full.Kc - full.Kc.transpose()).cwiseAbs().maxCoeff() < 1e-15);
  CHECK((full.centre_uT - t.b).cwiseAbs().maxCoeff() < 6 * offset_sigma_theory(t.sigma, n));

  const CalibrationResult diag = calibrate(raw, with_model(Model::diagonal));
  CHECK(diag.residual_rms_uT > 3 * sigma_res);
  CHECK(spread(singular_values(diag.Kc * t.K)) > 5e-3);
}

TEST_CASE("known magnitude recovers the absolute scale", "[calib][known-magnitude]") {
  Truth t = cross_coupled_truth();
  t.K *= 1.05;     // a 5 % gain error that only the known magnitude can reveal
  t.sigma = 0.05;  // σ/H0 = 1e-3
  const int n = 4000;
  const Samples raw = make_raw(uniform_directions(n, 31), t, 32);
  CalibrationOptions o;
  o.field_magnitude_uT = t.H;
  const CalibrationResult r = calibrate(raw, o);
  CHECK(r.H0 == t.H);
  CHECK(r.known_magnitude);
  const Eigen::Vector3d s = singular_values(r.Kc * t.K);
  CHECK((s.array() - 1.0).abs().maxCoeff() < 2e-3);
  CHECK(r.sigma_H0 == 0.0);

  // Without the magnitude, the scale is only relative: H0 is the mean semi-axis, not the true field.
  const CalibrationResult free = calibrate(raw, CalibrationOptions{});
  CHECK(free.H0 == Approx(1.05 * t.H).epsilon(2e-3));
}

TEST_CASE("auto picks diagonal for axis-aligned data and full for cross-coupled data, and says why",
          "[calib][auto]") {
  const int n = 3000;
  const Samples aligned = make_raw(uniform_directions(n, 41), hu2019_slide_truth(), 42);
  const CalibrationResult a = calibrate(aligned, with_model(Model::automatic));
  CHECK(a.model == Model::automatic);
  CHECK(a.fitted_model == Model::diagonal);
  REQUIRE(a.selection);
  CHECK(a.selection->rfind("diagonal: BIC", 0) == 0);

  const Samples coupled = make_raw(uniform_directions(n, 43), cross_coupled_truth(), 44);
  const CalibrationResult c = calibrate(coupled, with_model(Model::automatic));
  CHECK(c.fitted_model == Model::full);
  REQUIRE(c.selection);
  CHECK(c.selection->find("significant") != std::string::npos);
}

TEST_CASE("robust: 2 % spikes of 30-80 µT are flagged and do not move the fit", "[calib][robust]") {
  const Truth t = cross_coupled_truth();
  const int n = 5000;
  Samples raw = make_raw(uniform_directions(n, 51), t, 52);
  const Samples clean = raw;
  const auto spiked = add_spikes(raw, 0.02, 30, 80, 53);
  const std::set<std::size_t> spike_set(spiked.begin(), spiked.end());

  CalibrationOptions o;
  o.robust = true;
  const CalibrationResult r = calibrate(raw, o);
  std::size_t caught = 0, false_flags = 0;
  for (std::size_t i : r.outliers) (spike_set.count(i) ? caught : false_flags)++;
  CHECK(static_cast<double>(caught) >= 0.90 * static_cast<double>(spiked.size()));
  CHECK(static_cast<double>(false_flags) <= 0.01 * static_cast<double>(n - spiked.size()));
  CHECK(r.n_used == static_cast<std::size_t>(n) - r.outliers.size());

  // Residual of the inliers at the noise; the fit agrees with the fit of the spike-free data.
  Samples inliers(3, static_cast<Eigen::Index>(r.n_used));
  const std::set<std::size_t> flagged(r.outliers.begin(), r.outliers.end());
  for (Eigen::Index i = 0, j = 0; i < raw.cols(); ++i)
    if (!flagged.count(static_cast<std::size_t>(i))) inliers.col(j++) = raw.col(i);
  CHECK(r.residual_rms_uT <= 1.15 * expected_residual_sigma(inliers, r, t.sigma));
  const CalibrationResult reference = calibrate(clean, CalibrationOptions{});
  CHECK((r.centre_uT - reference.centre_uT).cwiseAbs().maxCoeff() < 6 * offset_sigma_theory(t.sigma, n));
  CHECK(spread(singular_values(r.Kc * t.K)) < 3e-3);
}

TEST_CASE("without --robust, spikes give a worse fit, a warning, and never NaN", "[calib][robust]") {
  Samples raw = make_raw(uniform_directions(3000, 61), cross_coupled_truth(), 62);
  add_spikes(raw, 0.02, 30, 80, 63);
  const CalibrationResult r = calibrate(raw, CalibrationOptions{});
  CHECK(r.Kc.allFinite());
  CHECK(r.residual_rms_uT > 0.5);
  CHECK(std::any_of(r.warnings.begin(), r.warnings.end(),
                    [](const std::string& w) { return w.find("--robust") != std::string::npos; }));
  CHECK(r.outliers.empty());
}

TEST_CASE("a spherical cap left empty still calibrates, with larger predicted sigma along the gap", "[calib][cap]") {
  const Truth t = cross_coupled_truth();
  const int n = 3000;
  const Samples raw = make_raw(directions_missing_cap(n, 60.0, 71), t, 72);
  CalibrationOptions o;
  o.noise_sigma_uT = t.sigma;
  const CalibrationResult r = calibrate(raw, o);
  CHECK(spread(singular_values(r.Kc * t.K)) < 3e-3);
  CHECK(r.predicted_sigma_offset_nT.z() > 1.5 * r.predicted_sigma_offset_nT.x());
  CHECK((r.centre_uT - t.b).cwiseAbs().maxCoeff() < 6 * r.predicted_sigma_offset_nT.maxCoeff() * 1e-3 * 1.1);
}

TEST_CASE("chi-square adequacy: p is not small at the true noise and tiny at half of it", "[calib][chi2]") {
  const Truth t = cross_coupled_truth();
  const Samples raw = make_raw(uniform_directions(3000, 81), t, 82);
  CalibrationOptions o;
  o.noise_sigma_uT = t.sigma;
  const CalibrationResult right = calibrate(raw, o);
  REQUIRE(right.chi2_p);
  CHECK(*right.chi2_p > 1e-3);
  o.noise_sigma_uT = t.sigma / 2;
  const CalibrationResult wrong = calibrate(raw, o);
  CHECK(*wrong.chi2_p < 1e-12);
  CHECK(!calibrate(raw, CalibrationOptions{}).chi2_p);
}
