// SPDX-License-Identifier: MIT
// The analysis's uncertainty budget, reading accuracy, per-sample-magnitude fits and step scores on run stores
// of known truth.
#include <cmath>
#include <string>

#include <Eigen/LU>
#include <catch2/catch.hpp>

#include "analysis/analyse.hpp"
#include "analysis/stated_cage.hpp"
#include "calib/calibrate.hpp"
#include "common/errors.hpp"
#include "common/toml_config.hpp"
#include "run_process.hpp"
#include "store/run_store.hpp"
#include "synthetic_run.hpp"

using namespace hh;
using hh::Model;
using hh::test::fill;
using hh::test::sensor_truth;
using hh::test::SyntheticOptions;
using hh::test::TempDir;
using hh::test::Truth;

namespace {

analysis::RunAnalysis analyse_synthetic(const Truth& t, const SyntheticOptions& o,
                                        const std::string& thresholds = R"({"rm3100": {"model": "vector"}})") {
  TempDir dir;
  {
    store::RunStore s = store::RunStore::create(dir.path(), false);
    fill(s, t, thresholds, o);
  }
  return analysis::analyse(store::RunStore::open(dir.path()));
}

const metrology::BudgetLine* line(const metrology::Budget& b, const std::string& source) {
  for (const auto& l : b.lines)
    if (l.source == source) return &l;
  return nullptr;
}

const std::string kStated = R"([uncertainty]
matrix_relative_sigma = 0.001
ambient_sigma_uT = [0.05, 0.05, 0.05]
current_gain_sigma_relative = 0.0005
current_offset_sigma_A = 0.0002
source = "characterisation run 2026-11-02"
)";

}  // namespace

TEST_CASE("each fit point's own commanded |B| removes the bias a single H0 gives", "[analysis][budget]") {
  // Commanded magnitudes that vary with direction like a cross term: a single H0 absorbs the variation into
  // Kc's off-diagonal entries; the per-sample fit does not.
  SyntheticOptions o;
  o.magnitude = [](const Eigen::Vector3d& d) { return 50.0 * (1 + 0.02 * d.x() * d.y()); };
  const Truth t = sensor_truth();
  const analysis::RunAnalysis run = analyse_synthetic(t, o);
  const analysis::SensorAnalysis& a = run.sensors.at(0);
  const analysis::ModelCalibration* km = a.model(Model::known_magnitude);
  REQUIRE(km);
  REQUIRE(km->ok);
  REQUIRE(km->truth);
  // In the symmetric gauge: the scored R·Kc against K⁻¹, in σ of the statistical part.
  const Eigen::Matrix3d err = km->truth->Kc_error;
  const double z_xy = std::abs(err(0, 1)) / km->sigma_Kc(0, 1);
  CHECK(z_xy < 4);

  // The same fit points with one H0 (their mean |B|): several σ off.
  TempDir dir;
  {
    store::RunStore s = store::RunStore::create(dir.path(), false);
    fill(s, t, "{}", o);
  }
  const analysis::RunRecord rec = analysis::load_run(dir.path());
  calib::Samples raw(3, 0), cmd(3, 0);
  std::vector<Eigen::Vector3d> r, c;
  for (const auto& smp : rec.samples.at("rm3100"))
    if (const auto* p = rec.setpoint(smp.setpoint); p && p->role == store::SetpointRole::fit) {
      r.push_back(smp.field_uT);
      c.push_back(p->commanded_uT);
    }
  raw.resize(3, static_cast<Eigen::Index>(r.size()));
  cmd.resize(3, static_cast<Eigen::Index>(c.size()));
  for (std::size_t i = 0; i < r.size(); ++i) {
    raw.col(static_cast<Eigen::Index>(i)) = r[i];
    cmd.col(static_cast<Eigen::Index>(i)) = c[i];
  }
  calib::CalibrationOptions single;
  single.compute_coverage = false;
  single.field_magnitude_uT = cmd.colwise().norm().mean();
  const calib::CalibrationResult one = calib::calibrate(raw, single);
  const Eigen::Matrix3d R = km->alignment;  // the same alignment: the gauge differs by far less than the bias
  const Eigen::Matrix3d err_one = R * one.Kc - t.K.inverse();
  CHECK(std::abs(err_one(0, 1)) / one.sigma_Kc(0, 1) > 3 * std::max(z_xy, 1.0));
}

