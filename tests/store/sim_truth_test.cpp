// SPDX-License-Identifier: MIT
#include "store/sim_truth.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "common/errors.hpp"
#include "run_process.hpp"
#include "store/run_store.hpp"

using namespace hh::store;
using hh::test::TempDir;

namespace {

SimTruth example() {
  SimTruth t;
  CageTruth& c = t.cage.emplace();
  c.seed = 42;
  c.coil_matrix_uT_per_A << 50.1, 0.2, -0.1, 0.1, 49.8, 0.3, 0, -0.2, 50.4;
  c.ambient_base_uT = {20.5, -3.25, -40};
  c.ambient_offset_uT = {0.1, 0.2, -0.3};
  c.ambient_drift_amplitude_uT = 0.005;
  c.ambient_drift_period_s = 600;
  c.supply_gain = {1.001, 0.999, 1.0005};
  c.configured_coil_matrix_uT_per_A = Eigen::Matrix3d::Identity() * 50;
  c.configured_ambient_uT = Eigen::Vector3d(20, -3, -40);
  SensorTruth& rm = t.sensors.emplace_back();
  rm.name = "rm3100";
  rm.address = 0x20;
  rm.seed = 7;
  rm.sensor_from_cage << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  rm.soft_iron = Eigen::Matrix3d::Identity() * 1.02;
  rm.hard_iron_uT = {4, -2, 7.5};
  rm.K = rm.soft_iron * rm.sensor_from_cage;
  rm.b_uT = rm.hard_iron_uT;
  rm.noise_uT_rms = {0.015, 0.015, 0.016};
  rm.lsb_uT = {0.013, 0.013, 0.013};
  rm.saturation_uT = 800;
  rm.noise_uT = 0.0155;
  SensorTruth& mmc = t.sensors.emplace_back();
  mmc.name = "mmc5983";
  mmc.address = 0x30;
  mmc.bridge_offset_uT = Eigen::Vector3d(1, 2, 3);
  mmc.offset_tempco_uT_per_C = Eigen::Vector3d(0.01, 0.02, 0.03);
  mmc.temperature_C = 24.5;
  mmc.fault = "stuck_drdy";
  mmc.fault_from_s = 12.5;
  return t;
}

}  // namespace

TEST_CASE("the simulator's truth round-trips through run.sqlite with every field", "[store][truth]") {
  TempDir dir;
  const SimTruth in = example();
  {
    RunStore s = RunStore::create(dir.path(), false);
    s.set_truth(in);
  }
  const RunStore s = RunStore::open(dir.path());
  const SimTruth out = s.sim_truth();
  REQUIRE(out.cage);
  CHECK(out.cage->seed == 42);
  CHECK(out.cage->coil_matrix_uT_per_A == in.cage->coil_matrix_uT_per_A);
  CHECK(out.cage->ambient_base_uT == in.cage->ambient_base_uT);
  CHECK(out.cage->supply_gain == in.cage->supply_gain);
  CHECK(out.cage->ambient_drift_period_s == 600);
  CHECK(out.cage->configured_coil_matrix_uT_per_A == in.cage->configured_coil_matrix_uT_per_A);
  CHECK(out.cage->configured_ambient_uT == in.cage->configured_ambient_uT);
  REQUIRE(out.sensors.size() == 2);
  const SensorTruth* rm = out.sensor("rm3100");
  REQUIRE(rm);
  CHECK(rm->K == in.sensors[0].K);
  CHECK(rm->b_uT == in.sensors[0].b_uT);
  CHECK(rm->sensor_from_cage == in.sensors[0].sensor_from_cage);
  CHECK(rm->noise_uT == 0.0155);
  CHECK(!rm->bridge_offset_uT);
  const SensorTruth* mmc = out.sensor("mmc5983");
  REQUIRE(mmc);
  CHECK(mmc->address == 0x30);
  CHECK(mmc->bridge_offset_uT == Eigen::Vector3d(1, 2, 3));
  CHECK(mmc->temperature_C == 24.5);
  CHECK(mmc->fault == "stuck_drdy");
  CHECK(!mmc->noise_uT);
  CHECK(out.sensor("hmc5883") == nullptr);
  // The stored documents keep the keys run.sqlite has always had.
  const auto rows = s.truth();
  const auto cage = nlohmann::json::parse(rows.at("cage"));
  CHECK(cage.contains("configured_coil_matrix_uT_per_A"));
  CHECK(cage["supply_gain"].size() == 3);
  const auto chip = nlohmann::json::parse(rows.at("sensor.rm3100"));
  CHECK(chip["rotation"] == chip["sensor_from_cage"]);
  CHECK(chip["sensor"] == "rm3100");
  CHECK(chip["noise_uT"] == 0.0155);
}

TEST_CASE("the chip's ideal calibration inverts its reading model", "[store][truth]") {
  const SimTruth truth = example();  // kept: a reference into the temporary dangled (ASan: heap-use-after-free)
  const SensorTruth& rm = truth.sensors[0];
  const IdealCalibration c = ideal_calibration(rm.K, rm.b_uT);
  const Eigen::Vector3d B(12, -30, 41);
  CHECK((c.Kc * (rm.K * B + rm.b_uT) + c.bc - B).norm() < 1e-12);
}

TEST_CASE("a malformed truth record is refused with its key named", "[store][truth]") {
  CHECK(from_entries({}).empty());
  CHECK_THROWS_WITH(from_entries({{"cage", "{"}}), Catch::Matchers::Contains("sim_truth 'cage': not JSON"));
  auto rows = to_entries(example());
  auto j = nlohmann::json::parse(rows.at("sensor.rm3100"));
  j.erase("K");
  rows["sensor.rm3100"] = j.dump();
  CHECK_THROWS_AS(from_entries(rows), hh::InputError);
  CHECK_THROWS_WITH(from_entries(rows), "run.sqlite sim_truth 'sensor.rm3100': key 'K': missing");
  j = nlohmann::json::parse(to_entries(example()).at("cage"));
  j["supply_gain"] = {1, 2};
  CHECK_THROWS_WITH(from_entries({{"cage", j.dump()}}), Catch::Matchers::Contains("'supply_gain': not 3 numbers"));
}
