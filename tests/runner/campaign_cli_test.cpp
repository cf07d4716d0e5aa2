// SPDX-License-Identifier: MIT
// `harness run|report|export` as a user runs them, against the simulator.
#include <csignal>
#include <fstream>
#include <sstream>
#include <thread>

#include <Eigen/LU>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "common/file_text.hpp"
#include "run_process.hpp"
#include "store/run_store.hpp"

using namespace hh;
using Catch::Matchers::Contains;
using hh::test::BackgroundProcess;
using hh::test::run_harness;
using hh::test::run_process;
using hh::test::TempDir;

namespace {

std::string source(const std::string& rel) { return std::string(HARNESS_SOURCE_DIR) + "/" + rel; }

Eigen::Matrix3d mat(const nlohmann::json& j) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = j[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
  return m;
}

// A long campaign in virtual time (a few seconds of wall time), to interrupt.
std::string long_scenario() {
  return R"(
[campaign]
name = "long"
sample_rate_Hz = 10
[campaign.defaults]
settle_s = 0.3
dwell_s = 0.2
samples = 2
[campaign.sensors.rm3100]
[campaign.sensors.mmc5983]
[[step]]
kind = "sphere_sweep"
directions = 3000
magnitude_uT = 50
)";
}

// The long campaign running in the background, with its run directory.
struct LongRun {
  explicit LongRun(const TempDir& dir)
      : run(dir.path() + "/run"),
        process(
            {HARNESS_BIN_PATH, "run", dir.write("long.toml", long_scenario()), "--sim", "--out", run, "--quiet"}) {}
  std::string run;
  BackgroundProcess process;
};

int committed(const std::string& dir) {
  try {
    return store::RunStore::open(dir).committed_setpoints();
  } catch (const std::exception&) {
    return 0;
  }
}