TEST_CASE("without a stated cage uncertainty the budget is statistical and relative to the configured cage",
          "[analysis][budget]") {
  SyntheticOptions o;
  o.cage_text = test::cage_text();
  const analysis::RunAnalysis run = analyse_synthetic(sensor_truth(), o);
  const analysis::SensorAnalysis& a = run.sensors.at(0);
  CHECK_FALSE(run.cage_uncertainty_source);
  for (const auto& m : a.models) {
    INFO(to_string(m.kind));
    REQUIRE(m.budget);
    REQUIRE(m.accuracy);
    CHECK(m.budget->lines.back().source == "total");
    REQUIRE(line(*m.budget, "noise"));
    CHECK(line(*m.budget, "noise")->figures.offset_nT.minCoeff() > 0);
    CHECK(line(*m.budget, "cage_coil_matrix")->covariance.isZero());
    CHECK(line(*m.budget, "cage_ambient")->covariance.isZero());
    CHECK(m.accuracy->basis.find("Relative to the configured cage (no stated uncertainty)") == 0);
    CHECK(m.accuracy->vector_U95_uT > 0);
    // The noise line agrees with the fit's own σ (dwell means against samples; Monte Carlo's 5–7 %), and with
    // no stated cage the total is noise and drift alone. The drift line is estimated from three ambient checks,
    // so it may be large or nothing depending on the draw (clang and GCC draw this data in different orders).
    if (m.kind == Model::vector) {
      REQUIRE(line(*m.budget, "drift"));
      const Eigen::Vector3d noise = hh::metrology::sigma_bc_of(line(*m.budget, "noise")->covariance);
      const Eigen::Vector3d drift = hh::metrology::sigma_bc_of(line(*m.budget, "drift")->covariance);
      CHECK(noise.x() == Approx(m.sigma_bc.x()).epsilon(0.3));
      Eigen::Vector3d others = Eigen::Vector3d::Zero();  // every other line: nothing stated, nothing there
      for (const auto& l : m.budget->lines)
        if (l.source != "noise" && l.source != "drift" && l.source != "total")
          others += hh::metrology::sigma_bc_of(l.covariance).cwiseAbs2();
      CHECK(others.maxCoeff() == 0);
      for (int k = 0; k < 3; ++k)
        CHECK(m.budget->sigma_total_bc(k) == Approx(std::hypot(noise(k), drift(k))).epsilon(1e-6));
    }
  }
  CHECK(a.verdict_basis.find("Relative to the configured cage") == 0);
}

TEST_CASE("a stated cage uncertainty gives non-zero cage lines and a basis that names its source",
          "[analysis][budget]") {
  SyntheticOptions o;
  o.cage_text = test::cage_text(kStated);
  const analysis::RunAnalysis run = analyse_synthetic(sensor_truth(), o);
  const analysis::SensorAnalysis& a = run.sensors.at(0);
  REQUIRE(run.cage_uncertainty_source);
  CHECK(*run.cage_uncertainty_source == "characterisation run 2026-11-02");
  const analysis::ModelCalibration* v = a.model(Model::vector);
  REQUIRE(v);
  REQUIRE(v->budget);
  const auto* coil = line(*v->budget, "cage_coil_matrix");
  const auto* ambient = line(*v->budget, "cage_ambient");
  const auto* supply = line(*v->budget, "supply_current");
  REQUIRE(coil);
  REQUIRE(ambient);
  REQUIRE(supply);
  // 0.1 % of the coil matrix: about 1000 ppm of scale and some 200 arcsec of angle.
  CHECK(coil->figures.scale_ppm.minCoeff() > 300);
  CHECK(coil->figures.angle_arcsec > 50);
  // 50 nT of ambient: the offsets.
  CHECK(ambient->figures.offset_nT.minCoeff() > 30);
  CHECK(supply->figures.scale_ppm.maxCoeff() > 100);
  CHECK(v->budget->sigma_total_Kc(0, 0) > 3 * v->sigma_Kc(0, 0));
  REQUIRE(v->accuracy);
  CHECK(v->accuracy->basis.find("characterisation run 2026-11-02") != std::string::npos);
  CHECK(a.verdict_basis.find("characterisation run 2026-11-02") != std::string::npos);
}

