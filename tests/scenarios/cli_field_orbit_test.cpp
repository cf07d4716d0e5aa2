// SPDX-License-Identifier: MIT
// `harness field` and `harness orbit` as a user runs them: the real binary, its output and exit codes.
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "common/file_text.hpp"
#include "run_process.hpp"

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using hh::test::run_process;
using hh::test::TempDir;
namespace fs = std::filesystem;

namespace {
std::vector<std::string> words(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// harness with space-separated arguments (none of them contains a space).
hh::test::ProcessResult harness(const std::string& args) { return hh::test::run_harness(words(args)); }

// harness with GEOGRAPHICLIB_MAGNETIC_PATH removed from the environment, or set to `magnetic_path`.
hh::test::ProcessResult harness_env(const std::string& magnetic_path, std::vector<std::string> args) {
  std::vector<std::string> argv{"/usr/bin/env", "-u", "GEOGRAPHICLIB_MAGNETIC_PATH"};
  if (!magnetic_path.empty()) argv.push_back("GEOGRAPHICLIB_MAGNETIC_PATH=" + magnetic_path);
  argv.push_back(HARNESS_BIN_PATH);
  argv.insert(argv.end(), args.begin(), args.end());
  return run_process(argv);
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}
}  // namespace

TEST_CASE("harness field --json prints exactly the documented keys", "[cli][field]") {
  const auto r = harness("field --lat -34.92 --lon -57.95 --time 2025-08-01 --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::ordered_json::parse(r.out);
  std::vector<std::string> keys;
  for (const auto& item : j.items()) keys.push_back(item.key());
  CHECK(keys == std::vector<std::string>{"model", "time_decimal_year", "lat_deg", "lon_deg", "height_m", "north_nT",
                                         "east_nT", "down_nT", "horizontal_nT", "total_nT", "inclination_deg",
                                         "declination_deg", "north_nT_per_year", "east_nT_per_year",
                                         "down_nT_per_year", "total_nT_per_year"});
  // La Plata on 2025-08-01: figures of the independent JavaScript WMM (see magnetic_field_model_test.cpp).
  CHECK(j["model"] == "wmm2025");
  CHECK(j["time_decimal_year"].get<double>() == Approx(2025.0 + 212.0 / 365.0).epsilon(1e-15));
  CHECK(j["height_m"].get<double>() == 0);
  CHECK(j["north_nT"].get<double>() == Approx(16617.18867032479).epsilon(0).margin(1e-3));
  CHECK(j["east_nT"].get<double>() == Approx(-3007.414236931833).epsilon(0).margin(1e-3));
  CHECK(j["down_nT"].get<double>() == Approx(-15036.81527696054).epsilon(0).margin(1e-3));
  CHECK(j["total_nT"].get<double>() == Approx(22611.530540215645).epsilon(0).margin(1e-3));
  CHECK(j["inclination_deg"].get<double>() == Approx(-41.68282572938948).epsilon(0).margin(1e-6));
  CHECK(j["declination_deg"].get<double>() == Approx(-10.258470408670986).epsilon(0).margin(1e-6));
  // Rates: GeographicLib's MagneticField -r for the same point prints -81.51, -25.90, -38.07, -31.14 nT/yr.
  CHECK(j["north_nT_per_year"].get<double>() == Approx(-81.51).epsilon(0).margin(0.005));
  CHECK(j["total_nT_per_year"].get<double>() == Approx(-31.14).epsilon(0).margin(0.005));
}

TEST_CASE("harness field prints a readable table by default", "[cli][field]") {
  const auto r = harness("field --lat -34.92 --lon -57.95 --height 25 --time 2025-08-01T12:00:00Z");
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Contains("wmm2025 (World Magnetic Model 2025)"));
  CHECK_THAT(r.out, Contains("2025-08-01T12:00:00.000Z"));
  CHECK_THAT(r.out, Contains("total (F)"));
  CHECK_THAT(r.out, Contains("inclination (I)"));
  CHECK_THAT(r.out, Contains("height 25.0 m"));
}

TEST_CASE("harness field refuses every bad value with exit 2 and names it", "[cli][field]") {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--lat 90.5 --lon 0", "latitude 90.5"},
      {"--lat -91 --lon 0", "latitude -91"},
      {"--lat nan --lon 0", "latitude nan"},
      {"--lat 0 --lon 360.1", "longitude 360.1"},
      {"--lat 0 --lon -180.5", "longitude -180.5"},
      {"--lat 0 --lon 0 --height 850001", "height 850001 m"},
      {"--lat 0 --lon 0 --height -1001", "height -1001 m"},
      {"--lat 0 --lon 0 --time 2030.5", "outside the validity of model wmm2025, 2025 to 2030"},
      {"--lat 0 --lon 0 --time 2024-12-31", "outside the validity"},
      {"--lat 0 --lon 0 --time 2025-13-01", "time '2025-13-01'"},
      {"--lat 0 --lon 0 --time yesterday", "time 'yesterday'"},
      {"--lat 0 --lon 0 --model igrf14", "unknown magnetic model 'igrf14'"},
      {"--lat 0 --lon 0 --model-dir /nonexistent/dir", "'/nonexistent/dir' does not exist"},
      {"--lat abc --lon 0", "--lat"},
      {"--lon 0", "--lat"},
  };
  for (const auto& [args, message] : cases) {
    INFO(args);
    const auto r = harness("field " + args);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Contains(message));
  }
  // The unknown-model message lists the models that were found.
  CHECK_THAT(harness("field --lat 0 --lon 0 --model igrf14").err, Contains("models found: wmm2025 ("));
}