bool wait_committed(const std::string& dir, int n, double timeout_s) {
  for (int i = 0; i < static_cast<int>(timeout_s * 100); ++i) {
    if (committed(dir) >= n) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

}  // namespace

TEST_CASE("the smoke scenario in --sim: results.json agrees with the simulator's truth", "[runner][cli]") {
  TempDir dir;
  const std::string run = dir.path() + "/smoke";
  const auto r = run_harness(
      {"run", source("scenarios/smoke.toml"), "--sim", "--sim-profile", "ideal", "--out", run, "--quiet"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Contains("run complete: 42 of 42 set points in ") && Contains("report: " + run + "/report.html"));
  const auto j = nlohmann::json::parse(hh::read_text_file(run + "/results.json"));
  CHECK(j["run"]["status"] == "complete");
  CHECK(j["run"]["scenario_sha256"].get<std::string>().size() == 64);
  CHECK(j["run"]["verdict"] == "pass");
  const store::RunStore s = store::RunStore::open(run);
  const auto truth = s.truth();
  for (const std::string sensor : {"rm3100", "mmc5983"}) {
    INFO(sensor);
    const auto& o = j["sensors"][sensor];
    const double noise = o["sim_noise_uT"];
    // Every model present; the vector model recovers the sensor as the commanded fields see it.
    for (const char* model : {"diagonal", "full", "known_magnitude", "vector"}) {
      CHECK(o["calibration"][model]["Kc"].size() == 3);
      CHECK(o["scores"][model]["magnitude_rms_uT"].is_number());
    }
    const auto& v = o["calibration"]["vector"];
    const auto& t = o["truth_errors"]["vector"];
    double sigma_b = 0;
    for (const auto& x : v["sigma_bc"]) sigma_b = std::max(sigma_b, x.get<double>());
    // 6 reported sigmas, plus the simulated ambient drift (5 nT amplitude) the fit cannot know about.
    CHECK(t["offset_error_nT"].get<double>() < 6e3 * sigma_b + 10);
    double sigma_k = 0;
    for (const auto& row : v["sigma_Kc"])
      for (const auto& x : row) sigma_k = std::max(sigma_k, x.get<double>());
    CHECK(t["scale_error_ppm"].get<double>() < 6e6 * sigma_k + 250);
    // Hold-out scores at the simulated noise: the |B| error is the radial noise, the vector error √3 of it.
    CHECK(o["scores"]["vector"]["magnitude_rms_uT"].get<double>() / noise == Approx(1.0).margin(0.25));
    CHECK(o["scores"]["vector"]["vector_rms_uT"].get<double>() / (std::sqrt(3.0) * noise) ==
          Approx(1.0).margin(0.25));
    // The published diagonal method, which cannot see the mounting rotation or the cross terms, falls far short.
    CHECK(o["scores"]["diagonal"]["vector_rms_uT"].get<double>() >
          3 * o["scores"]["vector"]["vector_rms_uT"].get<double>());
    // The estimated mounting rotation is the simulated one (as seen through the cage) to its uncertainty, and
    // the chip's own to within the cage's small non-orthogonality.
    double sigma_r = 0;
    for (const auto& x : v["sigma_rotation_vector_deg"]) sigma_r += x.get<double>() * x.get<double>();
    CHECK(t["rotation_error_deg"].get<double>() < 6 * std::sqrt(sigma_r));
    const Eigen::Matrix3d R_true = mat(nlohmann::json::parse(truth.at("sensor." + sensor))["rotation"]);
    const Eigen::Matrix3d R = mat(v["mounting_rotation"]);
    CHECK((R.transpose() * R_true - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 5e-3);
  }
  // report.html: well-formed, every section, nothing from the network.
  const auto html = run_process(
      {"/usr/bin/python3", source("tests/runner/check_report_html.py"), run + "/report.html", "rm3100", "mmc5983"});
  INFO(html.out);
  CHECK(html.exit_code == 0);
  // harness report regenerates the same results from run.sqlite.
  const std::string before = hh::read_text_file(run + "/results.json");
  std::filesystem::remove(run + "/results.json");
  std::filesystem::remove(run + "/report.html");
  CHECK(run_harness({"report", run}).exit_code == 0);
  CHECK(hh::read_text_file(run + "/results.json") == before);
  CHECK(std::filesystem::exists(run + "/report.html"));
}

TEST_CASE("harness export writes CSV tables that load as plain columns", "[runner][cli]") {
  TempDir dir;
  const std::string run = dir.path() + "/smoke";
  REQUIRE(
      run_harness({"run", source("scenarios/smoke.toml"), "--sim", "--sim-profile", "ideal", "--out", run, "--quiet"})
          .exit_code == 0);
  const auto r = run_harness({"export", run, "--csv", dir.path() + "/csv"});
  REQUIRE(r.exit_code == 0);
  // numpy reads them as the user would (names from the header row).
  const auto py = run_process(
      {"/usr/bin/python3", "-c",
       "import numpy as np, sys\n"
       "s = np.genfromtxt(sys.argv[1] + '/samples.csv', delimiter=',', names=True, dtype=None, encoding='utf-8')\n"
       "p = np.genfromtxt(sys.argv[1] + '/setpoints.csv', delimiter=',', names=True, dtype=None, encoding='utf-8')\n"
       "print(len(s), len(p), s['x_uT'].dtype, sorted(set(s['sensor'])))\n",
       dir.path() + "/csv"});
  INFO(py.err);
  CHECK(py.out == "420 42 float64 ['mmc5983', 'rm3100']\n");
  CHECK_THAT(hh::read_text_file(dir.path() + "/csv/metadata.csv"), Contains("scenario_sha256,"));
}

TEST_CASE("a run killed with SIGKILL resumes: no sample lost or duplicated", "[runner][cli]") {
  TempDir dir;
  const std::string run = dir.path() + "/run";
  {
    LongRun p(dir);
    REQUIRE(wait_committed(run, 200, 60));
    p.process.signal(SIGKILL);
    CHECK(p.process.finish().term_signal == SIGKILL);
  }
  const int before = committed(run);
  REQUIRE(before < 3000);
  const auto r = run_harness({"run", "--resume", run, "--quiet"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const store::RunStore s = store::RunStore::open(run);
  CHECK(s.meta("status") == "complete");
  const auto points = s.setpoints();
  REQUIRE(points.size() == 3000);
  for (int i = 0; i < 3000; ++i) CHECK(points[static_cast<std::size_t>(i)].index == i);
  // Exactly 2 samples per sensor per set point.
  for (const hh::SensorKind sensor : hh::kSensorKinds) {
    const auto samples = s.samples(sensor);
    REQUIRE(samples.size() == 6000);
    std::vector<int> per(3000, 0);
    for (const auto& x : samples) ++per[static_cast<std::size_t>(x.setpoint)];
    CHECK(std::all_of(per.begin(), per.end(), [](int n) { return n == 2; }));
  }
  // The resumed session continues the timeline.
  CHECK(points[static_cast<std::size_t>(before)].t_start_s > points[static_cast<std::size_t>(before - 1)].t_end_s);
  CHECK(s.meta("sessions") == "2");
  CHECK(run_harness({"run", "--resume", run}).exit_code == 2);  // complete: nothing to resume
}

TEST_CASE("SIGINT to harness run: exit 130, run kept as interrupted, coils de-energised, resumable",
          "[runner][cli]") {
  TempDir dir;
  LongRun p(dir);
  const std::string& run = p.run;
  REQUIRE(wait_committed(run, 100, 60));
  p.process.signal(SIGINT);
  const auto r = p.process.finish();
  CHECK(r.exit_code == 130);
  CHECK(r.term_signal == 0);
  CHECK_THAT(r.err, Contains("interrupted by signal 2") && Contains("the cage is de-energised") &&
                        Contains("harness run --resume " + run));
  const store::RunStore s = store::RunStore::open(run);
  CHECK(s.meta("status") == "interrupted");
  const auto events = s.events();
  const bool safe_stop = std::any_of(events.begin(), events.end(), [](const store::EventRecord& e) {
    return e.source == "cage:cage" && e.message.find("outputs off, relays open") != std::string::npos &&
           e.message.find("stop") != std::string::npos;
  });
  CHECK(safe_stop);
  // The events of the set point the signal interrupted carry its number: the first not committed (issue 15).
  // They are the last safe stop (the cage's own, of the stop request) and the runner's record of the signal.
  const int interrupted_at = s.committed_setpoints();
  const store::EventRecord* last_stop = nullptr;
  const store::EventRecord* signal_event = nullptr;
  for (const auto& e : events) {
    if (e.source == "cage:cage" && e.message.find("safe stop") != std::string::npos) last_stop = &e;
    if (e.source == "runner" && e.message.find("interrupted by signal") != std::string::npos) signal_event = &e;
  }
  REQUIRE(last_stop);
  REQUIRE(signal_event);
  INFO(last_stop->message);
  CHECK(last_stop->setpoint == interrupted_at);
  CHECK(signal_event->setpoint == interrupted_at);
  const auto j = nlohmann::json::parse(hh::read_text_file(run + "/results.json"));
  CHECK(j["run"]["status"] == "interrupted");
  CHECK(j["run"]["verdict"] == "incomplete");
  for (const auto& [name, sensor] : j["sensors"].items()) CHECK(sensor["verdict"] == "incomplete");
}

TEST_CASE("a malformed scenario is refused with its line, nothing is created", "[runner][cli]") {
  TempDir dir;
  const std::string bad = dir.write(
      "bad.toml", "[campaign]\nname = \"x\"\n[campaign.sensors.rm3100]\n[[step]]\nkind = \"null\"\ndwel_s = 1\n");
  const auto r = run_harness({"run", bad, "--sim", "--out", dir.path() + "/run"});
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("bad.toml:6: unknown key 'step[0].dwel_s'"));
  CHECK_FALSE(std::filesystem::exists(dir.path() + "/run"));
  CHECK(run_harness({"run", "--resume", dir.path()}).exit_code == 2);
  CHECK(run_harness({"report", dir.path()}).exit_code == 2);
  const auto help = run_harness({"run", "--help"});
  CHECK_THAT(help.out, Contains("--sim") && Contains("--sim-config") && Contains("--cage") && Contains("--out") &&
                           Contains("--seed") && Contains("--realtime") && Contains("--resume"));
}
