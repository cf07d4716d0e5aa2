// SPDX-License-Identifier: MIT
// The analysis on a run store filled with data of known truth: a sphere sweep with hold-out points, ambient
// checks and an orbit replay, measured by a sensor with known K and b.
#include <cmath>

#include <catch2/catch.hpp>

#include "analysis/analyse.hpp"
#include "common/sample_flags.hpp"
#include "run_process.hpp"
#include "store/run_store.hpp"
#include "synthetic_run.hpp"

using namespace hh;
using hh::Model;
using hh::test::fill;
using hh::test::sensor_truth;
using hh::test::TempDir;
using hh::test::Truth;
using store::SetpointRole;
using store::StepKind;
using store::Verdict;

TEST_CASE("analysis recovers the truth and scores the hold-out points at the noise", "[analysis]") {
  TempDir dir;
  const Truth t = sensor_truth();
  {
    store::RunStore s = store::RunStore::create(dir.path(), false);
    fill(
        s, t,
        R"({"rm3100": {"model": "vector", "vector_rms_uT": 0.05, "angle_rms_deg": 0.05, "magnitude_rms_uT": 0.03}})");
  }
  const store::RunStore s = store::RunStore::open(dir.path());
  const analysis::RunAnalysis run = analysis::analyse(s);
  REQUIRE(run.sensors.size() == 1);
  const auto& a = run.sensors[0];
  CHECK(a.n_fit == 240 * 5);
  CHECK(a.n_holdout == 60 * 5);
  const analysis::ModelCalibration* v = a.model(Model::vector);
  REQUIRE(v);
  REQUIRE(v->ok);
  // 1200 fit samples, σ = 0.02 µT: K to ~σ/(50·√(N/3)) ≈ 2e-5; 6 sigmas.
  CHECK((v->vector->K - t.K).cwiseAbs().maxCoeff() < 6 * 0.02 / 50 / std::sqrt(400.0));
  CHECK((v->vector->b - t.b).cwiseAbs().maxCoeff() < 6 * 0.02 / std::sqrt(1200.0) * 3);
  CHECK(v->vector->rotation_angle_deg == Approx(3.0).margin(0.01));
  // Hold-out scores: |B| error is the radial noise (σ), the vector error the 3-D noise (σ√3), both through Kc ≈ I.
  CHECK(v->scores.magnitude_uT.rms == Approx(t.sigma / 1.03).epsilon(0.12));
  CHECK(v->scores.vector_uT.rms == Approx(t.sigma / 1.03 * std::sqrt(3.0)).epsilon(0.12));
  REQUIRE(v->truth);
  CHECK(v->truth->scale_error_ppm < 200);
  // The published diagonal cannot represent the rotation and the cross terms: it scores far worse.
  const analysis::ModelCalibration* d = a.model(Model::diagonal);
  REQUIRE(d->ok);
  CHECK(d->scores.vector_uT.rms > 5 * v->scores.vector_uT.rms);
  // known magnitude recovers the absolute scale; full only the shape.
  CHECK(a.model(Model::known_magnitude)->scores.magnitude_uT.rms < 2 * t.sigma);
  CHECK(a.model(Model::full)->scores.magnitude_uT.rms > 10 * t.sigma);
  // No drift in these data; the orbit replay is measured to the noise.
  REQUIRE(a.drift.max_uT);
  CHECK(*a.drift.max_uT < 6 * t.sigma);
  REQUIRE(a.orbit_error_uT);
  CHECK(a.orbit_error_uT->n == 20);
  CHECK(a.orbit_error_uT->rms < 3 * t.sigma);
  // Checks and verdicts.
  // Thresholds |B| 0.03 µT (value ≈ σ = 0.02), vector 0.05 µT (≈ σ√3 = 0.035), angle 0.05° (≈ σ√2/50 rad = 0.032°).
  REQUIRE(a.checks.size() == 6);
  CHECK(a.checks[0].name == hh::CheckName::magnitude_rms_uT);
  CHECK(a.checks[2].name == hh::CheckName::angle_rms_deg);
  // Then what the data must hold for any threshold to pass (analysis/checks.hpp).
  CHECK(a.checks[3].name == hh::CheckName::clean_fit_samples);
  CHECK(a.checks[3].value == 1200);
  CHECK(a.checks[4].name == hh::CheckName::clean_holdout_samples);
  CHECK(a.checks[5].name == hh::CheckName::clean_share);
  CHECK(a.checks[5].value == 1.0);
  CHECK(a.checks[2].value == Approx(t.sigma * std::sqrt(2.0) / 50 * 180 / M_PI).epsilon(0.15));
  for (const auto& c : a.checks) CHECK(c.pass);
  CHECK(a.verdict == Verdict::pass);
}