TEST_CASE("allow-extrapolation evaluates outside the validity, with a warning", "[cli][field]") {
  const auto r = harness("field --lat 0 --lon 0 --time 2031 --height 900000 --allow-extrapolation --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.err, Contains("warning: time 2031"));
  CHECK_THAT(r.err, Contains("warning: height 900000"));
  CHECK(nlohmann::json::parse(r.out)["total_nT"].get<double>() > 10000);
}

TEST_CASE("other models are found with --model-dir and GEOGRAPHICLIB_MAGNETIC_PATH", "[cli][field]") {
  TempDir tmp;
  const fs::path dir = tmp.path();
  const fs::path models = fs::path(HARNESS_SOURCE_DIR) / "data" / "magnetic";
  fs::copy_file(models / "wmm2025.wmm", dir / "othermodel.wmm");
  fs::copy_file(models / "wmm2025.wmm.cof", dir / "othermodel.wmm.cof");
  const auto query = words("field --lat 10 --lon 20 --time 2026.5 --json --model othermodel");

  auto with_dir_args = query;
  with_dir_args.insert(with_dir_args.end(), {"--model-dir", dir.string()});
  const auto with_dir = harness_env("", with_dir_args);
  REQUIRE(with_dir.exit_code == 0);
  CHECK(nlohmann::json::parse(with_dir.out)["model"] == "othermodel");

  const auto with_env = harness_env(dir.string(), query);
  INFO(with_env.err);
  REQUIRE(with_env.exit_code == 0);
  CHECK(nlohmann::json::parse(with_env.out)["total_nT"] == nlohmann::json::parse(with_dir.out)["total_nT"]);

  const auto without = harness_env("", query);
  CHECK(without.exit_code == 2);
  CHECK_THAT(without.err, Contains("unknown magnetic model 'othermodel'"));
}

TEST_CASE("harness orbit --csv writes '# ' header lines and the documented columns", "[cli][orbit]") {
  TempDir tmp;
  const fs::path csv = fs::path(tmp.path()) / "orbit.csv";
  auto args = words(
      "orbit --altitude-km 500 --inclination-deg 97.4 --epoch 2025-08-01T00:00:00Z "
      "--duration-s 5700 --step-s 10 --playback-step-s 1 --attitude nadir --csv");
  args.push_back(csv.string());
  const auto r = hh::test::run_harness(args);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Contains("|B| "));
  const auto lines = lines_of(hh::read_text_file(csv));
  std::size_t header = 0;
  while (header < lines.size() && lines[header].rfind("# ", 0) == 0) ++header;
  REQUIRE(header >= 4);
  const std::string comments = hh::read_text_file(csv).substr(0, hh::read_text_file(csv).find("\nt_s"));
  CHECK_THAT(comments, Contains("inclination_deg=97.4"));
  CHECK_THAT(comments, Contains("model: wmm2025"));
  CHECK_THAT(comments, Contains("time_compression=10"));
  CHECK_THAT(comments, Contains("attitude: nadir"));
  REQUIRE(lines.size() == header + 1 + 571);
  CHECK(lines[header] == "t_s,utc,lat_deg,lon_deg,height_m,bx_uT,by_uT,bz_uT,b_uT");
  CHECK_THAT(lines[header + 1], StartsWith("0,2025-08-01T00:00:00.000Z,0.000000,"));
  CHECK_THAT(lines.back(), StartsWith("5700,2025-08-01T01:35:00.000Z,"));
  // b_uT is the norm of the three components written before it (to the printed rounding).
  double bx = 0, by = 0, bz = 0, b = 0;
  std::string row = lines[header + 100];
  for (int skip = 0; skip < 5; ++skip) row = row.substr(row.find(',') + 1);
  REQUIRE(std::sscanf(row.c_str(), "%lf,%lf,%lf,%lf", &bx, &by, &bz, &b) == 4);
  CHECK(std::sqrt(bx * bx + by * by + bz * bz) == Approx(b).epsilon(0).margin(2e-5));
  CHECK(b > 18);
  CHECK(b < 52);
}

