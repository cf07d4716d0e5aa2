// SPDX-License-Identifier: MIT
#include "calib/disturbance_fit.hpp"

#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "calib/errors.hpp"
#include "synthetic.hpp"

using namespace hh::calib;
using namespace hh::calib::test;

namespace {

// A campaign as scenarios/disturbance.toml runs it: a sphere with every channel off, then at each of 8 cage
// fields each channel stepped through ±max, ±max/2, back to zero after each level; `per_point` samples each.
struct Campaign {
  Samples B;
  Eigen::MatrixXd current_A;  // channels x N
};

Campaign campaign(int channels, double max_A, int per_point) {
  std::vector<Eigen::Vector3d> fields;
  std::vector<Eigen::VectorXd> currents;
  const Samples sphere = 50.0 * fibonacci_directions(40);
  const Eigen::VectorXd off = Eigen::VectorXd::Zero(channels);
  auto add = [&](const Eigen::Vector3d& B, const Eigen::VectorXd& i) {
    for (int k = 0; k < per_point; ++k) {
      fields.push_back(B);
      currents.push_back(i);
    }
  };
  for (Eigen::Index c = 0; c < sphere.cols(); ++c) add(sphere.col(c), off);
  const Samples cage = 50.0 * fibonacci_directions(8);
  const double levels[] = {max_A, -max_A, 0.5 * max_A, -0.5 * max_A};
  for (Eigen::Index c = 0; c < cage.cols(); ++c)
    for (int j = 0; j < channels; ++j)
      for (double level : levels) {
        Eigen::VectorXd i = off;
        i[j] = level;
        add(cage.col(c), i);
        add(cage.col(c), off);
      }
  Campaign out;
  out.B.resize(3, static_cast<Eigen::Index>(fields.size()));
  out.current_A.resize(channels, static_cast<Eigen::Index>(fields.size()));
  for (std::size_t k = 0; k < fields.size(); ++k) {
    out.B.col(static_cast<Eigen::Index>(k)) = fields[k];
    out.current_A.col(static_cast<Eigen::Index>(k)) = currents[k];
  }
  return out;
}

struct Coupling {
  Eigen::Matrix3d K = mounted_K();
  Eigen::Vector3d b{3.0, -2.0, 1.0};
  std::vector<Eigen::Vector3d> m{{40.0, -12.0, 7.0}, {-5.0, 25.0, 3.0}, {2.0, 1.5, -60.0}};  // µT/A
  std::vector<Eigen::Vector3d> r{{0.8, -0.3, 0.2}, {0.0, 0.4, 0.1}, {-0.2, 0.1, 1.1}};       // µT
};

DisturbanceInput input_of(const Campaign& c, std::optional<double> noise = std::nullopt) {
  DisturbanceInput in;
  for (Eigen::Index j = 0; j < c.current_A.rows(); ++j) in.names.push_back("mtq_" + std::to_string(j));
  in.current_A = c.current_A;
  in.noise_sigma_uT = noise;
  return in;
}

// raw = K·B + b + Σ m·i + Σ r·s (+ g(i) per channel, a deviation from linearity) + noise.
Samples raw_of(const Campaign& c, const Coupling& t, double sigma, std::uint64_t seed, double cubic_uT_at_max = 0.0) {
  const Eigen::MatrixXd s = remanence_state(c.current_A, Eigen::VectorXd::Constant(c.current_A.rows(), 1e-9));
  Samples raw = (t.K * c.B).colwise() + t.b;
  const double max_A = c.current_A.cwiseAbs().maxCoeff();
  for (Eigen::Index j = 0; j < c.current_A.rows(); ++j) {
    const auto k = static_cast<std::size_t>(j);
    raw += t.m[k] * c.current_A.row(j) + t.r[k] * s.row(j);
    if (cubic_uT_at_max != 0)  // a core near saturation: the field falls short of linear as i³
      raw -= t.m[k].normalized() * (c.current_A.row(j).array() / max_A).cube().matrix() * cubic_uT_at_max;
  }
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, sigma);
  if (sigma > 0)
    for (Eigen::Index i = 0; i < raw.size(); ++i) raw.data()[i] += g(rng);
  return raw;
}

}  // namespace

TEST_CASE("remanence state: the sign of the last current that was on, while off", "[calib][disturbance]") {
  Eigen::MatrixXd i(1, 8);
  i << 0, 0.2, 0, 0.001, -0.1, 0, 0, 0.3;
  const Eigen::MatrixXd s = remanence_state(i, Eigen::VectorXd::Constant(1, 0.002));
  Eigen::RowVectorXd expect(8);
  expect << 0, 0, 1, 1, 0, -1, -1, 0;
  CHECK(s.row(0) == expect);
}

