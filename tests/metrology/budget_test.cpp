// SPDX-License-Identifier: MIT
#include "metrology/budget.hpp"

#include <random>

#include <catch2/catch.hpp>

#include "calib/calibrate.hpp"
#include "synthetic_campaign.hpp"

using namespace hh::metrology;
using hh::metrology::test::make_campaign;
using hh::metrology::test::vector_fit_function;

namespace {

CageUncertainty no_uncertainty() { return {}; }

}  // namespace

TEST_CASE("budget lines are the named sources in order, then the total") {
  std::mt19937_64 rng(3);
  const auto c = make_campaign(rng, no_uncertainty());
  const Budget b = propagate_budget(vector_fit_function(), c.points, no_uncertainty());
  REQUIRE(b.lines.size() == 8);
  const char* names[] = {"noise", "cage_coil_matrix", "cage_ambient", "supply_current",
                         "drift", "reference",        "temperature",  "total"};
  for (std::size_t k = 0; k < 8; ++k) CHECK(b.lines[k].source == names[k]);
  CHECK(b.line("total").covariance.isApprox(b.total_covariance));
  CHECK_THROWS_AS(b.line("humidity"), std::out_of_range);
  // Without stated cage uncertainty only noise contributes.
  CHECK(b.line("cage_ambient").covariance.isZero());
  CHECK(b.total_covariance.isApprox(b.line("noise").covariance));
}

TEST_CASE("noise: the linearised covariance matches the scatter of repeated fits under fresh noise") {
  std::mt19937_64 rng(5);
  const auto c = make_campaign(rng, no_uncertainty());
  const Budget b = propagate_budget(vector_fit_function(), c.points, no_uncertainty());
  // 300 refits with fresh noise of the stated 10 nT on every raw value: each parameter's scatter within the
  // sampling error of 300 draws (about 4 %).
  const auto fit = vector_fit_function();
  const Samples B = commanded_fields(c.points);
  std::normal_distribution<double> z;
  Eigen::Matrix<double, 12, Eigen::Dynamic> d(12, 300);
  for (int k = 0; k < 300; ++k) {
    Samples raw = c.points.raw_uT;
    for (Eigen::Index i = 0; i < raw.size(); ++i) raw(i) += 0.01 * z(rng);
    d.col(k) = pack(fit(raw, B, Eigen::VectorXd()));
  }
  const Vector12d mean = d.rowwise().mean();
  const Eigen::Matrix<double, 12, Eigen::Dynamic> centred = d.colwise() - mean;
  const Vector12d var = (centred * centred.transpose() / 299.0).diagonal();
  for (int k = 0; k < 12; ++k) CHECK(std::sqrt(var[k]) == Approx(std::sqrt(b.total_covariance(k, k))).epsilon(0.15));
}

TEST_CASE("cage_ambient: a common error of the ambient moves bc one-for-one and leaves Kc") {
  std::mt19937_64 rng(7);
  const auto c = make_campaign(rng, no_uncertainty());
  CageUncertainty u;
  u.ambient_sigma_uT = {0.2, 0.3, 0.5};
  const Budget b = propagate_budget(vector_fit_function(), c.points, u);
  const Matrix12d& cov = b.line("cage_ambient").covariance;
  for (int a = 0; a < 3; ++a)
    CHECK(std::sqrt(cov(bc_index(a), bc_index(a))) == Approx(u.ambient_sigma_uT[a]).epsilon(1e-5));
  CHECK(cov.topLeftCorner<9, 9>().norm() < 1e-12);
  CHECK(b.line("cage_ambient").figures.offset_nT[2] == Approx(500).epsilon(1e-5));
}

TEST_CASE("cage_coil_matrix: a relative coil error of 1e-3 puts about 1e-3 on Kc") {
  std::mt19937_64 rng(9);
  const auto c = make_campaign(rng, no_uncertainty());
  CageUncertainty u;
  u.coil_matrix_covariance = coil_covariance_relative(c.points.coil_uT_per_A, 1e-3);
  const Budget b = propagate_budget(vector_fit_function(), c.points, u);
  const SourceFigures& f = b.line("cage_coil_matrix").figures;
  for (int a = 0; a < 3; ++a) {
    CHECK(f.scale_ppm[a] > 700);
    CHECK(f.scale_ppm[a] < 1300);
  }
  CHECK(f.angle_arcsec > 100);  // the off-diagonal errors turn the frame
  // The total is the root-sum-square of the independent sources.
  const double rss = std::sqrt(std::pow(b.line("noise").figures.scale_ppm[0], 2) + std::pow(f.scale_ppm[0], 2));
  CHECK(b.line("total").figures.scale_ppm[0] == Approx(rss).epsilon(1e-9));
}