TEST_CASE("harness orbit --json holds the orbit, model, sampling and samples", "[cli][orbit]") {
  const auto r = harness(
      "orbit --semi-major-axis-km 7000 --eccentricity 0.01 --inclination-deg 51.6 --raan-deg 10 "
      "--arg-perigee-deg 20 --mean-anomaly-deg 30 --epoch 2026-01-01 --start 2026-01-01T01:00:00Z "
      "--j2 --duration-s 100 --step-s 20 --attitude tumble --quaternion 1,0,0,0 "
      "--rate-deg-s -1,2,3 --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["orbit"]["semi_major_axis_m"] == 7000e3);
  CHECK(j["orbit"]["j2_secular"] == true);
  CHECK(j["orbit"]["epoch_utc"] == "2026-01-01T00:00:00.000Z");
  CHECK(j["attitude"]["mode"] == "tumble");
  CHECK(j["attitude"]["body_rate_deg_s"] == nlohmann::json::array({-1.0, 2.0, 3.0}));
  CHECK(j["model"]["name"] == "wmm2025");
  CHECK(j["model"]["max_height_m"] == 850000.0);
  CHECK(j["sampling"]["start_utc"] == "2026-01-01T01:00:00.000Z");
  CHECK(j["sampling"]["points"] == 6);
  CHECK(j["sampling"]["playback_step_s"] == 20.0);
  REQUIRE(j["samples"].size() == 6);
  std::vector<std::string> keys;
  for (const auto& item : j["samples"][0].items()) keys.push_back(item.key());
  std::sort(keys.begin(), keys.end());
  CHECK(keys ==
        std::vector<std::string>{"b_uT", "bx_uT", "by_uT", "bz_uT", "height_m", "lat_deg", "lon_deg", "t_s", "utc"});
  CHECK(j["samples"][5]["t_s"] == 100.0);
  CHECK(j["samples"][5]["utc"] == "2026-01-01T01:01:40.000Z");
}

TEST_CASE("harness orbit refuses bad elements and sampling with exit 2", "[cli][orbit]") {
  const std::string ok = "--inclination-deg 97.4 --epoch 2025-08-01 --duration-s 600 --step-s 10";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--altitude-km 500 --eccentricity -0.1 " + ok, "eccentricity -0.1"},
      {"--altitude-km 500 --eccentricity 1 " + ok, "eccentricity 1 must be in [0, 1)"},
      {"--altitude-km 500 --eccentricity 1.5 " + ok, "eccentricity 1.5"},
      {"--semi-major-axis-km 7000 --eccentricity 0.1 " + ok, "below the surface"},
      {"--altitude-km -100 " + ok, "below the surface"},
      {"--altitude-km 500 --inclination-deg 97.4 --epoch 2025-08-01 --duration-s 600 --step-s 0", "step 0 s"},
      {"--altitude-km 500 --inclination-deg 97.4 --epoch 2025-08-01 --duration-s 600 --step-s -10", "step -10 s"},
      {"--altitude-km 500 --playback-step-s 0 " + ok, "playback step 0 s"},
      {"--altitude-km 500 --inclination-deg 97.4 --epoch 2025-08-01 --duration-s -1 --step-s 10", "duration -1 s"},
      {"--altitude-km 500 --inclination-deg 181 --epoch 2025-08-01 --duration-s 600 --step-s 10", "inclination 181"},
      {"--altitude-km 500 --semi-major-axis-km 7000 " + ok, "exactly one of --altitude-km and --semi-major-axis-km"},
      {ok, "exactly one of --altitude-km and --semi-major-axis-km"},
      {"--altitude-km 500 --attitude spinning " + ok, "--attitude"},
      {"--altitude-km 500 --attitude tumble " + ok, "--attitude tumble needs --rate-deg-s"},
      {"--altitude-km 500 --attitude tumble --rate-deg-s 1,2 " + ok, "--rate-deg-s"},
      {"--altitude-km 500 --attitude tumble --rate-deg-s 1,2,3 --quaternion 2,0,0,0 " + ok, "norm 2"},
      {"--altitude-km 500 --inclination-deg 97.4 --epoch 2025-08-32 --duration-s 600 --step-s 10",
       "time '2025-08-32'"},
      {"--altitude-km 900 " + ok, "height"},
      {"--altitude-km 500 --inclination-deg 97.4 --epoch 2031-01-01 --duration-s 600 --step-s 10",
       "outside the validity of model wmm2025"},
      {"--altitude-km 500 --model nosuchmodel " + ok, "unknown magnetic model 'nosuchmodel'"},
  };
  for (const auto& [args, message] : cases) {
    INFO(args);
    const auto r = harness("orbit " + args);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Contains(message));
  }
  const auto extrapolated = harness("orbit --altitude-km 900 --allow-extrapolation " + ok + " --json");
  CHECK(extrapolated.exit_code == 0);
  CHECK_THAT(extrapolated.err, Contains("warning: height"));
}