TEST_CASE("verdicts follow the thresholds, an incomplete run is never a pass", "[analysis]") {
  const Truth t = sensor_truth();
  auto verdict_with = [&](const std::string& thresholds, const std::string& status) {
    TempDir dir;
    {
      store::RunStore s = store::RunStore::create(dir.path(), false);
      fill(s, t, thresholds);
      s.set_meta("status", status);
    }
    return analysis::analyse(store::RunStore::open(dir.path()));
  };
  const auto pass = verdict_with(R"({"rm3100": {"vector_rms_uT": 0.06, "coverage_min": 0.5}})", "complete");
  CHECK(pass.sensors[0].verdict == Verdict::pass);
  CHECK(pass.verdict == Verdict::pass);
  const auto fail = verdict_with(R"({"rm3100": {"vector_rms_uT": 0.01}})", "complete");
  CHECK(fail.sensors[0].verdict == Verdict::fail);
  CHECK(fail.verdict == Verdict::fail);
  const auto interrupted = verdict_with(R"({"rm3100": {"vector_rms_uT": 0.06}})", "interrupted");
  CHECK(interrupted.verdict == Verdict::incomplete);
  // Its sensor too: it did not go through the whole plan (it was `pass` before issue 15).
  CHECK(interrupted.sensors[0].verdict == Verdict::incomplete);
  CHECK(verdict_with(R"({"rm3100": {"vector_rms_uT": 0.06}})", "running").sensors[0].verdict == Verdict::incomplete);
  CHECK(verdict_with("{}", "complete").verdict == Verdict::no_thresholds);
}

TEST_CASE("frozen samples stored and read back are reported as frozen and left out of every fit", "[analysis]") {
  TempDir dir;
  const Truth t = sensor_truth();
  {
    store::RunStore s = store::RunStore::create(dir.path(), false);
    fill(s, t, "{}");
    // One more hold-out set point whose chip output stuck: 4 frozen samples, one of them also at the rail.
    store::SetpointRecord p;
    p.index = s.committed_setpoints();
    p.step_kind = StepKind::sphere_sweep;
    p.role = SetpointRole::holdout;
    p.commanded_uT = {50, 0, 0};
    p.t_start_s = 10.0 * p.index;
    p.t_end_s = p.t_start_s + 1;
    std::vector<store::SampleRecord> samples;
    for (int k = 0; k < 4; ++k) {
      store::SampleRecord r;
      r.setpoint = p.index;
      r.sensor = hh::SensorKind::rm3100;
      r.t_s = p.t_start_s + 0.1 * k;
      r.field_uT = {123.0, 0, 0};  // far off the truth: scores would show it if it were used
      r.flags = kSampleFrozen | (k == 0 ? kSampleSaturated : 0u);
      samples.push_back(r);
    }
    s.commit_setpoint(p, samples, {}, {});
  }
  const store::RunStore s = store::RunStore::open(dir.path());
  const auto stored = s.samples(hh::SensorKind::rm3100);
  REQUIRE(stored.back().flags == kSampleFrozen);
  CHECK(sample_flag_names(stored.back().flags) == "frozen");
  CHECK(sample_flag_names(stored[stored.size() - 4].flags) == "saturated,frozen");

  const analysis::RunAnalysis run = analysis::analyse(s);
  const auto& a = run.sensors.at(0);
  CHECK(a.flagged.total == 4);
  CHECK(a.flagged.frozen == 4);
  CHECK(a.flagged.saturated == 1);
  CHECK(a.flagged.stale == 0);
  CHECK(a.n_holdout == 60 * 5);  // the frozen set point contributes nothing
  // The flagged samples' warning, then the diagnostics' own (analysis/diagnose.hpp), if any.
  REQUIRE(run.warnings.size() == 1 + a.diagnostics.warnings.size() + run.diagnostics.warnings.size());
  CHECK(run.warnings[0] == "rm3100: 4 flagged samples (1 saturated, 4 frozen) excluded from every fit and score");
  CHECK(run.warnings[0].find("late") == std::string::npos);
  CHECK(a.model(Model::vector)->scores.vector_uT.max < 10 * t.sigma);
}

