// SPDX-License-Identifier: MIT
// `harness orbit --tle / --tle-lines` and `--attitude file:PATH` as a user runs them: the real binary.
#include <cmath>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "run_process.hpp"
#include "scenarios/tle.hpp"

using Catch::Matchers::Contains;
using hh::test::run_harness;
using hh::test::TempDir;

namespace {
const std::string kLine1 = "1 99900U 98067ZZ  25213.50000000  .00016717  00000-0  30057-3 0  9995";
const std::string kLine2 = "2 99900  51.6400 120.5000 0005000  90.0000 270.0000 15.50000000512342";

std::vector<std::string> orbit(std::vector<std::string> extra, const std::string& duration_s = "600") {
  std::vector<std::string> argv{"orbit", "--tle-lines", kLine1, kLine2, "--duration-s", duration_s, "--step-s", "60"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return argv;
}
nlohmann::json json_of(const hh::test::ProcessResult& r) {
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  return nlohmann::json::parse(r.out);
}
}  // namespace

TEST_CASE("harness orbit --tle FILE: SGP4 from the file's element set, the samples with the Kepler path's keys",
          "[cli][orbit][tle]") {
  const TempDir tmp;
  const std::string file = tmp.write("iss.tle", "ISS-LIKE\n" + kLine1 + "\n" + kLine2 + "\n");
  const auto text = run_harness({"orbit", "--tle", file, "--duration-s", "600", "--step-s", "60"});
  INFO(text.err);
  REQUIRE(text.exit_code == 0);
  CHECK_THAT(text.out, Contains("orbit: tle satellite=99900 name=\"ISS-LIKE\" epoch=2025-08-01T12:00:00.000Z "
                                "propagator=sgp4 frame=TEME inclination_deg=51.64"));
  CHECK_THAT(text.out, Contains("sampling: start=2025-08-01T12:00:00.000Z duration_s=600 step_s=60 points=11"));

  const auto j = json_of(run_harness({"orbit", "--tle", file, "--duration-s", "600", "--step-s", "60", "--json"}));
  CHECK(j["orbit"]["propagator"] == "sgp4");
  CHECK(j["orbit"]["frame"] == "TEME");
  CHECK(j["orbit"]["tle"]["line2"] == kLine2);
  CHECK(j["orbit"]["satellite_number"] == 99900);
  const auto kepler =
      json_of(run_harness({"orbit", "--altitude-km", "420", "--inclination-deg", "51.64", "--epoch",
                           "2025-08-01T12:00:00Z", "--duration-s", "600", "--step-s", "60", "--json"}));
  CHECK(kepler["orbit"]["propagator"] == "kepler");
  REQUIRE(j["samples"].size() == 11);
  std::vector<std::string> keys, kepler_keys;
  for (const auto& [k, v] : j["samples"][0].items()) keys.push_back(k);
  for (const auto& [k, v] : kepler["samples"][0].items()) kepler_keys.push_back(k);
  CHECK(keys == kepler_keys);
  // An ISS-like orbit: 400-430 km up, within ±51.7° of latitude, |B| of a LEO.
  for (const auto& s : j["samples"]) {
    CHECK(s["height_m"].get<double>() > 390e3);
    CHECK(s["height_m"].get<double>() < 440e3);
    CHECK(std::abs(s["lat_deg"].get<double>()) < 51.7);
    CHECK(s["b_uT"].get<double>() > 18);
    CHECK(s["b_uT"].get<double>() < 60);
  }
  // --tle-lines gives the same samples.
  CHECK(json_of(run_harness(orbit({"--json"})))["samples"] == j["samples"]);
}

TEST_CASE("a malformed TLE exits 2 naming the line and the columns", "[cli][orbit][tle][hostile]") {
  std::string bad_sum = kLine2;
  bad_sum[68] = '7';
  const auto sum = run_harness({"orbit", "--tle-lines", kLine1, bad_sum, "--duration-s", "60", "--step-s", "60"});
  CHECK(sum.exit_code == 2);
  CHECK_THAT(sum.err, Contains("--tle-lines: TLE line 2, column 69: checksum 7 does not match"));

  std::string bad_ecc = kLine2;
  bad_ecc.replace(26, 7, "0.00050");
  bad_ecc[68] = static_cast<char>('0' + hh::scenarios::tle_checksum(bad_ecc));
  const auto ecc = run_harness({"orbit", "--tle-lines", kLine1, bad_ecc, "--duration-s", "60", "--step-s", "60"});
  CHECK(ecc.exit_code == 2);
  CHECK_THAT(ecc.err, Contains("TLE line 2, columns 27-33: eccentricity '0.00050' must be seven digits"));

  const TempDir tmp;
  const std::string file = tmp.write("two.tle", "# two satellites\n" + kLine1 + "\n" + kLine2 + "\n" + kLine1 + "\n");
  const auto two = run_harness({"orbit", "--tle", file, "--duration-s", "60", "--step-s", "60"});
  CHECK(two.exit_code == 2);
  CHECK_THAT(two.err, Contains(file + ":4: more than one element set"));
  const auto missing =
      run_harness({"orbit", "--tle", tmp.path() + "/none.tle", "--duration-s", "60", "--step-s", "60"});
  CHECK(missing.exit_code == 2);

  // Kepler options do not mix with a TLE, and a Kepler orbit still needs its own.
  const auto mixed = run_harness(orbit({"--inclination-deg", "97"}));
  CHECK(mixed.exit_code == 2);
  CHECK_THAT(mixed.err, Contains("--inclination-deg does not apply with a TLE"));
  const auto mixed_epoch = run_harness(orbit({"--epoch", "2025-01-01"}));
  CHECK(mixed_epoch.exit_code == 2);
  const auto no_orbit = run_harness({"orbit", "--duration-s", "60", "--step-s", "60"});
  CHECK(no_orbit.exit_code == 2);
  CHECK_THAT(no_orbit.err, Contains("--altitude-km"));
}

TEST_CASE("an SGP4 error inside the span exits 2 naming the sample's time and the error", "[cli][orbit][tle]") {
  // SGP4-VER's MINOTAUR R/B: decayed 55 min after its epoch.
  const auto r =
      run_harness({"orbit", "--tle-lines", "1 28872U 05037B   05333.02012661  .25992681  00000-0  24476-3 0  1534",
                   "2 28872  96.4736 157.9986 0303955 244.0492 110.6523 16.46015938 10708", "--duration-s", "3600",
                   "--step-s", "300", "--allow-extrapolation"});
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("orbit at t = 3300 s (2005-11-29T01:23:58.939Z): SGP4 error 6 at 55 min from the TLE "
                             "epoch: the radius is below one Earth radius: the satellite has decayed"));
}

