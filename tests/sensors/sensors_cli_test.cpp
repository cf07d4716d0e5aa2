// SPDX-License-Identifier: MIT
// `harness sensors ...` run as a user would: CSV contract, option errors (exit 2), hardware faults (exit 4)
// with clear messages, flagged samples kept out of the data.
#include <fstream>
#include <set>
#include <sstream>

#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "common/file_text.hpp"
#include "run_process.hpp"

namespace {

// The shell-free runner with a command line written as one string (no argument has a space).
hh::test::ProcessResult harness(const std::string& command_line) {
  std::vector<std::string> args;
  std::istringstream in(command_line);
  for (std::string a; in >> a;) args.push_back(a);
  return hh::test::run_harness(args);
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<std::string> data_rows(const std::string& csv) {
  std::vector<std::string> out;
  bool header = false;
  for (const auto& l : lines(csv)) {
    if (l.empty() || l[0] == '#') continue;
    if (!header) {
      header = true;
      continue;
    }
    out.push_back(l);
  }
  return out;
}

}  // namespace

TEST_CASE("sensors --help lists the three commands", "[cli][sensors]") {
  const auto r = harness("sensors --help");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("list") && Catch::Contains("read") && Catch::Contains("selftest"));
  const auto read = harness("sensors read --help");
  CHECK(read.exit_code == 0);
  for (const char* option : {"--sensor", "--bridge", "--i2c-dev", "--address", "--samples", "--rate", "--cycle-count",
                             "--bandwidth", "--set-reset", "--csv", "--sim", "--sim-config"})
    CHECK_THAT(read.out, Catch::Contains(option));
}

TEST_CASE("sensors read --sim writes the CSV contract", "[cli][sensors]") {
  const auto r = harness("sensors read --sim --sensor rm3100 --samples 5");
  REQUIRE(r.exit_code == 0);
  const auto all = lines(r.out);
  const auto header = std::find(all.begin(), all.end(), "t_s,x,y,z,raw_x,raw_y,raw_z");
  CHECK(header != all.end());
  const auto rows = data_rows(r.out);
  REQUIRE(rows.size() == 5);
  // x = raw / 75 at cycle count 200.
  double t, x, y, z;
  long rx, ry, rz;
  REQUIRE(std::sscanf(rows[0].c_str(), "%lf,%lf,%lf,%lf,%ld,%ld,%ld", &t, &x, &y, &z, &rx, &ry, &rz) == 7);
  CHECK(x == Approx(static_cast<double>(rx) / 75.0).margin(1e-4));
  CHECK(z == Approx(static_cast<double>(rz) / 75.0).margin(1e-4));
  CHECK(t > 0);
  CHECK_THAT(r.err, Catch::Contains("rm3100: 5 samples"));
}

TEST_CASE("sensors read --csv FILE, MMC5983MA with SET/RESET, paced by --rate", "[cli][sensors]") {
  const hh::test::TempDir tmp;
  const std::string csv = tmp.path() + "/mmc.csv";
  const auto r = harness(
      "sensors read --sim --sensor mmc5983 --set-reset --bandwidth 200 --samples 11 --rate 20 "
      "--csv " +
      csv);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("wrote " + csv) && Catch::Contains("(20.0 Hz)"));
  const auto text = hh::read_text_file(csv);
  CHECK_THAT(text, Catch::Contains("SET/RESET pairs") && Catch::Contains("raw = M_set - M_reset"));
  const auto rows = data_rows(text);
  REQUIRE(rows.size() == 11);
  double t_first = 0, t_last = 0, x, y, z;
  long rx, ry, rz;
  std::sscanf(rows.front().c_str(), "%lf,%lf,%lf,%lf,%ld,%ld,%ld", &t_first, &x, &y, &z, &rx, &ry, &rz);
  CHECK(x == Approx(static_cast<double>(rx) / 327.68).margin(1e-4));
  std::sscanf(rows.back().c_str(), "%lf,", &t_last);
  CHECK(t_last - t_first == Approx(0.5).margin(2e-3));
}

