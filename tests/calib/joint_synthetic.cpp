// SPDX-License-Identifier: MIT
#include "joint_synthetic.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include "calib/noise_model.hpp"

namespace hh::calib::test {
namespace {

Eigen::Matrix3d small_rotation_deg(const Eigen::Vector3d& rpy_deg) {
  const double d = std::numbers::pi / 180;
  return (Eigen::AngleAxisd(rpy_deg(2) * d, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy_deg(1) * d, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy_deg(0) * d, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

double quantise(double i) { return std::round(i * 1000) / 1000; }

}  // namespace

JointTruth default_joint_truth(std::uint64_t seed, int sensors) {
  std::mt19937_64 rng(seed * 7919 + 3);
  std::normal_distribution<double> g(0, 1);
  JointTruth t;
  t.configured_C << 47.60, 0.35, -0.22, 0.28, 48.90, 0.41, -0.31, 0.19, 50.30;
  t.configured_A_uT << 17.9, -2.5, -13.7;
  t.C = t.configured_C;
  const double s = 0.003 * 48.9;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) t.C(r, c) += s * g(rng);
  t.A0_uT = t.configured_A_uT + Eigen::Vector3d(0.3 * g(rng), 0.3 * g(rng), 0.3 * g(rng));
  t.drift_uT_per_s = Eigen::Vector3d(2e-5, -1e-5, 1.5e-5);
  t.drift_uT_per_s2 = Eigen::Vector3d(-2e-8, 1e-8, 0);
  for (auto& a : t.offsets_A)
    for (double& o : a) o = 5e-4 * g(rng);
  for (int k = 0; k < sensors; ++k) {
    JointSensorTruth st;
    st.name = k == 0 ? "rm" : "mmc";
    Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) S(r, c) += (r == c ? 0.02 : 0.003) * g(rng);
    st.K = S * small_rotation_deg(Eigen::Vector3d(2 * g(rng), 2 * g(rng), 2 * g(rng))).transpose();
    st.b_uT = Eigen::Vector3d(1 * g(rng), 1 * g(rng), 4 * g(rng));
    st.noise_uT = k == 0 ? 0.015 : 0.028;
    t.sensors.push_back(st);
  }
  return t;
}

JointOptions joint_options_for(const JointTruth& t) {
  JointOptions o;
  o.configured_coil_matrix_uT_per_A = t.configured_C;
  o.configured_ambient_uT = t.configured_A_uT;
  return o;
}

Eigen::Matrix<double, 9, 1> true_intrinsics(const JointSensorTruth& s) {
  return intrinsic_vector(sensor_intrinsics(s.K, s.b_uT));
}

JointCampaign make_joint_campaign(const JointTruth& t, const JointDesign& design, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(0, 1);
  // The commanded fields in campaign order; coils off as a NaN marker.
  std::vector<Eigen::Vector3d> fields;
  const Eigen::Vector3d off = Eigen::Vector3d::Constant(std::nan(""));
  auto add = [&](const Eigen::Vector3d& b) {
    if (design.ambient_every > 0 && fields.size() % std::size_t(design.ambient_every) == 0) fields.push_back(off);
    fields.push_back(b);
  };
  add(Eigen::Vector3d::Zero());
  const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
  for (int k = 0; k < design.sphere; ++k) {
    const double z = 1 - 2 * (k + 0.5) / design.sphere, r = std::sqrt(1 - z * z);
    add(design.sphere_uT * Eigen::Vector3d(r * std::cos(golden * k), r * std::sin(golden * k), z));
  }
  if (design.magnitude_steps)
    for (double m : {5.0, 10.0, 20.0, 30.0, 45.0, 60.0, 80.0, 100.0}) add(m * Eigen::Vector3d(1, 1, 1).normalized());
  if (design.axis_sweeps)
    for (int a = 0; a < 3; ++a)
      for (double m : {-50.0, -25.0, 25.0, 50.0}) add(m * Eigen::Vector3d::Unit(a));
  for (int k = 0; k < design.random_fields; ++k) {
    Eigen::Vector3d d(g(rng), g(rng), g(rng));
    add((20 + 40 * u(rng)) * d.normalized());
  }
  fields.push_back(off);

  JointCampaign c;
  const auto M = fields.size();
  const Eigen::Matrix3d Cinv = t.configured_C.inverse();
  for (std::size_t s = 0; s < t.sensors.size(); ++s) {
    c.sensors.push_back({t.sensors[s].name, {}});
    c.sensors.back().dwells.resize(M);
  }
  std::vector<Eigen::Vector3d> dwell_noise(t.sensors.size(), Eigen::Vector3d::Zero());
  // 1/f noise per sensor axis over the set points' instants, from its own random stream (the others' draws stay).
  std::vector<Eigen::Matrix3Xd> flicker(t.sensors.size(), Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(M)));
  for (std::size_t s = 0; s < t.sensors.size(); ++s) {
    const JointSensorTruth& st = t.sensors[s];
    if (!(st.flicker_uT2 > 0)) continue;
    const auto m = static_cast<Eigen::Index>(M);
    Eigen::VectorXd times(m);
    for (std::size_t k = 0; k < M; ++k) times(Eigen::Index(k)) = 2.0 + design.dt_s * double(k);
    const Eigen::MatrixXd L = Eigen::MatrixXd(
        flicker_covariance(times, st.flicker_uT2, 1.0 / st.flicker_horizon_s, st.flicker_high_hz).llt().matrixL());
    std::mt19937_64 frng(seed * 7919 + 13 + s);
    std::normal_distribution<double> fg(0, 1);
    for (int a = 0; a < 3; ++a) {
      Eigen::VectorXd z(m);
      for (auto& v : z) v = fg(frng);
      flicker[s].row(a) = (L * z).transpose();
    }
  }
  std::mt19937_64 wrng(seed * 7919 + 29);  // its own generator: the other draws stay as they were
  Eigen::Vector3d walk = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < M; ++k) {
    JointSetpoint sp;
    sp.t_s = 2.0 + design.dt_s * double(k);
    Eigen::Vector3d I = Eigen::Vector3d::Zero();
    if (fields[k].allFinite()) {
      I = Cinv * (fields[k] - t.configured_A_uT);
      for (int a = 0; a < 3; ++a) I(a) = quantise(I(a));
      if (design.z_axis_idle) I(2) = 0;
    }
    sp.currents_A = I;
    Eigen::Vector3d It = I;
    for (int a = 0; a < 3; ++a)
      if (I(a) != 0) It(a) += t.offsets_A[std::size_t(a)][I(a) > 0 ? 0 : 1];
    const double ts = sp.t_s;
    if (t.ambient_walk_uT_per_sqrt_s > 0 && k > 0)
      for (int a = 0; a < 3; ++a) walk(a) += t.ambient_walk_uT_per_sqrt_s * std::sqrt(design.dt_s) * g(wrng);
    const Eigen::Vector3d B = t.C * It + t.A0_uT + t.drift_uT_per_s * ts + t.drift_uT_per_s2 * ts * ts + walk;
    c.true_field_uT.push_back(B);
    if (B.norm() >= 10) {
      sp.reference_uT = B.norm() + t.reference_sigma_uT * g(rng) + t.reference_per_dwell_uT * g(rng);
      sp.reference_sigma_uT = t.reference_sigma_uT;
    }
    c.setpoints.push_back(sp);
    for (std::size_t s = 0; s < t.sensors.size(); ++s) {
      const JointSensorTruth& st = t.sensors[s];
      const double T = 23.5 + 3 * (1 - std::exp(-ts / 1200));
      const double dT = T - 25;
      const Eigen::Vector3d x = st.K * B + st.b_uT;
      const Eigen::Vector3d gx =
          x + st.k2.cwiseProduct(x.cwiseProduct(x)) + st.k3.cwiseProduct(x.cwiseProduct(x).cwiseProduct(x));
      const Eigen::Vector3d y = gx.cwiseProduct(Eigen::Vector3d::Ones() + dT * st.alpha) + dT * st.beta_uT;
      // The constant per dwell: AR(1) over set points with the stated marginal σ.
      const double rho = st.per_dwell_correlation;
      for (int a = 0; a < 3; ++a)
        dwell_noise[s](a) = rho * dwell_noise[s](a) + std::sqrt(1 - rho * rho) * st.per_dwell_uT * g(rng);
      SensorDwell d;
      d.samples = st.samples;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
      for (int n = 0; n < st.samples; ++n) {
        const Eigen::Vector3d e(st.noise_uT * g(rng), st.noise_uT * g(rng), st.noise_uT * g(rng));
        sum += e;
        sum2 += e.cwiseProduct(e);
      }
      const Eigen::Vector3d mean_e = sum / st.samples;
      d.mean_uT = y + dwell_noise[s] + mean_e + flicker[s].col(Eigen::Index(k));
      d.scatter_ss_uT2 = sum2 - st.samples * mean_e.cwiseProduct(mean_e);
      d.scatter_dof = st.samples - 1;
      if (st.temperature) d.temperature_C = T;
      c.sensors[s].dwells[k] = d;
    }
  }
  return c;
}

}  // namespace hh::calib::test
