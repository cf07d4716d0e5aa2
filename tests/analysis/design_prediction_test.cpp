// SPDX-License-Identifier: MIT
// harness plan's prediction (analysis/design_prediction.hpp) on designs whose Cramér–Rao bound is known in
// closed form: an isotropic sensor with white noise σ per axis and n samples per dwell (σ_d = σ/√n).
//  - vector model, N set points at ±|B| along the three axes (N/6 each): σ(b) = σ_d/√N, σ(K_ab) =
//    σ_d/(|B|·√(N/3)); at K = I, b = 0 the same for Kc, bc (first order);
//  - a stated coil matrix σ_c per element on C = c·I adds σ_c/c to every Kc entry, a stated ambient σ_A adds
//    σ_A to every bc entry, in quadrature;
//  - known magnitude on directions spread evenly over the sphere: σ(bc) = σ_d·√(3/N) in the symmetric gauge
//    (the residual sees only the radial component: Σ u·uᵀ = N/3·I), √3 times the vector model's;
//  - σ ∝ 1/√N: two equal sweeps, one left out, ×√2; half of one left out, ×√(4/3).
#include "analysis/design_prediction.hpp"

#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

#include "common/errors.hpp"
#include "metrology/accuracy.hpp"

using namespace hh;
using namespace hh::analysis;
using Catch::Matchers::WithinRel;

namespace {

constexpr double kField_uT = 50;
constexpr double kNoise_uT = 0.02;
constexpr int kSamples = 16;

DesignSetpoint point(const Eigen::Vector3d& field, SetpointRole role = SetpointRole::fit, int step = 0) {
  DesignSetpoint p;
  p.field_uT = field;
  p.current_A = field / 100.0;  // C = 100 µT/A · I where a cage is stated
  p.samples = kSamples;
  p.time_s = 1.5;
  p.role = role;
  p.step = step;
  p.step_kind =
      role == SetpointRole::fit || role == SetpointRole::holdout ? StepKind::sphere_sweep : StepKind::null_field;
  return p;
}

Design axis_design(int per_direction) {
  Design d;
  for (int k = 0; k < per_direction; ++k)
    for (int axis = 0; axis < 3; ++axis)
      for (double sign : {1.0, -1.0}) d.setpoints.push_back(point(sign * kField_uT * Eigen::Vector3d::Unit(axis)));
  d.sensors.push_back(
      {"iso", Eigen::Vector3d::Constant(kNoise_uT), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()});
  d.models = {Model::vector};
  return d;
}

Design sphere_design(int n, int steps = 1) {
  Design d;
  const metrology::Samples u = metrology::fibonacci_directions(n);
  for (int s = 0; s < steps; ++s)
    for (Eigen::Index i = 0; i < u.cols(); ++i)
      d.setpoints.push_back(point(kField_uT * u.col(i), SetpointRole::fit, s));
  d.sensors.push_back(
      {"iso", Eigen::Vector3d::Constant(kNoise_uT), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()});
  return d;
}

StatedCage stated_cage_with(double sigma_element, double sigma_ambient) {
  StatedCage c;
  c.coil_uT_per_A = 100 * Eigen::Matrix3d::Identity();
  cage::CageUncertainty s;
  s.matrix_sigma_uT_per_A = Eigen::Matrix3d::Constant(sigma_element);
  s.ambient_sigma_uT = Eigen::Vector3d::Constant(sigma_ambient);
  s.source = "test";
  c.uncertainty = s;
  return c;
}

}  // namespace

TEST_CASE("plan: orthogonal design, isotropic sensor: the vector model's σ is the closed-form bound",
          "[analysis][plan]") {
  const Design d = axis_design(20);  // N = 120
  const double N = 120, sd = kNoise_uT / std::sqrt(double(kSamples));
  const DesignPrediction p = predict_design(d, false);
  REQUIRE(p.fit_setpoints == 120);
  const ModelPrediction& m = p.sensors.at(0).models.at(0);
  REQUIRE(m.model == Model::vector);
  for (int a = 0; a < 3; ++a) {
    CHECK_THAT(m.budget.sigma_total_bc(a), WithinRel(sd / std::sqrt(N), 1e-6));
    for (int c = 0; c < 3; ++c)
      CHECK_THAT(m.budget.sigma_total_Kc(a, c), WithinRel(sd / (kField_uT * std::sqrt(N / 3)), 1e-6));
  }
  // The noise line is all of it without a cage.
  CHECK(m.budget.line("cage_coil_matrix").covariance.isZero());
  // Fewer set points, the σ grows as 1/√N: the same bound at N = 30.
  const DesignPrediction q = predict_design(axis_design(5), false);
  CHECK_THAT(q.sensors[0].models[0].budget.sigma_total_bc(0), WithinRel(sd / std::sqrt(30.0), 1e-6));
}