TEST_CASE("fit with disturbances: exact data give K, b, couplings and remanence exactly", "[calib][disturbance]") {
  const Campaign c = campaign(3, 0.2, 2);
  const Coupling t;
  const Samples raw = raw_of(c, t, 0.0, 1);
  const DisturbanceFit f = fit_vector_with_disturbances(raw, c.B, input_of(c));
  CHECK((f.calibration.K - t.K).cwiseAbs().maxCoeff() < 1e-11);
  CHECK((f.calibration.b - t.b).cwiseAbs().maxCoeff() < 1e-9);
  REQUIRE(f.channels.size() == 3);
  for (std::size_t j = 0; j < 3; ++j) {
    CHECK((f.channels[j].coupling_uT_per_A - t.m[j]).cwiseAbs().maxCoeff() < 1e-8);
    REQUIRE(f.channels[j].remanence_uT);
    CHECK((*f.channels[j].remanence_uT - t.r[j]).cwiseAbs().maxCoeff() < 1e-9);
    CHECK(f.channels[j].max_current_A == Approx(0.2));
    CHECK((f.channels[j].field_at_max_uT - 0.2 * t.m[j]).cwiseAbs().maxCoeff() < 1e-8);
  }
  CHECK(f.warnings.empty());
  // Removing the disturbances leaves the channels-off readings.
  const Eigen::MatrixXd s = remanence_state(c.current_A, zero_tolerances(input_of(c)));
  const Samples off = remove_disturbances(raw, f, c.current_A, s);
  CHECK(((off - t.K * c.B).colwise() - t.b).cwiseAbs().maxCoeff() < 1e-8);

  const DisturbanceFit g = fit_disturbances_given(raw, c.B, t.K, t.b, input_of(c));
  CHECK(g.calibration_given);
  for (std::size_t j = 0; j < 3; ++j) {
    CHECK((g.channels[j].coupling_uT_per_A - t.m[j]).cwiseAbs().maxCoeff() < 1e-9);
    CHECK((*g.channels[j].remanence_uT - t.r[j]).cwiseAbs().maxCoeff() < 1e-9);
  }
}

TEST_CASE("fit with disturbances: σ of coupling and remanence match 1000 noisy draws",
          "[calib][disturbance][uncertainty]") {
  const Campaign c = campaign(3, 0.2, 1);
  const Coupling t;
  const double sigma = 0.05;
  const int draws = 1000;
  for (const bool noise_given : {true, false}) {
    CAPTURE(noise_given);
    // Per draw, the 6 estimates of channel 0 (m, r) and their predicted σ; z of all 18 numbers.
    std::vector<Eigen::Matrix<double, 6, 1>> est;
    Eigen::Matrix<double, 6, 1> predicted = Eigen::Matrix<double, 6, 1>::Zero();
    double z2 = 0;
    int z_count = 0, within_2sigma = 0;
    for (int d = 0; d < draws; ++d) {
      const Samples raw = raw_of(c, t, sigma, 1000 + static_cast<std::uint64_t>(d));
      const DisturbanceFit f =
          fit_vector_with_disturbances(raw, c.B, input_of(c, noise_given ? std::optional(sigma) : std::nullopt));
      Eigen::Matrix<double, 6, 1> e;
      e << f.channels[0].coupling_uT_per_A, *f.channels[0].remanence_uT;
      est.push_back(e);
      Eigen::Matrix<double, 6, 1> p;  // the mean predicted variance: with the noise estimated it scatters
      p << f.channels[0].sigma_coupling_uT_per_A, f.channels[0].sigma_remanence_uT;
      predicted += p.cwiseAbs2() / draws;
      for (std::size_t j = 0; j < 3; ++j)
        for (int a = 0; a < 3; ++a) {
          for (const double z :
               {(f.channels[j].coupling_uT_per_A[a] - t.m[j][a]) / f.channels[j].sigma_coupling_uT_per_A[a],
                ((*f.channels[j].remanence_uT)[a] - t.r[j][a]) / f.channels[j].sigma_remanence_uT[a]}) {
            z2 += z * z;
            ++z_count;
            within_2sigma += std::abs(z) < 2 ? 1 : 0;
          }
        }
    }
    Eigen::Matrix<double, 6, 1> mean = Eigen::Matrix<double, 6, 1>::Zero(), var = mean;
    for (const auto& e : est) mean += e / draws;
    for (const auto& e : est) var += (e - mean).cwiseAbs2() / (draws - 1);
    // The sample variance of 1000 draws scatters by √(2/999) = 4.5 %: ±15 % is a 3.3σ band.
    for (int k = 0; k < 6; ++k) {
      CAPTURE(k, var[k], predicted[k]);
      CHECK(var[k] / predicted[k] == Approx(1.0).margin(0.15));
    }
    const double rms_z = std::sqrt(z2 / z_count);
    CHECK(rms_z == Approx(1.0).margin(0.05));
    CHECK(static_cast<double>(within_2sigma) / z_count == Approx(0.9545).margin(0.01));
  }
}