TEST_CASE("a malformed thresholds record is refused with the sensor and key named", "[analysis]") {
  TempDir dir;
  {
    store::RunStore s = store::RunStore::create(dir.path(), false);
    fill(s, sensor_truth(), R"({"rm3100": {"model": "ellipse", "vector_rms_uT": 0.06}})");
  }
  CHECK_THROWS_WITH(analysis::analyse(store::RunStore::open(dir.path())),
                    Catch::Matchers::Contains("rm3100.model") && Catch::Matchers::Contains("'ellipse'"));
  {
    store::RunStore s = store::RunStore::open(dir.path());
    s.set_meta("thresholds", R"({"rm3100": {"vector_rms_uT": "small"}})");
  }
  CHECK_THROWS_WITH(analysis::analyse(store::RunStore::open(dir.path())),
                    Catch::Matchers::Contains("rm3100.vector_rms_uT") && Catch::Matchers::Contains("not a number"));
}

TEST_CASE("a mostly saturated sensor does not pass on its few clean set points", "[analysis][hostile]") {
  // Issue 15: 141 of 210 samples saturated, and the sensor still passed on what was left.
  TempDir dir;
  const Truth t = sensor_truth();
  {
    store::RunStore s = store::RunStore::create(dir.path(), false);
    fill(s, t, R"({"rm3100": {"vector_rms_uT": 0.06}})");
    // 1500 more fit samples, every one at the rail: the clean ones are now under half.
    for (int k = 0; k < 300; ++k) {
      store::SetpointRecord p;
      p.index = s.committed_setpoints();
      p.step_kind = StepKind::sphere_sweep;
      p.role = SetpointRole::fit;
      p.commanded_uT = {0, 0, 50};
      p.t_start_s = 10.0 * p.index;
      p.t_end_s = p.t_start_s + 1;
      std::vector<store::SampleRecord> samples;
      for (int i = 0; i < 5; ++i) {
        store::SampleRecord r;
        r.setpoint = p.index;
        r.sensor = hh::SensorKind::rm3100;
        r.t_s = p.t_start_s + 0.1 * i;
        r.field_uT = {800, 800, 800};
        r.flags = kSampleSaturated;
        samples.push_back(r);
      }
      s.commit_setpoint(p, samples, {}, {});
    }
  }
  const analysis::RunAnalysis run = analysis::analyse(store::RunStore::open(dir.path()));
  const auto& a = run.sensors.at(0);
  REQUIRE(a.checks.size() == 4);
  CHECK(a.checks[0].pass);  // the clean points alone score well
  CHECK(a.checks[3].name == hh::CheckName::clean_share);
  CHECK(a.checks[3].value == Approx(static_cast<double>(a.n_samples - 1500) / static_cast<double>(a.n_samples)));
  CHECK(a.checks[3].value < 0.6);
  CHECK_FALSE(a.checks[3].pass);
  CHECK(a.verdict == Verdict::fail);
  CHECK(run.verdict == Verdict::fail);
}