TEST_CASE("sensors read: bad usage exits 2", "[cli][sensors]") {
  const hh::test::TempDir tmp;
  CHECK(harness("sensors read --sim --sensor hmc5883 --samples 1").exit_code == 2);
  CHECK(harness("sensors read --sim --sensor mmc5983 --cycle-count 100").exit_code == 2);
  CHECK(harness("sensors read --sim --sensor rm3100 --set-reset").exit_code == 2);
  CHECK(harness("sensors read --sim --sensor rm3100 --cycle-count 1000").exit_code == 2);
  CHECK(harness("sensors read --sim --sensor mmc5983 --bandwidth 300").exit_code == 2);
  CHECK(harness("sensors read --sim --sensor rm3100 --address 0x30").exit_code == 2);
  CHECK(harness("sensors read --sim --sensor rm3100 --address zz").exit_code == 2);
  CHECK(harness("sensors read --sensor rm3100 --sim-config /nonexistent.toml").exit_code == 2);
  CHECK(harness("sensors read --sim --sensor rm3100 --bridge X").exit_code == 2);
  const auto fast = harness("sensors read --sim --sensor rm3100 --rate 500");
  CHECK(fast.exit_code == 2);
  CHECK_THAT(fast.err, Catch::Contains("exceeds the RM3100's maximum of 146.7 Hz"));
  // 1e-300 Hz printed 300-digit timestamps with exit 0 (issue 15).
  const auto slow = harness("sensors read --sim --sensor rm3100 --samples 2 --rate 1e-300");
  CHECK(slow.exit_code == 2);
  CHECK_THAT(slow.err, Catch::Contains("--rate 1e-300: at least 0.001 Hz"));
  const auto typo = harness("sensors read --sim --sensor rm3100 --sim-config " +
                            tmp.write("typo.toml", "[rm3100]\nseed = 3\nnoise_nt = 1\n"));
  CHECK(typo.exit_code == 2);
  CHECK_THAT(typo.err, Catch::Contains("typo.toml:3: unknown key 'rm3100.noise_nt'"));
  const auto section = harness("sensors read --sim --sensor rm3100 --sim-config " +
                               tmp.write("section.toml", "[cage]\nx = 1\n[rm3010]\nseed = 1\n"));
  CHECK(section.exit_code == 2);
  CHECK_THAT(section.err, Catch::Contains("section.toml:3: unknown key 'rm3010'"));
}

TEST_CASE("sensors read: hardware faults exit 4 with a clear message", "[cli][sensors][faults]") {
  const hh::test::TempDir tmp;
  struct Case {
    const char* config;
    const char* sensor;
    const char* message;
  };
  const Case cases[] = {
      {"[rm3100]\nfault = \"nack\"\n", "rm3100", "no ACK from I2C address 0x20"},
      {"[rm3100]\nfault = \"drdy_never\"\n", "rm3100", "DRDY never set"},
      {"[mmc5983]\nfault = \"drdy_never\"\n", "mmc5983", "Meas_M_Done never set"},
      {"[mmc5983]\nfault = \"bus_stuck\"\n", "mmc5983", "I2C bus stuck: SDA held low"},
      {"[rm3100]\npresent = false\n", "rm3100", "no ACK"},
      {"[mcp2221]\nfault = \"unplugged\"\nfault_after_s = 0.05\n", "rm3100", "unplugged"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const auto r = harness(std::string("sensors read --sim --samples 20 --sensor ") + c.sensor + " --sim-config " +
                           tmp.write("fault" + std::to_string(i++) + ".toml", c.config));
    CHECK(r.exit_code == 4);
    CHECK_THAT(r.err, Catch::Contains("hardware failure") && Catch::Contains(c.message));
  }
  // Wrong chip: an RM3100 read at the MMC5983MA's address is refused before any I/O; at 0x21 nothing answers.
  CHECK(harness("sensors read --sim --sensor rm3100 --address 0x21").exit_code == 4);
}

TEST_CASE("sensors read: saturated and frozen samples are flagged, kept out of the data, exit 4",
          "[cli][sensors][faults]") {
  const hh::test::TempDir tmp;
  const auto sat = harness("sensors read --sim --sensor rm3100 --samples 10 --sim-config " +
                           tmp.write("sat.toml", "[rm3100]\nfault = \"saturation\"\nfault_after_s = 0.05\n"));
  CHECK(sat.exit_code == 4);
  const auto sat_rows = data_rows(sat.out);
  CHECK(sat_rows.size() >= 2);
  CHECK(sat_rows.size() < 10);
  CHECK_THAT(sat.out, Catch::Contains("# saturated: "));
  CHECK_THAT(sat.err, Catch::Contains("saturated: an axis beyond ±800 µT"));

  const auto frozen = harness("sensors read --sim --sensor rm3100 --samples 30 --sim-config " +
                              tmp.write("frozen.toml", "[rm3100]\nfault = \"frozen\"\nfault_after_s = 0.1\n"));
  CHECK(frozen.exit_code == 4);
  const auto rows = data_rows(frozen.out);
  // Rows before the fault are data; every repeated row, including the first of the run, is flagged.
  std::set<std::string> raw_parts;
  for (const auto& row : rows)
    raw_parts.insert(row.substr(row.find(',', row.find(',', row.find(',', row.find(',') + 1) + 1) + 1) + 1));
  CHECK(raw_parts.size() == rows.size());
  CHECK(rows.size() >= 5);
  CHECK(rows.size() <= 9);
  CHECK_THAT(frozen.out, Catch::Contains("# frozen: "));
  CHECK_THAT(frozen.err, Catch::Contains("frozen: output repeating bit for bit"));
}

TEST_CASE("sensors selftest --sim", "[cli][sensors][selftest]") {
  const hh::test::TempDir tmp;
  const auto rm = harness("sensors selftest --sim --sensor rm3100");
  CHECK(rm.exit_code == 0);
  CHECK_THAT(rm.out, Catch::Contains("REVID 0x22") && Catch::Contains("BIST Z LR oscillator: ok") &&
                         Catch::Contains("RM3100 self-test passed"));
  const auto mmc = harness("sensors selftest --sim --sensor mmc5983");
  CHECK(mmc.exit_code == 0);
  CHECK_THAT(mmc.out, Catch::Contains("product ID 0x30") && Catch::Contains("SET/RESET bridge offset"));
  const auto bad = harness("sensors selftest --sim --sensor rm3100 --sim-config " +
                           tmp.write("bist.toml", "[rm3100]\nfault = \"bist_fail\"\n"));
  CHECK(bad.exit_code == 4);
  CHECK_THAT(bad.out, Catch::Contains("FAILED"));
  CHECK_THAT(bad.err, Catch::Contains("RM3100 self-test FAILED"));
}

TEST_CASE("sensors list runs without hardware", "[cli][sensors]") {
  const auto r = harness("sensors list");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("MCP2221A bridges (USB 04d8:00dd):") && Catch::Contains("i2c-dev buses:"));
}

