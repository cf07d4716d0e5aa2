// SPDX-License-Identifier: MIT
// The joint fit of cage and sensors against a scalar reference, on data of its own model (calib/joint_fit.hpp).
#include "calib/joint_fit.hpp"

#include <cmath>
#include <cstdlib>
#include <numbers>
#include <string>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <catch2/catch.hpp>

#include "calib/errors.hpp"
#include "joint_synthetic.hpp"

using namespace hh::calib;
using namespace hh::calib::test;

namespace {

JointTruth noiseless(JointTruth t) {
  t.reference_sigma_uT = 1e-9;
  for (auto& s : t.sensors) s.noise_uT = 1e-9;
  return t;
}

}  // namespace

TEST_CASE("joint fit: exact recovery of cage, offsets, sensors, nonlinearity and temperature on noise-free data",
          "[joint]") {
  JointTruth t = noiseless(default_joint_truth(1, 2));
  t.sensors[0].k2 = Eigen::Vector3d(-1.25e-5, 1.25e-5, -1.25e-5);
  t.sensors[0].k3 = Eigen::Vector3d(-6e-8, 6e-8, 6e-8);
  t.sensors[1].temperature = true;
  t.sensors[1].alpha = Eigen::Vector3d(-1e-4, 2.4e-4, -9e-5);
  t.sensors[1].beta_uT = Eigen::Vector3d(0.02, -0.01, 0.015);
  const JointCampaign c = make_joint_campaign(t, JointDesign{}, 5);
  JointOptions o = joint_options_for(t);
  o.drift_degree = 2;
  o.quadratic = o.cubic = o.temperature = TermChoice::fitted;
  const JointResult r = fit_joint(c.setpoints, c.sensors, o);

  const CoilShape truth = coil_shape(t.C), fitted = r.cage.shape;
  CHECK((fitted.coil_constant_uT_per_A - truth.coil_constant_uT_per_A).cwiseAbs().maxCoeff() < 1e-7);
  CHECK((fitted.orthogonality_arcsec - truth.orthogonality_arcsec).cwiseAbs().maxCoeff() < 1e-4);
  for (int a = 0; a < 3; ++a)
    for (int s = 0; s < 2; ++s) {
      REQUIRE(r.cage.offset_fitted[std::size_t(a)][std::size_t(s)]);
      CHECK(std::abs(r.cage.offset_A[std::size_t(a)][std::size_t(s)] - t.offsets_A[std::size_t(a)][std::size_t(s)]) <
            1e-9);
    }
  REQUIRE(r.sensors.size() == 2);
  for (std::size_t s = 0; s < 2; ++s) {
    const auto& fs = r.sensors[s];
    CHECK((intrinsic_vector(fs.intrinsics) - true_intrinsics(t.sensors[s])).cwiseAbs().maxCoeff() < 1e-4);
    // K·C is what the data see, whatever the orientation: the same as the truth's.
    CHECK((fs.K * r.cage.coil_matrix_uT_per_A - t.sensors[s].K * t.C).cwiseAbs().maxCoeff() < 1e-8);
  }
  CHECK((r.sensors[0].quadratic_per_uT - t.sensors[0].k2).cwiseAbs().maxCoeff() < 1e-11);
  CHECK((r.sensors[0].cubic_per_uT2 - t.sensors[0].k3).cwiseAbs().maxCoeff() < 1e-13);
  CHECK((r.sensors[1].sensitivity_tempco_per_C - t.sensors[1].alpha).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((r.sensors[1].offset_tempco_uT_per_C - t.sensors[1].beta_uT).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(r.sensors[1].parameters_at_C == Approx(25));
  CHECK_FALSE(r.sensors[0].parameters_at_C);
  // The ambient at any time, in the configured orientation: the truth's seen through the same rotation.
  const Eigen::Matrix3d Q = r.cage.coil_matrix_uT_per_A * t.C.inverse();
  for (double ts : {10.0, 300.0, 600.0}) {
    const Eigen::Vector3d A = t.A0_uT + t.drift_uT_per_s * ts + t.drift_uT_per_s2 * ts * ts;
    CHECK((r.cage.ambient_at(ts) - Q * A).norm() < 1e-7);
  }
  CHECK(r.parameters == 6 + 9 + 6 + (12 + 6) + (12 + 6 + 6));  // C, ambient, offsets, each sensor
}

namespace {

struct ZStats {
  Eigen::VectorXd sum, sum2;
  int n = 0;
  void add(const Eigen::VectorXd& z) {
    if (n == 0) sum = sum2 = Eigen::VectorXd::Zero(z.size());
    sum += z;
    sum2 += z.cwiseProduct(z);
    ++n;
  }
  [[nodiscard]] Eigen::VectorXd rms() const { return (sum2 / n).cwiseSqrt(); }
  [[nodiscard]] Eigen::VectorXd mean_in_se() const { return (sum / n) * std::sqrt(double(n)); }
};

// z of every intrinsic parameter of every sensor, then of the coil shape, against the truth.
Eigen::VectorXd z_of(const JointResult& r, const JointTruth& t) {
  Eigen::VectorXd z(9 * r.sensors.size() + 6);
  for (std::size_t s = 0; s < r.sensors.size(); ++s) {
    const auto& fs = r.sensors[s];
    const Eigen::Matrix<double, 9, 1> e = intrinsic_vector(fs.intrinsics) - true_intrinsics(t.sensors[s]);
    z.segment<9>(Eigen::Index(9 * s)) = e.cwiseQuotient(fs.intrinsic.total.diagonal().cwiseSqrt());
  }
  const CoilShape truth = coil_shape(t.C);
  Eigen::Matrix<double, 6, 1> e;
  e << r.cage.shape.coil_constant_uT_per_A - truth.coil_constant_uT_per_A,
      r.cage.shape.orthogonality_arcsec - truth.orthogonality_arcsec;
  z.tail<6>() = e.cwiseQuotient(r.cage.shape_covariance.total.diagonal().cwiseSqrt());
  return z;
}

}  // namespace

namespace {

// A smaller campaign for the many-draw tests (about 200 set points).
JointDesign small_design() {
  JointDesign d;
  d.sphere = 120;
  d.random_fields = 40;
  return d;
}

JointOptions fixed_options(const JointTruth& t) {
  JointOptions o = joint_options_for(t);
  o.drift_degree = 2;
  o.quadratic = o.cubic = o.temperature = TermChoice::omitted;
  return o;
}

void check_honest(const ZStats& z, double lo, double hi, double se_limit) {
  for (Eigen::Index k = 0; k < z.rms().size(); ++k) {
    INFO("parameter " << k << ": RMS z " << z.rms()(k) << ", mean z / se " << z.mean_in_se()(k));
    CHECK(z.rms()(k) > lo);
    CHECK(z.rms()(k) < hi);
    CHECK(std::abs(z.mean_in_se()(k)) < se_limit);
  }
}

}  // namespace

TEST_CASE("joint fit: the reported covariance is the spread over 1000 draws", "[joint]") {
  const JointTruth t = default_joint_truth(2, 1);
  const JointOptions o = fixed_options(t);
  ZStats zs;
  for (int k = 0; k < 1000; ++k) {
    const JointCampaign c = make_joint_campaign(t, small_design(), 1000 + std::uint64_t(k));
    zs.add(z_of(fit_joint(c.setpoints, c.sensors, o), t));
  }
  // 1000 draws: the RMS of z has a standard error of about 0.022.
  check_honest(zs, 0.92, 1.08, 3.0);
}

TEST_CASE("joint fit: a rotated configuration leaves every invariant unchanged and rotates the cage-frame results",
          "[joint]") {
  const JointTruth t = default_joint_truth(3, 2);
  const JointCampaign c = make_joint_campaign(t, JointDesign{}, 9);
  JointOptions o = joint_options_for(t);
  const JointResult a = fit_joint(c.setpoints, c.sensors, o);
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  o.configured_coil_matrix_uT_per_A = Q * t.configured_C;
  o.configured_ambient_uT = Q * t.configured_A_uT;
  const JointResult b = fit_joint(c.setpoints, c.sensors, o);
  CHECK((a.cage.shape.coil_constant_uT_per_A - b.cage.shape.coil_constant_uT_per_A).norm() < 1e-9);
  CHECK((a.cage.shape.orthogonality_arcsec - b.cage.shape.orthogonality_arcsec).norm() < 1e-5);
  CHECK((a.cage.shape_covariance.total - b.cage.shape_covariance.total).norm() <
        1e-6 * a.cage.shape_covariance.total.norm());
  CHECK((b.cage.coil_matrix_uT_per_A - Q * a.cage.coil_matrix_uT_per_A).norm() < 1e-8);
  for (std::size_t s = 0; s < 2; ++s) {
    CHECK((intrinsic_vector(a.sensors[s].intrinsics) - intrinsic_vector(b.sensors[s].intrinsics)).norm() < 1e-5);
    CHECK((a.sensors[s].intrinsic.total - b.sensors[s].intrinsic.total).norm() <
          1e-6 * a.sensors[s].intrinsic.total.norm());
    // The two fits stop at their own iterates; 1e-8 is far below any σ and above the solver's stopping point,
    // which moves by ~1e-10 between instrumented (ASan) and plain builds.
    CHECK((b.sensors[s].K - a.sensors[s].K * Q.transpose()).norm() < 1e-8);
    CHECK((b.sensors[s].b_uT - a.sensors[s].b_uT).norm() < 1e-8);
  }
}

TEST_CASE("joint fit: the orientation's σ enters the cage-frame calibration and no invariant", "[joint]") {
  const JointTruth t = default_joint_truth(4, 1);
  const JointCampaign c = make_joint_campaign(t, JointDesign{}, 11);
  JointOptions o = joint_options_for(t);
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) {
      const double s = 0.003 * t.configured_C.col(k).norm();
      o.coil_matrix_covariance(3 * r + k, 3 * r + k) = s * s;
    }
  const JointResult r = fit_joint(c.setpoints, c.sensors, o);
  const auto orientation = static_cast<std::size_t>(kJointLineCount - 1);
  REQUIRE(std::string(kJointLines[orientation]) == "cage_coil_matrix");
  CHECK(r.sensors[0].intrinsic.lines[orientation].isZero());
  CHECK(r.cage.shape_covariance.lines[orientation].isZero());
  // 0.3 % per element is about 0.17° of rotation per axis (its antisymmetric part): 0.3 % of |B| on a reading.
  CHECK(r.cage.orientation_sigma_arcsec > 300);
  CHECK(r.cage.orientation_sigma_arcsec < 2000);
  CHECK(r.sensors[0].calibration.lines[orientation].diagonal().head<9>().maxCoeff() >
        r.sensors[0].calibration.lines[0].diagonal().head<9>().maxCoeff());
  // The lines add up to the total.
  Eigen::Matrix<double, 12, 12> sum = Eigen::Matrix<double, 12, 12>::Zero();
  for (const auto& l : r.sensors[0].calibration.lines) sum += l;
  CHECK((sum - r.sensors[0].calibration.total).norm() < 1e-12 * r.sensors[0].calibration.total.norm());
}

TEST_CASE("joint fit: designs that cannot determine the model are refused, naming what is missing", "[joint]") {
  const JointTruth t = default_joint_truth(5, 1);
  const JointOptions o = joint_options_for(t);
  SECTION("no reference") {
    JointCampaign c = make_joint_campaign(t, JointDesign{}, 1);
    for (auto& sp : c.setpoints) sp.reference_uT.reset();
    CHECK_THROWS_WITH(fit_joint(c.setpoints, c.sensors, o), Catch::Contains("no scalar-reference readings"));
  }
  SECTION("the z coil never driven") {
    JointDesign d;
    d.z_axis_idle = true;
    JointCampaign c = make_joint_campaign(t, d, 1);
    CHECK_THROWS_WITH(fit_joint(c.setpoints, c.sensors, o), Catch::Contains("do not span three dimensions"));
    c.sensors.clear();  // the cage alone: the rank check names the coil matrix's undetermined column
    CHECK_THROWS_WITH(fit_joint(c.setpoints, c.sensors, o), Catch::Contains("C(x, z)"));
  }
  SECTION("a sensor read at one field only") {
    JointCampaign c = make_joint_campaign(t, JointDesign{}, 1);
    for (std::size_t k = 40; k < c.setpoints.size(); ++k) c.sensors[0].dwells[k].reset();
    for (std::size_t k = 0; k < 40; ++k)
      if (c.sensors[0].dwells[k]) c.sensors[0].dwells[k]->mean_uT = Eigen::Vector3d(10, 20, 30);
    CHECK_THROWS_AS(fit_joint(c.setpoints, c.sensors, o), CalibrationRefused);
  }
  SECTION("a sensor with sizes that disagree") {
    JointCampaign c = make_joint_campaign(t, JointDesign{}, 1);
    c.sensors[0].dwells.pop_back();
    CHECK_THROWS_WITH(fit_joint(c.setpoints, c.sensors, o), Catch::Contains("dwells for"));
  }
}

TEST_CASE(
    "joint fit: the nested-model tests keep the nonlinearity and temperature terms the data carry, and only them, "
    "over 20 seeds",
    "[joint]") {
  int cubic_kept = 0, cubic_false = 0, quadratic_false = 0, tempco_kept = 0, tempco_false = 0;
  constexpr int kSeeds = 20;
  for (int k = 0; k < kSeeds; ++k) {
    JointTruth with = default_joint_truth(100 + std::uint64_t(k), 2);
    with.sensors[0].k2 = Eigen::Vector3d(-1.25e-5, 1.25e-5, -1.25e-5);
    with.sensors[0].k3 = Eigen::Vector3d(-6e-8, 6e-8, 6e-8);
    with.sensors[1].temperature = true;
    with.sensors[1].alpha = Eigen::Vector3d(-3e-4, 3e-4, 2e-4);
    with.sensors[1].beta_uT = Eigen::Vector3d(0.02, -0.02, 0.01);
    JointTruth without = with;
    without.sensors[0].k2.setZero();
    without.sensors[0].k3.setZero();
    without.sensors[1].alpha.setZero();
    without.sensors[1].beta_uT.setZero();
    const JointResult a =
        fit_joint(make_joint_campaign(with, JointDesign{}, 50 + std::uint64_t(k)).setpoints,
                  make_joint_campaign(with, JointDesign{}, 50 + std::uint64_t(k)).sensors, joint_options_for(with));
    const JointCampaign cw = make_joint_campaign(without, JointDesign{}, 50 + std::uint64_t(k));
    const JointResult b = fit_joint(cw.setpoints, cw.sensors, joint_options_for(without));
    cubic_kept += a.sensors[0].cubic_fitted;
    tempco_kept += a.sensors[1].temperature_fitted;
    cubic_false += b.sensors[0].cubic_fitted;
    quadratic_false += b.sensors[0].quadratic_fitted;
    tempco_false += b.sensors[1].temperature_fitted;
    CHECK(a.sensors[1].parameters_at_C == Approx(25));
    CHECK(b.sensors[1].parameters_at_C.has_value());
  }
  CHECK(cubic_kept >= kSeeds - 1);
  CHECK(tempco_kept >= kSeeds - 1);
  // At α = 0.01 per test, a false keep is rare; three in twenty would be a broken test.
  CHECK(cubic_false <= 2);
  CHECK(quadratic_false <= 2);
  CHECK(tempco_false <= 2);
}

TEST_CASE("joint fit: a cubic the data carry is kept and its σ honest; forced out, it biases the scales unseen",
          "[joint]") {
  JointTruth t = default_joint_truth(6, 1);
  t.sensors[0].k3 = Eigen::Vector3d(-6e-8, 6e-8, 6e-8);
  JointOptions automatic = joint_options_for(t), omitted = automatic;
  omitted.cubic = TermChoice::omitted;
  ZStats za, zo;
  int kept = 0;
  for (int k = 0; k < 100; ++k) {
    const JointCampaign c = make_joint_campaign(t, JointDesign{}, 300 + std::uint64_t(k));
    const JointResult a = fit_joint(c.setpoints, c.sensors, automatic);
    kept += a.sensors[0].cubic_fitted;
    za.add(z_of(a, t));
    zo.add(z_of(fit_joint(c.setpoints, c.sensors, omitted), t));
  }
  CHECK(kept >= 95);
  check_honest(za, 0.8, 1.25, 3.0);
  // A cubic acts on a sphere of radius R as a scale error of about 3R²k3/5 (58 ppm at 40 µT): far beyond σ.
  CHECK(std::abs(zo.mean_in_se()(0)) > 20);
}

TEST_CASE("joint fit: the variance components are recovered: white per sample and a constant per dwell", "[joint]") {
  JointTruth t = default_joint_truth(7, 1);
  t.sensors[0].noise_uT = 0.015;
  t.sensors[0].per_dwell_uT = 0.010;
  double white = 0, dwell = 0, drift = 0;
  int dominant = 0;
  constexpr int kSeeds = 20;
  for (int k = 0; k < kSeeds; ++k) {
    const JointCampaign c = make_joint_campaign(t, JointDesign{}, 700 + std::uint64_t(k));
    const JointResult r = fit_joint(c.setpoints, c.sensors, joint_options_for(t));
    for (const auto& n : r.sensors[0].noise) {
      white += n.white_per_sample_uT / (3 * kSeeds);
      dwell += n.per_dwell_uT * n.per_dwell_uT / (3 * kSeeds);
      drift += n.drift_uT * n.drift_uT / (3 * kSeeds);
      dominant += n.dominant() == "per_dwell";
    }
  }
  CHECK(white == Approx(0.015).epsilon(0.02));
  CHECK(std::sqrt(dwell + drift) == Approx(0.010).epsilon(0.08));
  CHECK(drift < 0.2 * dwell);
  CHECK(dominant >= 3 * kSeeds - 3);
}

TEST_CASE(
    "joint fit: per-dwell noise correlated over neighbouring set points is found and its σ stay honest, over 200 "
    "draws",
    "[joint]") {
  JointTruth t = default_joint_truth(8, 1);
  t.sensors[0].per_dwell_uT = 0.010;
  t.sensors[0].per_dwell_correlation = 0.8;
  ZStats zs;
  double rho = 0;
  int drift_dominant = 0;
  constexpr int kDraws = 200;
  for (int k = 0; k < kDraws; ++k) {
    const JointCampaign c = make_joint_campaign(t, JointDesign{}, 900 + std::uint64_t(k));
    // Data of the AR(1) model alone: the flicker line (which reads slow noise as 1/f noise going on below the
    // campaign) off, as the model of these data says.
    JointOptions o = fixed_options(t);
    o.flicker_horizon_s = 0;
    const JointResult r = fit_joint(c.setpoints, c.sensors, o);
    zs.add(z_of(r, t));
    for (const auto& n : r.sensors[0].noise) {
      rho += n.drift_correlation / (3 * kDraws);
      drift_dominant += n.dominant() == "drift";
    }
  }
  check_honest(zs, 0.8, 1.25, 3.0);
  CHECK(rho == Approx(0.8).margin(0.1));
  CHECK(drift_dominant >= 3 * kDraws * 9 / 10);
}

TEST_CASE("joint fit: a sensor's 1/f noise is measured and the flicker line keeps its offsets honest, over 200 draws",
          "[joint]") {
  // 1/f noise of level 16 nT² (an MMC5983MA's) on 4.7 nT of white noise per dwell mean: its part slower than the
  // campaign moves the offsets by several nT, which the white and AR(1) parts alone do not carry.
  JointTruth t = default_joint_truth(9, 1);
  t.sensors[0].flicker_uT2 = 1.6e-5;
  // A campaign of the validation scenario's length (about 20 minutes): the level is read over five octaves.
  JointDesign design;
  design.dt_s = 4;
  ZStats with, without;
  double level = 0;
  constexpr int kDraws = 200;
  for (int k = 0; k < kDraws; ++k) {
    const JointCampaign c = make_joint_campaign(t, design, 4000 + std::uint64_t(k));
    JointOptions o = fixed_options(t);
    const JointResult r = fit_joint(c.setpoints, c.sensors, o);
    with.add(z_of(r, t));
    for (const auto& n : r.sensors[0].noise) level += n.flicker_uT * n.flicker_uT / (3 * kDraws);
    o.flicker_horizon_s = 0;
    without.add(z_of(fit_joint(c.setpoints, c.sensors, o), t));
  }
  CHECK(level == Approx(1.6e-5).epsilon(0.25));
  for (Eigen::Index k = 0; k < with.rms().size(); ++k) {
    INFO("parameter " << k << ": RMS z " << with.rms()(k) << ", mean z / se " << with.mean_in_se()(k));
    CHECK(with.rms()(k) > 0.8);
    CHECK(std::abs(with.mean_in_se()(k)) < 3.0);
    // The offsets: 1.1–1.4, not yet 1.25 — the level is read from one campaign (its scatter from run to run
    // leaves the runs read low under-stated); docs/uncertainty-budget.md says so.
    CHECK(with.rms()(k) < (k >= 6 && k < 9 ? 1.5 : 1.25));
  }
  // Without the line the offsets' σ are a fraction of their errors.
  CHECK(without.rms().segment<3>(6).minCoeff() > 2.0);
}

TEST_CASE("joint fit: the predicted covariance of a design is the spread of its fits over 300 draws", "[joint]") {
  const JointTruth t = default_joint_truth(9, 1);
  const JointOptions o = fixed_options(t);
  JointCampaign design = make_joint_campaign(t, small_design(), 1);
  DesignSensor ds;
  ds.name = t.sensors[0].name;
  ds.K = t.sensors[0].K;
  ds.b_uT = t.sensors[0].b_uT;
  ds.noise_per_sample_uT = Eigen::Vector3d::Constant(t.sensors[0].noise_uT);
  ds.samples_per_dwell = t.sensors[0].samples;
  ds.quadratic = ds.cubic = false;
  const JointPrediction pr = predict_joint(design.setpoints, {ds}, o, 2);
  Eigen::Matrix<double, 9, 1> sum2 = Eigen::Matrix<double, 9, 1>::Zero();
  Eigen::Matrix<double, 3, 1> cc2 = Eigen::Matrix<double, 3, 1>::Zero();
  constexpr int kDraws = 300;
  for (int k = 0; k < kDraws; ++k) {
    const JointCampaign c = make_joint_campaign(t, small_design(), 2000 + std::uint64_t(k));
    const JointResult r = fit_joint(c.setpoints, c.sensors, o);
    const Eigen::Matrix<double, 9, 1> e = intrinsic_vector(r.sensors[0].intrinsics) - true_intrinsics(t.sensors[0]);
    sum2 += e.cwiseProduct(e) / kDraws;
    const Eigen::Vector3d ec = r.cage.shape.coil_constant_uT_per_A - coil_shape(t.C).coil_constant_uT_per_A;
    cc2 += ec.cwiseProduct(ec) / kDraws;
  }
  const Eigen::Matrix<double, 9, 1> predicted = intrinsic_vector(pr.sensor_sigma[0]);
  for (int k = 0; k < 9; ++k) CHECK(std::sqrt(sum2(k)) / predicted(k) == Approx(1).margin(0.12));
  for (int k = 0; k < 3; ++k)
    CHECK(std::sqrt(cc2(k)) / pr.shape_sigma.coil_constant_uT_per_A(k) == Approx(1).margin(0.12));
  // The cage alone (no sensors): predicted too, and a smaller design determines less.
  const JointPrediction cage_only = predict_joint(design.setpoints, {}, o, 2);
  CHECK(cage_only.sensor_sigma.empty());
  CHECK(cage_only.shape_sigma.coil_constant_uT_per_A.allFinite());
}

TEST_CASE("joint fit: the cage alone against the reference", "[joint]") {
  // |B| alone cannot separate the supplies' offsets from the ambient: a cage fitted alone has none to find.
  JointTruth t = default_joint_truth(10, 0);
  for (auto& a : t.offsets_A) a = {0.0, 0.0};
  ZStats zs;
  for (int k = 0; k < 200; ++k) {
    JointCampaign c = make_joint_campaign(t, small_design(), 4000 + std::uint64_t(k));
    const JointResult r = fit_joint(c.setpoints, c.sensors, fixed_options(t));
    zs.add(z_of(r, t));
  }
  check_honest(zs, 0.8, 1.25, 3.0);
}

TEST_CASE(
    "joint fit: an ambient wandering alike for every instrument is found and its line keeps the σ honest, over 60 "
    "draws",
    "[joint]") {
  // A random walk of the lab's field (2 nT per √s: about 30 nT over the campaign) seen by the reference and both
  // sensors alike; the model's common part is an AR(1) with a part independent per set point, not a random walk.
  JointTruth t = default_joint_truth(10, 2);
  t.ambient_walk_uT_per_sqrt_s = 0.002;
  ZStats with, without;
  double level = 0;
  int found = 0;
  constexpr int kDraws = 60;
  for (int k = 0; k < kDraws; ++k) {
    const JointCampaign c = make_joint_campaign(t, small_design(), 7000 + std::uint64_t(k));
    JointOptions o = fixed_options(t);
    o.flicker_horizon_s = 0;
    const JointResult r = fit_joint(c.setpoints, c.sensors, o);
    with.add(z_of(r, t));
    level += r.cage.common_drift_uT / kDraws;
    found += r.cage.common_drift_uT > 0;
    o.common_drift = false;
    without.add(z_of(fit_joint(c.setpoints, c.sensors, o), t));
  }
  CHECK(found >= kDraws * 9 / 10);
  INFO("common level " << level);
  for (Eigen::Index k = 0; k < with.rms().size(); ++k) {
    INFO("parameter " << k << ": RMS z " << with.rms()(k) << " (without the common part " << without.rms()(k)
                      << "), mean z / se " << with.mean_in_se()(k));
    CHECK(with.rms()(k) < 1.3);
    CHECK(std::abs(with.mean_in_se()(k)) < 3.0);
  }
  CHECK(with.rms().maxCoeff() < without.rms().maxCoeff());
}

TEST_CASE("joint fit: without a common ambient the fit finds none and is the channel-by-channel one", "[joint]") {
  const JointTruth t = default_joint_truth(11, 2);
  int found = 0;
  constexpr int kDraws = 20;
  for (int k = 0; k < kDraws; ++k) {
    const JointCampaign c = make_joint_campaign(t, small_design(), 7500 + std::uint64_t(k));
    JointOptions o = fixed_options(t);
    const JointResult r = fit_joint(c.setpoints, c.sensors, o);
    found += r.cage.common_drift_uT > 0 || r.cage.common_per_dwell_uT > 0;
    if (r.cage.common_drift_uT == 0 && r.cage.common_per_dwell_uT == 0) {
      o.common_drift = false;
      const JointResult off = fit_joint(c.setpoints, c.sensors, o);
      CHECK(off.cage.shape.coil_constant_uT_per_A.isApprox(r.cage.shape.coil_constant_uT_per_A, 1e-12));
      CHECK(off.sensors[0].intrinsic.total.isApprox(r.sensors[0].intrinsic.total, 1e-9));
    }
  }
  CHECK(found <= kDraws / 5);
}
