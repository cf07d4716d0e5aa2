// The analysis on a run store filled with data of known truth: a sphere sweep with hold-out points, ambient
// checks and an orbit replay, measured by a sensor with known K and b.
#include "reports/analysis.hpp"

#include <cmath>
#include <fstream>
#include <random>

#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "reports/results_json.hpp"
#include "reports/write_reports.hpp"
#include "run_process.hpp"
#include "store/run_store.hpp"
#include "synthetic.hpp"

using namespace hh;
using hh::test::TempDir;

namespace {

struct Truth {
  Eigen::Matrix3d K;
  Eigen::Vector3d b;
  double sigma;
};

Truth sensor_truth() {
  Eigen::Matrix3d soft;
  soft << 1.02, 0.01, 0, 0.01, 0.97, 0.005, 0, 0.005, 1.01;
  // A 3 % gain error that only the absolute models (known magnitude, vector) can see.
  return {1.03 * soft * calib::test::rotation(Eigen::Vector3d(1, 1, 0), 3.0), Eigen::Vector3d(4.0, -2.0, 7.5), 0.02};
}

// 300 sweep directions at 50 µT (every 5th a hold-out), 3 ambient checks, 20 orbit points; 5 samples each.
void fill(store::RunStore& s, const Truth& t, const std::string& thresholds) {
  s.set_meta("scenario_name", "unit <test>");
  s.set_meta("status", "complete");
  s.set_meta("thresholds", thresholds);
  nlohmann::json truth = {
      {"K",
       {{t.K(0, 0), t.K(0, 1), t.K(0, 2)}, {t.K(1, 0), t.K(1, 1), t.K(1, 2)}, {t.K(2, 0), t.K(2, 1), t.K(2, 2)}}},
      {"b_uT", {t.b.x(), t.b.y(), t.b.z()}},
      {"noise_uT", t.sigma}};
  s.set_truth("sensor.rm3100", truth.dump());
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0, t.sigma);
  const calib::Samples d = calib::test::fibonacci_directions(300);
  const Eigen::Vector3d ambient(20, 3, -40);
  int index = 0;
  auto add = [&](const Eigen::Vector3d& B, const std::string& kind, const std::string& role,
                 std::optional<double> orbit_t) {
    store::SetpointRecord p;
    p.index = index;
    p.step_kind = kind;
    p.role = role;
    p.commanded_uT = {B.x(), B.y(), B.z()};
    p.coils_off = role == "ambient";
    p.orbit_t_s = orbit_t;
    p.t_start_s = 10.0 * index;
    p.t_end_s = p.t_start_s + 1;
    std::vector<store::SampleRecord> samples;
    for (int k = 0; k < 5; ++k) {
      const Eigen::Vector3d raw = t.K * B + t.b + Eigen::Vector3d(g(rng), g(rng), g(rng));
      store::SampleRecord r;
      r.setpoint = index;
      r.sensor = "rm3100";
      r.t_s = p.t_start_s + 0.1 * k;
      r.field_uT = {raw.x(), raw.y(), raw.z()};
      samples.push_back(r);
    }
    s.commit_setpoint(p, samples, {}, {});
    ++index;
  };
  add(ambient, "ambient_check", "ambient", std::nullopt);
  for (int i = 0; i < 300; ++i) add(50.0 * d.col(i), "sphere_sweep", i % 5 == 0 ? "holdout" : "fit", std::nullopt);
  add(ambient, "ambient_check", "ambient", std::nullopt);
  for (int i = 0; i < 20; ++i)
    add(Eigen::Vector3d(30 * std::cos(i * 0.3), 30 * std::sin(i * 0.3), 10), "orbit_replay", "orbit", 60.0 * i);
  add(ambient, "ambient_check", "ambient", std::nullopt);
}

}  // namespace