TEST_CASE("the help of field and orbit documents every option", "[cli]") {
  const auto field = harness("field --help");
  CHECK(field.exit_code == 0);
  for (const char* option :
       {"--lat", "--lon", "--height", "--time", "--model", "--model-dir", "--allow-extrapolation", "--json"})
    CHECK_THAT(field.out, Contains(option));
  const auto orbit = harness("orbit --help");
  CHECK(orbit.exit_code == 0);
  for (const char* option :
       {"--altitude-km", "--semi-major-axis-km", "--eccentricity", "--inclination-deg", "--raan-deg",
        "--arg-perigee-deg", "--mean-anomaly-deg", "--epoch", "--start", "--j2", "--duration-s", "--step-s",
        "--playback-step-s", "--attitude", "--quaternion", "--rate-deg-s", "--csv", "--json"})
    CHECK_THAT(orbit.out, Contains(option));
}

TEST_CASE("after cmake --install the harness finds its bundled model", "[cli][install]") {
  TempDir tmp;
  const fs::path prefix = tmp.path();
  const auto install =
      run_process({HARNESS_CMAKE_COMMAND, "--install", HARNESS_BUILD_DIR, "--prefix", prefix.string()});
  INFO(install.out << install.err);
  REQUIRE(install.exit_code == 0);
  const fs::path installed_models = prefix / "share" / "helmholtz-harness" / "magnetic";
  CHECK(fs::exists(installed_models / "wmm2025.wmm"));
  CHECK(fs::exists(installed_models / "wmm2025.wmm.cof"));
  const auto r =
      run_process({"/usr/bin/env", "-u", "GEOGRAPHICLIB_MAGNETIC_PATH", (prefix / "bin" / "harness").string(),
                   "field", "--lat", "-34.92", "--lon", "-57.95", "--time", "2025-08-01"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Contains(installed_models.string()));
  CHECK_THAT(r.out, Contains("22611.5 nT"));
}

TEST_CASE("values that gave NaN or garbage with exit 0 are refused with exit 2", "[cli][field][orbit][hostile]") {
  // Issue 15: the centre of the Earth (NaN field), a 1e300 deg/s tumble (NaN samples, a summary claiming a
  // range), an empty --time (silently "now").
  const auto centre = harness("field --lat 0 --lon 0 --height -6378137 --time 2025.5 --allow-extrapolation");
  CHECK(centre.exit_code == 2);
  CHECK_THAT(centre.err, Contains("height -6.37814e+06 m is outside"));
  CHECK(centre.out.find("nan") == std::string::npos);
  const auto far = harness("field --lat 0 --lon 0 --time 9025.5 --allow-extrapolation");
  CHECK(far.exit_code == 2);
  const auto empty_time = hh::test::run_harness({"field", "--lat", "0", "--lon", "0", "--time", ""});
  CHECK(empty_time.exit_code == 2);
  CHECK_THAT(empty_time.err, Contains("--time: an empty value"));  // refused for every option (issue 24)
  const auto tumble = harness(
      "orbit --altitude-km 500 --inclination-deg 97 --epoch 2025.5 --duration-s 60 --step-s 10 --attitude tumble "
      "--rate-deg-s 1e300,0,0");
  CHECK(tumble.exit_code == 2);
  CHECK_THAT(tumble.err, Contains("body rate [1e+300, 0, 0] deg/s"));
  CHECK(tumble.out.find("nan") == std::string::npos);
}

TEST_CASE("orbit refuses an empty --epoch or --start instead of meaning now", "[cli][orbit][hostile]") {
  // Issue 15: as field --time "" already is. Left out, both keep their defaults (now, the epoch).
  const std::vector<std::string> base{"orbit", "--altitude-km", "500", "--inclination-deg", "97", "--duration-s",
                                      "60",    "--step-s",      "10"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    return hh::test::run_harness(args);
  };
  const auto epoch = with({"--epoch", ""});
  CHECK(epoch.exit_code == 2);
  CHECK_THAT(epoch.err, Contains("--epoch: an empty value"));
  const auto start = with({"--epoch", "2025.5", "--start", ""});
  CHECK(start.exit_code == 2);
  CHECK_THAT(start.err, Contains("--start: an empty value"));
  CHECK(with({"--epoch", "2025.5"}).exit_code == 0);
  CHECK(with({}).exit_code == 0);
}

TEST_CASE("orbit --json is streamed and is still one JSON document, sample by sample", "[cli][orbit][hostile]") {
  const auto r =
      harness("orbit --altitude-km 500 --inclination-deg 97 --epoch 2025.5 --duration-s 600 --step-s 10 --json");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::ordered_json::parse(r.out);  // keys in the order printed
  REQUIRE(j["samples"].size() == 61);
  CHECK(j["sampling"]["points"] == 61);
  CHECK(j["samples"][60]["t_s"] == 600.0);
  // The text is what dumping the whole document would give (indent 1), so nothing downstream notices.
  CHECK(r.out == j.dump(1) + "\n");
  // Streamed, memory does not grow with the points: 150 000 of them within 150 MB of address space (a DOM of
  // them needs over 200 MB and ends in std::bad_alloc, exit 1; the text goes to /dev/null, not to this test).
  // Not under AddressSanitizer, whose shadow memory alone reserves terabytes of address space.
#if defined(__SANITIZE_ADDRESS__)
  return;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
  return;
#endif
#endif
  const auto big = hh::test::run_process(
      {"/bin/sh", "-c", "ulimit -v 150000; exec \"$0\" \"$@\" >/dev/null", HARNESS_BIN_PATH, "orbit", "--altitude-km",
       "500", "--inclination-deg", "97", "--epoch", "2025.5", "--duration-s", "150000", "--step-s", "1", "--json"});
  INFO(big.err);
  CHECK(big.exit_code == 0);
}