TEST_CASE("linearised and Monte Carlo propagation agree source by source") {
  std::mt19937_64 rng(11);
  const auto c = make_campaign(rng, no_uncertainty(), {.directions = 40});
  CageUncertainty u;
  u.coil_matrix_covariance = coil_covariance_relative(c.points.coil_uT_per_A, 5e-4);
  u.ambient_sigma_uT = {0.1, 0.1, 0.2};
  u.current_gain_sigma = {2e-4, 2e-4, 2e-4};
  u.current_offset_sigma_A = {5e-4, 5e-4, 5e-4};
  u.current_resolution_sigma_A = Eigen::Vector3d::Constant(1e-3 / std::sqrt(12.0));
  u.drift_sigma_uT = {0.01, 0.01, 0.01};
  u.coil_temperature_scale_sigma = 4e-5;
  CampaignPoints p = c.points;
  p.reference_magnitude_uT = commanded_fields(p).colwise().norm().transpose();
  u.reference_sigma_uT = 0.01;
  u.reference_scale_sigma = 1e-5;
  // A fit that uses the magnitudes (so that the reference matters): the vector fit, then scaled so that the
  // mean calibrated magnitude equals the mean given magnitude.
  const FitFunction fit = [](const Samples& raw, const Samples& B, const Eigen::VectorXd& m) {
    FitParams q = vector_fit_function()(raw, B, m);
    const double scale = m.mean() / ((q.Kc * raw).colwise() + q.bc).colwise().norm().mean();
    return FitParams{scale * q.Kc, scale * q.bc};
  };
  const Budget lin = propagate_budget(fit, p, u);
  PropagationOptions mc;
  mc.method = Propagation::monte_carlo;
  mc.draws = 600;
  mc.random_seed = 42;
  const Budget sim = propagate_budget(fit, p, u, mc);
  CHECK(sim.method == Propagation::monte_carlo);
  for (int s = 0; s < kSourceCount; ++s) {
    INFO(kSources[s]);
    const Matrix12d& a = lin.lines[static_cast<std::size_t>(s)].covariance;
    const Matrix12d& m = sim.lines[static_cast<std::size_t>(s)].covariance;
    REQUIRE(a.trace() > 0);
    // Compare the σ of the largest parameters (600 draws: the σ's sampling error is ≈ 3 %).
    for (int k = 0; k < 12; ++k)
      if (a(k, k) > 1e-3 * a.diagonal().maxCoeff()) {
        INFO("parameter " << k);
        CHECK(std::sqrt(m(k, k)) == Approx(std::sqrt(a(k, k))).epsilon(0.15));
      }
  }
  // Reproducible with the same random seed.
  const Budget again = propagate_budget(fit, p, u, mc);
  CHECK(again.total_covariance == sim.total_covariance);
}

TEST_CASE("restrict_budget keeps the named sources only") {
  std::mt19937_64 rng(13);
  const auto c = make_campaign(rng, no_uncertainty());
  CageUncertainty u;
  u.ambient_sigma_uT = {0.2, 0.2, 0.2};
  const Budget b = propagate_budget(vector_fit_function(), c.points, u);
  const Budget noise_only = restrict_budget(b, {"noise"});
  CHECK(noise_only.line("cage_ambient").covariance.isZero());
  CHECK(noise_only.total_covariance.isApprox(b.line("noise").covariance));
  CHECK(noise_only.lines.size() == 8);
}

TEST_CASE("bad budget inputs are refused with the value named") {
  std::mt19937_64 rng(15);
  const auto c = make_campaign(rng, no_uncertainty(), {.directions = 12});
  CageUncertainty u;
  u.ambient_sigma_uT = {-0.1, 0, 0};
  CHECK_THROWS_WITH(propagate_budget(vector_fit_function(), c.points, u),
                    Catch::Contains("ambient_sigma_uT") && Catch::Contains("-0.1"));
  CageUncertainty d;
  d.drift_sigma_uT = {0.01, 0.01, 0.01};
  CampaignPoints p = c.points;
  p.drift_interval.clear();
  CHECK_THROWS_WITH(propagate_budget(vector_fit_function(), p, d), Catch::Contains("drift_interval"));
  p = c.points;
  p.raw_sigma_uT.resize(3, 3);
  CHECK_THROWS_WITH(propagate_budget(vector_fit_function(), p, {}), Catch::Contains("raw_sigma_uT"));
  p = c.points;
  p.reference_magnitude_uT = Eigen::VectorXd::Ones(2);
  CHECK_THROWS_WITH(propagate_budget(vector_fit_function(), p, {}), Catch::Contains("reference_magnitude_uT"));
  CageUncertainty neg;
  neg.coil_matrix_covariance(0, 0) = -1;
  CHECK_THROWS_WITH(propagate_budget(vector_fit_function(), c.points, neg), Catch::Contains("semi-definite"));
  CHECK_THROWS_AS(coil_covariance_relative(c.points.coil_uT_per_A, -1), std::invalid_argument);
  CHECK(coil_covariance_per_element(Eigen::Matrix3d::Constant(0.1))(4, 4) == Approx(0.01));
}

