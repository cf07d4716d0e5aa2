// SPDX-License-Identifier: MIT
// Reported uncertainties against theory (exact for isotropic directions) and against Monte-Carlo scatter.
#include <cmath>

#include <catch2/catch.hpp>

#include "calib/calibrate.hpp"
#include "synthetic.hpp"

using namespace hh::calib;
using namespace hh::calib::test;

TEST_CASE("predicted sigmas equal the closed form for isotropic directions", "[calib][uncertainty]") {
  // Known magnitude, axis-aligned model, N Fibonacci directions: information N/3 per offset, and for the
  // scales H²N·(2/15·I + 1/15·11ᵀ), whose inverse has diagonal 6/(H²N).
  Truth t;
  t.sigma = 0.0;
  const int n = 4000;
  const Samples raw = make_raw(fibonacci_directions(n), t, 1);
  CalibrationOptions o;
  o.model = Model::diagonal;
  o.field_magnitude_uT = t.H;
  o.noise_sigma_uT = 0.05;
  const CalibrationResult r = calibrate(raw, o);
  for (int i = 0; i < 3; ++i) {
    CHECK(r.predicted_sigma_offset_nT[i] == Approx(1e3 * offset_sigma_theory(0.05, n)).epsilon(2e-3));
    CHECK(r.predicted_sigma_scale_ppm[i] == Approx(1e6 * scale_sigma_theory(0.05, t.H, n)).epsilon(2e-3));
  }
}

namespace {
struct Scatter {
  Eigen::Vector3d sd_bc, mean_sigma_bc, mean_predicted_bc;
  double sd_k11 = 0, mean_sigma_k11 = 0;
};

Scatter monte_carlo(const Samples& directions, const Truth& t, const CalibrationOptions& o, int runs) {
  std::vector<CalibrationResult> results;
  for (int k = 0; k < runs; ++k) results.push_back(calibrate(make_raw(directions, t, 1000 + k), o));
  Scatter s;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), var = Eigen::Vector3d::Zero();
  double mean_k = 0, var_k = 0;
  s.mean_sigma_bc.setZero();
  s.mean_predicted_bc.setZero();
  for (const auto& r : results) {
    mean += r.bc / runs;
    mean_k += r.Kc(0, 0) / runs;
    s.mean_sigma_bc += r.sigma_bc / runs;
    s.mean_predicted_bc += r.predicted_sigma_offset_nT * 1e-3 / runs;
    s.mean_sigma_k11 += r.sigma_Kc(0, 0) / runs;
  }
  for (const auto& r : results) {
    var += (r.bc - mean).cwiseAbs2() / (runs - 1);
    var_k += (r.Kc(0, 0) - mean_k) * (r.Kc(0, 0) - mean_k) / (runs - 1);
  }
  s.sd_bc = var.cwiseSqrt();
  s.sd_k11 = std::sqrt(var_k);
  return s;
}
}  // namespace

// With 300 runs the sample standard deviation itself scatters by 1/√(2·299) ≈ 4 %: 15 % is > 3 of those.
TEST_CASE("reported sigmas match the Monte-Carlo scatter: full model, missing cap", "[calib][uncertainty]") {
  const Truth t = cross_coupled_truth();
  const Samples d = directions_missing_cap(400, 50.0, 5);
  CalibrationOptions o;
  o.noise_sigma_uT = t.sigma;
  const Scatter s = monte_carlo(d, t, o, 300);
  for (int i = 0; i < 3; ++i) {
    INFO("axis " << i);
    CHECK(s.mean_sigma_bc[i] == Approx(s.sd_bc[i]).epsilon(0.15));
  }
  CHECK(s.mean_sigma_k11 == Approx(s.sd_k11).epsilon(0.15));
}

TEST_CASE("reported sigmas match the Monte-Carlo scatter: known magnitude, Hu et al. 2019 diagonal",
          "[calib][uncertainty]") {
  const Truth t = hu2019_slide_truth();
  const Samples d = uniform_directions(400, 6);
  CalibrationOptions o;
  o.model = Model::diagonal;
  o.field_magnitude_uT = t.H;
  const Scatter s = monte_carlo(d, t, o, 300);
  for (int i = 0; i < 3; ++i) CHECK(s.mean_sigma_bc[i] == Approx(s.sd_bc[i]).epsilon(0.15));
  CHECK(s.mean_sigma_k11 == Approx(s.sd_k11).epsilon(0.15));
}

TEST_CASE("reported sigmas match the Monte-Carlo scatter when Kc is far from a rotation (heteroscedastic residuals)",
          "[calib][uncertainty]") {
  const Truth t = hu2019_slide_truth();  // gains 1.1, 1.5, 0.8: residual noise depends on direction
  const Samples d = uniform_directions(400, 7);
  for (Model m : {Model::full, Model::diagonal}) {
    CalibrationOptions o;
    o.model = m;
    const Scatter s = monte_carlo(d, t, o, 300);
    for (int i = 0; i < 3; ++i) {
      INFO("model " << to_string(m) << ", axis " << i);
      CHECK(s.mean_sigma_bc[i] == Approx(s.sd_bc[i]).epsilon(0.15));
    }
    CHECK(s.mean_sigma_k11 == Approx(s.sd_k11).epsilon(0.15));
  }
}