TEST_CASE("a malformed [uncertainty] table is refused with its key", "[analysis][budget]") {
  // The recorded cage text goes through cage/'s parser: the [uncertainty] table with it.
  const auto parse = [](const std::string& table) {
    return *analysis::stated_cage_of_text(test::cage_text(table), "cage.toml")->uncertainty;
  };
  CHECK_THROWS_WITH(parse("[uncertainty]\nambient_sigma_uT = [0.05, 0.05, 0.05]\nsource = \"x\"\n"),
                    Catch::Contains("matrix_sigma_uT_per_A"));
  CHECK_THROWS_WITH(parse("[uncertainty]\nmatrix_relative_sigma = 5\nambient_sigma_uT = [0.05, 0.05, 0.05]\n"
                          "source = \"x\"\n"),
                    Catch::Contains("not a percentage"));
  CHECK_THROWS_WITH(parse("[uncertainty]\nmatrix_relative_sigma = 0.001\nambient_sigma_uT = [0.05, -1, 0.05]\n"
                          "source = \"x\"\n"),
                    Catch::Contains("ambient_sigma_uT"));
  CHECK_THROWS_WITH(parse("[uncertainty]\nmatrix_relative_sigma = 0.001\nambient_sigma_uT = [0.05, 0.05, 0.05]\n"
                          "source = \"x\"\nsorce = 1\n"),
                    Catch::Contains("sorce"));
  const auto u = parse(kStated);
  CHECK(u.matrix_sigma_uT_per_A(1, 0) == Approx(0.001 * test::coil_matrix().col(0).norm()));
  CHECK(u.current_offset_sigma_A.z() == Approx(0.0002));
}

TEST_CASE("linearity, zero field and axis sweeps are scored from their steps", "[analysis][budget]") {
  SyntheticOptions o;
  o.extra_steps = true;
  o.cage_text = test::cage_text();
  const analysis::RunAnalysis run = analyse_synthetic(sensor_truth(), o);
  const analysis::SensorAnalysis& a = run.sensors.at(0);
  CHECK(a.scores_model == Model::vector);
  REQUIRE(a.linearity);
  CHECK(a.linearity->magnitudes_uT.size() == 8);
  CHECK(a.linearity->scale_error_ppm.size() == 8);
  // A linear sensor: deviations at the noise (20 nT per axis over 5 samples).
  CHECK(a.linearity->max_deviation_nT < 60);
  REQUIRE(a.zero_field);
  CHECK(a.zero_field->steps == 1);
  CHECK(a.zero_field->offset_nT.cwiseAbs().maxCoeff() < 5 * a.zero_field->sigma_nT.maxCoeff());
  CHECK(a.zero_field->sigma_nT.minCoeff() > 0);
  REQUIRE(a.axis_sweeps);
  CHECK(a.axis_sweeps->scale_error_ppm.cwiseAbs().maxCoeff() < 2000);
  CHECK(a.axis_sweeps->orthogonality_arcsec.cwiseAbs().maxCoeff() < 300);
}