TEST_CASE("plan: a stated coil matrix and ambient add in quadrature as the budget propagates them",
          "[analysis][plan]") {
  Design d = axis_design(20);
  const double sc = 0.2, sa = 0.3;  // µT/A per element on 100 µT/A (0.2 %), µT
  d.cage = stated_cage_with(sc, sa);
  const double N = 120, sd = kNoise_uT / std::sqrt(double(kSamples));
  const DesignPrediction p = predict_design(d, false);  // kept: a reference into the temporary dangled (ASan)
  const ModelPrediction& m = p.sensors[0].models[0];
  const double noise_K = sd / (kField_uT * std::sqrt(N / 3)), noise_b = sd / std::sqrt(N);
  for (int a = 0; a < 3; ++a) {
    CHECK_THAT(m.budget.sigma_total_bc(a), WithinRel(std::hypot(noise_b, sa), 1e-4));
    for (int c = 0; c < 3; ++c)
      CHECK_THAT(m.budget.sigma_total_Kc(a, c), WithinRel(std::hypot(noise_K, sc / 100), 1e-4));
  }
  // The U95 of a reading: twice the RMS vector error, which the cage now dominates.
  CHECK(m.accuracy.vector_U95_uT > 2 * sa * std::sqrt(3.0));
}

TEST_CASE("plan: known magnitude on an even sphere: σ(bc) in the symmetric gauge is √3 the vector model's",
          "[analysis][plan]") {
  const int n = 300;
  const double sd = kNoise_uT / std::sqrt(double(kSamples));
  const DesignPrediction p = predict_design(sphere_design(n), false);
  const auto& models = p.sensors.at(0).models;
  REQUIRE(models.size() == 2);
  const ModelPrediction& vec = models[0];
  const ModelPrediction& km = models[1];
  REQUIRE(km.model == Model::known_magnitude);
  REQUIRE(km.sigma_bc_symmetric.has_value());
  for (int a = 0; a < 3; ++a) {
    CHECK_THAT(vec.budget.sigma_total_bc(a), WithinRel(sd / std::sqrt(double(n)), 0.02));
    CHECK_THAT((*km.sigma_bc_symmetric)(a), WithinRel(sd * std::sqrt(3.0 / n), 0.03));
  }
  CHECK_FALSE(vec.sigma_bc_symmetric.has_value());
}

TEST_CASE("plan: leverage of a step: σ ∝ 1/√N, and steps without fit set points are worth σ ×1", "[analysis][plan]") {
  Design d = sphere_design(120, 2);
  d.models = {Model::vector};
  d.setpoints.push_back(point(Eigen::Vector3d::Zero(), SetpointRole::check, 2));
  const DesignPrediction p = predict_design(d, true);
  const auto& lev = p.sensors.at(0).leverage;
  REQUIRE(lev.size() == 3);
  CHECK(lev[0].fit_setpoints == 120);
  CHECK_THAT(lev[0].sigma_ratio_without.at(Model::vector), WithinRel(std::sqrt(2.0), 1e-6));
  CHECK_THAT(lev[1].sigma_ratio_halved.at(Model::vector), WithinRel(std::sqrt(240.0 / 180.0), 0.03));
  CHECK(lev[2].kind == StepKind::null_field);
  CHECK(lev[2].fit_setpoints == 0);
  CHECK(lev[2].sigma_ratio_without.at(Model::vector) == 1);
  CHECK_THAT(lev[2].time_s, WithinRel(1.5));
  // The only fitting step left out: nothing determines the model.
  Design one = sphere_design(60);
  one.models = {Model::vector};
  CHECK(std::isinf(predict_design(one, true).sensors[0].leverage.at(0).sigma_ratio_without.at(Model::vector)));
}

TEST_CASE("plan: a sensor's offset correlates bc with Kc: the nominal chip matters", "[analysis][plan]") {
  Design d = axis_design(20);
  const double N = 120, sd = kNoise_uT / std::sqrt(double(kSamples));
  const Eigen::Vector3d b(0, 0, 30);  // bc = −Kc·b: σ(bc_z)² = σ(b)² + Σ b_c²·σ(Kc_zc)²
  d.sensors[0].b_uT = b;
  const DesignPrediction p = predict_design(d, false);  // kept: a reference into the temporary dangled (ASan)
  const ModelPrediction& m = p.sensors[0].models[0];
  const double sK = sd / (kField_uT * std::sqrt(N / 3)), sb = sd / std::sqrt(N);
  CHECK_THAT(m.budget.sigma_total_bc(2), WithinRel(std::sqrt(sb * sb + 900 * sK * sK), 1e-5));
}

TEST_CASE("plan: designs that do not determine a calibration are refused as input", "[analysis][plan]") {
  Design few = axis_design(1);
  few.setpoints.resize(4);
  CHECK_THROWS_AS(predict_design(few), InputError);
  // Five fit set points in one plane: the vector model is not determined.
  Design flat;
  for (int k = 0; k < 8; ++k)
    flat.setpoints.push_back(point(kField_uT * Eigen::Vector3d(std::cos(k), std::sin(k), 0)));
  flat.sensors = axis_design(1).sensors;
  flat.models = {Model::vector};
  CHECK_THROWS_AS(predict_design(flat), InputError);
  Design bad = axis_design(2);
  bad.sensors[0].noise_sigma_uT.x() = -1;
  CHECK_THROWS_AS(predict_design(bad), std::invalid_argument);
}