TEST_CASE("fit with disturbances: the linearity χ² is uniform on linear data and rejects a saturating core",
          "[calib][disturbance][linearity]") {
  const Campaign c = campaign(3, 0.2, 1);
  const Coupling t;
  const double sigma = 0.05;
  int below_5 = 0;
  const int draws = 400;
  for (int d = 0; d < draws; ++d) {
    const DisturbanceFit f = fit_vector_with_disturbances(raw_of(c, t, sigma, 5000 + static_cast<std::uint64_t>(d)),
                                                          c.B, input_of(c, sigma));
    REQUIRE(f.channels[1].linearity_chi2_p);
    CHECK(f.channels[1].linearity_dof == 6);
    below_5 += *f.channels[1].linearity_chi2_p < 0.05 ? 1 : 0;
  }
  // Binomial(400, 0.05): 20 ± 4.4.
  CHECK(below_5 >= 8);
  CHECK(below_5 <= 34);
  // A 1 µT shortfall at the largest current (2.5 % of 40 µT), 20σ of the noise: rejected.
  const DisturbanceFit nl = fit_vector_with_disturbances(raw_of(c, t, sigma, 77, 1.0), c.B, input_of(c, sigma));
  for (const auto& ch : nl.channels) {
    REQUIRE(ch.linearity_chi2_p);
    CHECK(*ch.linearity_chi2_p < 1e-6);
  }
}

TEST_CASE("fit with disturbances: the noise-given χ² of the whole model", "[calib][disturbance]") {
  const Campaign c = campaign(2, 0.1, 1);
  Coupling t;
  t.m.resize(2);
  t.r.resize(2);
  const DisturbanceFit ok = fit_vector_with_disturbances(raw_of(c, t, 0.05, 3), c.B, input_of(c, 0.05));
  REQUIRE(ok.chi2_p);
  CHECK(*ok.chi2_p > 1e-3);
  const DisturbanceFit low = fit_vector_with_disturbances(raw_of(c, t, 0.10, 3), c.B, input_of(c, 0.05));
  CHECK(*low.chi2_p < 1e-6);  // the noise is twice the one stated
}

TEST_CASE("fit with disturbances: undetermined channels are refused, undetermined remanence is left out",
          "[calib][disturbance]") {
  Campaign c = campaign(2, 0.1, 1);
  Coupling t;
  t.m.resize(2);
  t.r.resize(2);
  const Samples raw = raw_of(c, t, 0.05, 3);
  {
    Campaign zero = c;
    zero.current_A.row(1).setZero();
    CHECK_THROWS_WITH(fit_vector_with_disturbances(raw, c.B, input_of(zero)),
                      Catch::Contains("mtq_1 is zero in every sample"));
  }
  {
    Campaign same = c;
    same.current_A.row(1) = 2.0 * same.current_A.row(0);
    CHECK_THROWS_WITH(fit_vector_with_disturbances(raw, c.B, input_of(same)),
                      Catch::Contains("mtq_1 does not vary independently"));
  }
  {
    // Channel 1 only ever on, never switched off afterwards: no remanence to see.
    Campaign on = c;
    on.current_A.row(1) = Eigen::RowVectorXd::LinSpaced(on.current_A.cols(), 0.05, 0.1);
    const DisturbanceFit f = fit_vector_with_disturbances(raw, c.B, input_of(on));
    CHECK_FALSE(f.channels[1].remanence_uT);
    REQUIRE(f.warnings.size() == 1);
    CHECK_THAT(f.warnings[0], Catch::Contains("mtq_1") && Catch::Contains("remanence is not fitted"));
    CHECK(f.channels[0].remanence_uT);
  }
  {
    Campaign bad = c;
    bad.current_A(0, 3) = std::nan("");
    CHECK_THROWS_AS(fit_vector_with_disturbances(raw, c.B, input_of(bad)), CalibrationRefused);
  }
  {
    // Fields in one plane: K is not determined.
    Samples flat = c.B;
    flat.row(2).setZero();
    CHECK_THROWS_WITH(fit_vector_with_disturbances(raw, flat, input_of(c)), Catch::Contains("three dimensions"));
  }
}