TEST_CASE("thresholds on the reading accuracy, linearity and zero field are checked", "[analysis][budget]") {
  SyntheticOptions o;
  o.extra_steps = true;
  const analysis::RunAnalysis run = analyse_synthetic(
      sensor_truth(), o,
      R"({"rm3100": {"model": "vector", "vector_U95_uT": 1e-6, "linearity_max_deviation_uT": 1.0, "zero_field_offset_uT": 1.0}})");
  const auto& checks = run.sensors.at(0).checks;
  REQUIRE(checks.size() == 6);  // the three thresholds, then the three data checks (analysis/checks.hpp)
  CHECK(checks[0].name == hh::CheckName::vector_U95_uT);
  CHECK_FALSE(checks[0].pass);  // 1 pT is below any noise
  CHECK(checks[1].name == hh::CheckName::linearity_max_deviation_uT);
  CHECK(checks[1].pass);
  CHECK(checks[2].name == hh::CheckName::zero_field_offset_uT);
  CHECK(checks[2].pass);
  CHECK(run.sensors.at(0).verdict == store::Verdict::fail);
}

TEST_CASE("read-backs that resolve finer than the set points are the commanded field's currents",
          "[analysis][budget][currents]") {
  // The same campaign twice: set points on the RD6006's 1 mA grid, the flowing current anywhere within ±0.5 mA
  // of them; once with read-backs on the same 1 mA grid (a built-in profile: the set points are used), once
  // with read-backs on a 0.1 mA grid that measure the flowing current.
  const Truth t = sensor_truth();
  SyntheticOptions coarse;
  coarse.cage_text = test::cage_text(
      "[uncertainty]\nmatrix_relative_sigma = 0.001\nambient_sigma_uT = [0.05, 0.05, 0.05]\nsource = \"test\"\n");
  coarse.readback_step_A = 1e-3;
  SyntheticOptions fine = coarse;
  fine.readback_step_A = 1e-4;
  const analysis::RunAnalysis a = analyse_synthetic(t, coarse);
  const analysis::RunAnalysis b = analyse_synthetic(t, fine);
  INFO(a.current_choice << " | " << b.current_choice);
  CHECK(a.current_choice.find("read-back current") == std::string::npos);
  CHECK(a.current_choice.find("set-point current (step 1 mA; the read-back does not resolve finer)") !=
        std::string::npos);
  for (const char* axis : {"x: ", "y: ", "z: "})
    CHECK(b.current_choice.find(std::string(axis) + "read-back current (step 0.1 mA, set point 1 mA)") !=
          std::string::npos);

  const analysis::ModelCalibration* va = a.sensors.at(0).model(Model::vector);
  const analysis::ModelCalibration* vb = b.sensors.at(0).model(Model::vector);
  REQUIRE(va);
  REQUIRE(vb);
  REQUIRE(va->budget);
  REQUIRE(vb->budget);
  const auto* sa = line(*va->budget, "supply_current");
  const auto* sb = line(*vb->budget, "supply_current");
  REQUIRE(sa);
  REQUIRE(sb);
  // No supply gain or offset stated: the line is the chosen current's resolution alone, step/√12 per set point
  // and axis, so it shrinks with the step, tenfold (the Monte Carlo draws the same stream for both, and the
  // vector fit's sensitivity to the commanded fields depends on the readings only).
  for (int k = 0; k < 3; ++k) {
    CHECK(sa->figures.offset_nT[k] > 0.5);
    CHECK(sb->figures.offset_nT[k] == Approx(sa->figures.offset_nT[k] / 10).epsilon(0.02));
    CHECK(sb->figures.scale_ppm[k] == Approx(sa->figures.scale_ppm[k] / 10).epsilon(0.02));
  }
  // And the field the fit is scored against is the one that flowed: the calibration is closer to the truth.
  const Eigen::Matrix3d Kc_true = t.K.inverse();
  const Eigen::Vector3d bc_true = -Kc_true * t.b;
  const double error_a = (va->alignment * va->Kc - Kc_true).norm() * 50 + (va->alignment * va->bc - bc_true).norm();
  const double error_b = (vb->alignment * vb->Kc - Kc_true).norm() * 50 + (vb->alignment * vb->bc - bc_true).norm();
  CHECK(error_b < error_a);
  // Scored against fields that flowed, the hold-out error comes down to the sensor's own noise (20 nT over 5
  // samples per axis), where the set points' ±0.5 mA (about ±25 nT per axis) add to it.
  CHECK(vb->scores.vector_uT.rms < va->scores.vector_uT.rms);
}