TEST_CASE("analysis recovers the truth and scores the hold-out points at the noise", "[reports]") {
  TempDir dir;
  const Truth t = sensor_truth();
  {
    store::RunStore s = store::RunStore::create(dir.path(), false);
    fill(
        s, t,
        R"({"rm3100": {"model": "vector", "vector_rms_uT": 0.05, "angle_rms_deg": 0.05, "magnitude_rms_uT": 0.03}})");
  }
  const store::RunStore s = store::RunStore::open(dir.path());
  const reports::RunAnalysis run = reports::analyse(s);
  REQUIRE(run.sensors.size() == 1);
  const auto& a = run.sensors[0];
  CHECK(a.n_fit == 240 * 5);
  CHECK(a.n_holdout == 60 * 5);
  const reports::ModelCalibration* v = a.model("vector");
  REQUIRE(v);
  REQUIRE(v->ok);
  // 1200 fit samples, σ = 0.02 µT: K to ~σ/(50·√(N/3)) ≈ 2e-5; 6 sigmas.
  CHECK((v->vector->K - t.K).cwiseAbs().maxCoeff() < 6 * 0.02 / 50 / std::sqrt(400.0));
  CHECK((v->vector->b - t.b).cwiseAbs().maxCoeff() < 6 * 0.02 / std::sqrt(1200.0) * 3);
  CHECK(v->vector->rotation_angle_deg == Approx(3.0).margin(0.01));
  // Hold-out scores: |B| error is the radial noise (σ), the vector error the 3-D noise (σ√3), both through Kc ≈ I.
  CHECK(v->scores.magnitude_uT.rms == Approx(t.sigma / 1.03).epsilon(0.12));
  CHECK(v->scores.vector_uT.rms == Approx(t.sigma / 1.03 * std::sqrt(3.0)).epsilon(0.12));
  CHECK(*v->truth_scale_error_ppm < 200);
  // The published diagonal cannot represent the rotation and the cross terms: it scores far worse.
  const reports::ModelCalibration* d = a.model("diagonal");
  REQUIRE(d->ok);
  CHECK(d->scores.vector_uT.rms > 5 * v->scores.vector_uT.rms);
  // known magnitude recovers the absolute scale; full only the shape.
  CHECK(a.model("known_magnitude")->scores.magnitude_uT.rms < 2 * t.sigma);
  CHECK(a.model("full")->scores.magnitude_uT.rms > 10 * t.sigma);
  // No drift in these data; the orbit replay is measured to the noise.
  REQUIRE(a.drift_max_uT);
  CHECK(*a.drift_max_uT < 6 * t.sigma);
  REQUIRE(a.orbit_error_uT);
  CHECK(a.orbit_error_uT->n == 20);
  CHECK(a.orbit_error_uT->rms < 3 * t.sigma);
  // Checks and verdicts.
  // Thresholds |B| 0.03 µT (value ≈ σ = 0.02), vector 0.05 µT (≈ σ√3 = 0.035), angle 0.05° (≈ σ√2/50 rad = 0.032°).
  REQUIRE(a.checks.size() == 3);
  CHECK(a.checks[0].name == "magnitude_rms_uT");
  CHECK(a.checks[2].name == "angle_rms_deg");
  CHECK(a.checks[2].value == Approx(t.sigma * std::sqrt(2.0) / 50 * 180 / M_PI).epsilon(0.15));
  for (const auto& c : a.checks) CHECK(c.pass);
  CHECK(a.verdict == "pass");
}

TEST_CASE("verdicts follow the thresholds; an incomplete run is never a pass", "[reports]") {
  const Truth t = sensor_truth();
  auto verdict_with = [&](const std::string& thresholds, const std::string& status) {
    TempDir dir;
    {
      store::RunStore s = store::RunStore::create(dir.path(), false);
      fill(s, t, thresholds);
      s.set_meta("status", status);
    }
    return reports::analyse(store::RunStore::open(dir.path()));
  };
  const auto pass = verdict_with(R"({"rm3100": {"vector_rms_uT": 0.06, "coverage_min": 0.5}})", "complete");
  CHECK(pass.sensors[0].verdict == "pass");
  CHECK(pass.verdict == "pass");
  const auto fail = verdict_with(R"({"rm3100": {"vector_rms_uT": 0.01}})", "complete");
  CHECK(fail.sensors[0].verdict == "fail");
  CHECK(fail.verdict == "fail");
  CHECK(verdict_with(R"({"rm3100": {"vector_rms_uT": 0.06}})", "interrupted").verdict == "incomplete");
  CHECK(verdict_with("{}", "complete").verdict == "no thresholds");
}

TEST_CASE("results.json carries the contract keys; report.html every section, escaped", "[reports]") {
  TempDir dir;
  {
    store::RunStore s = store::RunStore::create(dir.path(), false);
    fill(s, sensor_truth(), R"({"rm3100": {"vector_rms_uT": 0.06}})");
    s.set_meta("scenario_sha256", "abc123");
  }
  const auto written = reports::write_reports(dir.path());
  const auto j = nlohmann::json::parse(std::ifstream(written.results_json));
  CHECK(j["run"]["status"] == "complete");
  CHECK(j["run"]["scenario_sha256"] == "abc123");
  for (const char* model : {"diagonal", "full", "known_magnitude", "vector"}) {
    INFO(model);
    const auto& c = j["sensors"]["rm3100"]["calibration"][model];
    CHECK(c["Kc"].size() == 3);
    CHECK(c["bc"].size() == 3);
    CHECK(c["H0"].is_number());
    CHECK(c["coverage"].is_number());
    const auto& sc = j["sensors"]["rm3100"]["scores"][model];
    CHECK(sc["magnitude_rms_uT"].is_number());
    CHECK(sc["vector_rms_uT"].is_number());
    CHECK(sc["angle_rms_deg"].is_number());
  }
  CHECK(j["sensors"]["rm3100"]["verdict"] == "pass");
  std::ifstream in(written.report_html);
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* id : {"id=\"provenance\"", "id=\"summary\"", "id=\"sensor-rm3100\"", "id=\"events\""})
    CHECK(html.find(id) != std::string::npos);
  CHECK(html.find("unit &lt;test&gt;") != std::string::npos);
  CHECK(html.find("unit <test>") == std::string::npos);
  CHECK(html.find("http://") == html.find("http://www.w3.org/2000/svg"));  // no link but the SVG namespace
}