TEST_CASE("harness orbit --attitude file:PATH replays a quaternion history; outside it or malformed, exit 2",
          "[cli][orbit][attitude]") {
  const TempDir tmp;
  // 90° about z, constant: body x = ECI y, body y = −ECI x.
  const double h = std::sqrt(0.5);
  const std::string adcs = tmp.write("adcs.csv", "# ADCS simulation export\nt_s,qw,qx,qy,qz\n0," + std::to_string(h) +
                                                     ",0,0," + std::to_string(h) + "\n600," + std::to_string(h) +
                                                     ",0,0," + std::to_string(h) + "\n");
  const auto inertial = json_of(run_harness(orbit({"--attitude", "inertial", "--json"})));
  const auto file = json_of(run_harness(orbit({"--attitude", "file:" + adcs, "--json"})));
  CHECK(file["attitude"]["mode"] == "file");
  CHECK(file["attitude"]["rows"] == 2);
  REQUIRE(file["samples"].size() == inertial["samples"].size());
  for (std::size_t i = 0; i < file["samples"].size(); ++i) {
    const auto& a = inertial["samples"][i];
    const auto& b = file["samples"][i];
    CHECK(b["bx_uT"].get<double>() == Approx(a["by_uT"].get<double>()).margin(1e-5));
    CHECK(b["by_uT"].get<double>() == Approx(-a["bx_uT"].get<double>()).margin(1e-5));
    CHECK(b["bz_uT"].get<double>() == Approx(a["bz_uT"].get<double>()).margin(1e-9));
  }

  const auto past = run_harness(orbit({"--attitude", "file:" + adcs}, "900"));
  CHECK(past.exit_code == 2);
  CHECK_THAT(past.err, Contains("the orbit's sample at t = 660 s (2025-08-01T12:11:00.000Z) is outside the file's "
                                "span, t_s 0 to 600 s"));
  const std::string broken = tmp.write("broken.csv", "t_s,qw,qx,qy,qz\n0,1,0,0,0\n10,1,0,0\n");
  const auto bad = run_harness(orbit({"--attitude", "file:" + broken}));
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.err, Contains(broken + ":3: 4 fields, at least 5 expected"));
  CHECK(run_harness(orbit({"--attitude", "file:"})).exit_code == 2);
  CHECK(run_harness(orbit({"--attitude", "file"})).exit_code == 2);
  CHECK(run_harness(orbit({"--attitude", "file:" + tmp.path() + "/none.csv"})).exit_code == 2);
}

TEST_CASE("harness orbit --polar-motion-arcsec moves the ground track by metres, and is bounded",
          "[cli][orbit][tle]") {
  const auto plain = json_of(run_harness(orbit({"--json"})));
  const auto moved = json_of(run_harness(orbit({"--polar-motion-arcsec", "0.3,0.4", "--json"})));
  CHECK(moved["orbit"]["polar_motion_arcsec"] == nlohmann::json::array({0.3, 0.4}));
  double max_shift_m = 0;
  for (std::size_t i = 0; i < plain["samples"].size(); ++i) {
    const double dlat = moved["samples"][i]["lat_deg"].get<double>() - plain["samples"][i]["lat_deg"].get<double>();
    const double dlon = moved["samples"][i]["lon_deg"].get<double>() - plain["samples"][i]["lon_deg"].get<double>();
    const double cos_lat = std::cos(plain["samples"][i]["lat_deg"].get<double>() * M_PI / 180);
    max_shift_m = std::max(max_shift_m, std::hypot(dlat, dlon * cos_lat) * 111.2e3);
  }
  // 0.5″ of pole offset is at most 0.5″ of arc at the sub-satellite point: ≤ 16 m, and more than 1 m.
  CHECK(max_shift_m > 1);
  CHECK(max_shift_m < 16);
  const auto big = run_harness(orbit({"--polar-motion-arcsec", "3,0"}));
  CHECK(big.exit_code == 2);
  CHECK_THAT(big.err, Contains("polar motion"));
}