TEST_CASE("sensors read --sim-truth writes the simulator's parameters", "[cli][sensors][truth]") {
  const hh::test::TempDir tmp;
  const std::string truth = tmp.path() + "/truth.json";
  const auto r = harness("sensors read --sim --sensor mmc5983 --samples 2 --sim-truth " + truth);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(hh::read_text_file(truth));
  REQUIRE(j.size() == 2);
  CHECK(j[0]["sensor"] == "rm3100");
  CHECK(j[1]["sensor"] == "mmc5983");
  CHECK(j[1].contains("bridge_offset_uT"));
}

TEST_CASE("End to end: sensors read --sim, then calibrate recovers the simulated truth",
          "[cli][sensors][calibrate]") {
  const hh::test::TempDir tmp;
  for (const std::string sensor : {"rm3100", "mmc5983"}) {
    INFO(sensor);
    const std::string csv = tmp.path() + "/" + sensor + ".csv";
    const std::string truth_file = tmp.path() + "/" + sensor + "-truth.json";
    // 600 samples over one slow sweep of a tumbling 50 uT field. Slow, because the RM3100 converts X, Y, Z
    // one after the other (2.27 ms each): in a field turning at ω the fit absorbs a shear of ±d·ω/2, which
    // at the default tumble (0.63 rad/s) is ±714 ppm; here it is under 40 ppm.
    const std::string config = tmp.write("slow.toml", "[field]\nperiod_s = 600\nturns = 3\n");
    const auto read = harness("sensors read --sim --sim-config " + config + " --sensor " + sensor +
                              (sensor == "mmc5983" ? " --set-reset" : "") + " --samples 600 --rate 1 --csv " + csv +
                              " --sim-truth " + truth_file);
    REQUIRE(read.exit_code == 0);
    const auto cal = harness("calibrate " + csv + " --json");
    REQUIRE(cal.exit_code == 0);
    const auto fit = nlohmann::json::parse(cal.out);
    nlohmann::json truth;
    for (const auto& t : nlohmann::json::parse(hh::read_text_file(truth_file)))
      if (t["sensor"] == sensor) truth = t;
    REQUIRE(truth.is_object());
    Eigen::Matrix3d K, Kc;
    Eigen::Vector3d b, bc;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        K(r, c) = truth["K"][r][c];
        Kc(r, c) = fit["Kc"][r][c];
      }
      b[r] = truth["b_uT"][r];
      bc[r] = fit["bc"][r];
    }
    const double H0 = fit["H0"];
    // The reading is K·B + b with |B| = 50 uT; the fit h = Kc·reading + bc must make Kc·K a rotation
    // scaled by H0/50, and its centre −Kc⁻¹·bc the simulated hard iron b.
    const Eigen::Vector3d centre = -Kc.inverse() * bc;
    for (int a = 0; a < 3; ++a) {
      const double sigma_offset_uT = fit["predicted_sigma_offset_nT"][a].get<double>() * 1e-3;
      CHECK(std::abs(centre[a] - b[a]) <= 5 * sigma_offset_uT);
    }
    const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3d>(Kc * K).singularValues() / (H0 / 50.0);
    double sigma_scale = 0;
    for (int a = 0; a < 3; ++a)
      sigma_scale = std::max(sigma_scale, fit["predicted_sigma_scale_ppm"][a].get<double>() * 1e-6);
    for (int a = 0; a < 3; ++a) CHECK(std::abs(sv[a] - 1.0) <= 5 * sigma_scale);
    // Residual at the noise: per-axis noise and quantisation (a SET/RESET pair averages two conversions).
    const double sigma = truth["noise_uT_rms"][0];
    const double lsb = truth["lsb_uT"][0];
    const double expected = sensor == "mmc5983" ? std::sqrt(sigma * sigma / 2 + lsb * lsb / 24)
                                                : std::sqrt(sigma * sigma + lsb * lsb / 12);
    CHECK(fit["residual_rms_uT"].get<double>() == Approx(expected).epsilon(0.10));
    CHECK(H0 == Approx(50.0).epsilon(0.02));
  }
}