TEST_CASE("a scalar fit against a reference does not inherit the cage's coil error, against |B_cmd| it does") {
  std::mt19937_64 rng(17);
  const auto c = make_campaign(rng, no_uncertainty(), {.directions = 30});
  const FitFunction scalar = [](const Samples& raw, const Samples&, const Eigen::VectorXd& m) {
    hh::calib::CalibrationOptions o;
    o.model = hh::calib::Model::full;
    o.compute_coverage = false;
    const hh::calib::CalibrationResult r = hh::calib::calibrate(raw, m, o);
    return FitParams{r.Kc, r.bc};
  };
  CageUncertainty u;
  u.coil_matrix_covariance = coil_covariance_relative(c.points.coil_uT_per_A, 1e-3);
  u.reference_sigma_uT = 0.005;
  const Budget cage = propagate_budget(scalar, c.points, u);
  CampaignPoints with_reference = c.points;
  with_reference.reference_magnitude_uT = commanded_magnitudes(c.points);
  const Budget traced = propagate_budget(scalar, with_reference, u);
  // Through |B_cmd| a 1e-3 coil error is a scale error of the order of 1e-3.
  CHECK(cage.line("cage_coil_matrix").figures.scale_ppm.minCoeff() > 300);
  CHECK(cage.line("reference").covariance.isZero());
  // Against the reference the commanded directions are unused: the coil line vanishes, the reference's
  // own σ takes its place.
  CHECK(traced.line("cage_coil_matrix").figures.scale_ppm.maxCoeff() < 1e-3);
  CHECK(traced.line("reference").figures.scale_ppm.minCoeff() > 1);
}

TEST_CASE("temperature: a sensitivity coefficient acting on a board that warms during the campaign") {
  std::mt19937_64 rng(17);
  const auto c = make_campaign(rng, no_uncertainty(), {.directions = 40});
  CampaignPoints p = c.points;
  const Eigen::Index n = p.raw_uT.cols();
  // The board warms linearly by 3 °C over the campaign, centred.
  Eigen::VectorXd dT(n);
  for (Eigen::Index i = 0; i < n; ++i) dT(i) = 3.0 * (double(i) / double(n - 1) - 0.5);
  p.temperature_change_C = dT;
  p.zero_field_raw_uT = p.raw_uT.rowwise().mean();
  CageUncertainty u;
  u.sensor_scale_tempco_sigma_per_C = {3e-4, 0, 0};
  const Budget lin = propagate_budget(vector_fit_function(), p, u);
  const Matrix12d& cov = lin.line("temperature").covariance;
  REQUIRE(cov.trace() > 0);
  // An exact first-order check: a coefficient ε on axis x moves the fit by D_raw·δr, δr_x,i = ε·ΔT_i·(r − r0).
  const auto fit = vector_fit_function();
  const Samples B = commanded_fields(p);
  Samples shifted = p.raw_uT;
  const double eps = 3e-4;
  for (Eigen::Index i = 0; i < n; ++i) shifted(0, i) += eps * dT(i) * (p.raw_uT(0, i) - p.zero_field_raw_uT[0]);
  const Vector12d moved = pack(fit(shifted, B, Eigen::VectorXd())) - pack(fit(p.raw_uT, B, Eigen::VectorXd()));
  // One coefficient: the line is that one direction, σ = |δθ| per parameter.
  for (int k = 0; k < 12; ++k)
    if (std::abs(moved[k]) > 1e-3 * moved.cwiseAbs().maxCoeff())
      CHECK(std::sqrt(cov(k, k)) == Approx(std::abs(moved[k])).epsilon(0.02));
  // The Monte Carlo agrees.
  PropagationOptions mc;
  mc.method = Propagation::monte_carlo;
  mc.draws = 600;
  const Budget sim = propagate_budget(fit, p, u, mc);
  const Matrix12d& m = sim.line("temperature").covariance;
  for (int k = 0; k < 12; ++k)
    if (cov(k, k) > 1e-3 * cov.diagonal().maxCoeff())
      CHECK(std::sqrt(m(k, k)) == Approx(std::sqrt(cov(k, k))).epsilon(0.15));
  // A board that does not change contributes nothing; a stated coefficient without the changes is refused.
  p.temperature_change_C = Eigen::VectorXd::Zero(n);
  CHECK(propagate_budget(fit, p, u).line("temperature").covariance.isZero());
  p.temperature_change_C.reset();
  CHECK_THROWS_WITH(propagate_budget(fit, p, u), Catch::Contains("temperature change"));
}
