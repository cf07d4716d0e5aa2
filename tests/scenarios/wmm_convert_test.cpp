// SPDX-License-Identifier: MIT
// The committed data/magnetic/wmm2025.wmm(.cof) must be exactly what tools/wmm_convert makes from the
// committed data/wmm-2025.json, so the figures in the repository are reproducible from their named source.
#include <cmath>
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>

#include "common/file_text.hpp"
#include "run_process.hpp"
#include "scenarios/magnetic_field_model.hpp"

using Catch::Matchers::Contains;
using hh::test::run_process;
using hh::test::TempDir;
namespace fs = std::filesystem;

namespace {
const fs::path source = HARNESS_SOURCE_DIR;

hh::test::ProcessResult convert(const fs::path& json, const fs::path& out_dir, const std::string& name = "wmm2025") {
  return run_process({WMM_CONVERT_BIN_PATH, "--json", json.string(), "--name", name, "--out-dir", out_dir.string()});
}

// The JSON with its first occurrence of `from` replaced by `to`.
std::string edited_json(const std::string& from, const std::string& to) {
  std::string text = hh::read_text_file(source / "data" / "wmm-2025.json");
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}
}  // namespace

TEST_CASE("wmm_convert reproduces the committed model files byte for byte", "[convert]") {
  TempDir tmp;
  const fs::path out = tmp.path();
  const auto r = convert(source / "data" / "wmm-2025.json", out);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::string cof = hh::read_text_file(out / "wmm2025.wmm.cof");
  CHECK(cof == hh::read_text_file(source / "data" / "magnetic" / "wmm2025.wmm.cof"));
  CHECK(hh::read_text_file(out / "wmm2025.wmm") == hh::read_text_file(source / "data" / "magnetic" / "wmm2025.wmm"));
  // 8-byte ID + 2 sets of (2 int32 + (91 + 78) doubles) for degree and order 12.
  CHECK(cof.size() == 2728);
  CHECK(cof.substr(0, 8) == "WMM2025A");
}

TEST_CASE("a changed coefficient changes the output, and GeographicLib reads it", "[convert]") {
  TempDir tmp;
  const fs::path out = tmp.path();
  // g(1,0) is the first non-zero main-field value; change it by 0.1 nT.
  const auto r = convert(tmp.write("wmm-2025.json", edited_json("-29351.8", "-29351.9")), out, "edited");
  REQUIRE(r.exit_code == 0);
  CHECK(hh::read_text_file(out / "edited.wmm.cof") !=
        hh::read_text_file(source / "data" / "magnetic" / "wmm2025.wmm.cof"));
  const auto edited = hh::scenarios::MagneticFieldModel::open("edited", out);
  const auto bundled = hh::scenarios::MagneticFieldModel::open("wmm2025");
  // At the epoch on the equator the axial dipole term adds -g10·(a/r)³ to the north component.
  const double north_change =
      edited.field_ned_nT(0, 0, 0, 2025.0).north_nT - bundled.field_ned_nT(0, 0, 0, 2025.0).north_nT;
  CHECK(north_change == Approx(0.1 * std::pow(6371200.0 / 6378137.0, 3)).epsilon(1e-6));
}

TEST_CASE("wmm_convert refuses malformed input with exit 2 and a message", "[convert]") {
  TempDir tmp;
  const fs::path out = fs::path(tmp.path()) / "out";
  fs::create_directory(out);
  auto check_refused = [&](const std::string& json, const std::string& message) {
    const auto r = convert(tmp.write("bad.json", json), out);
    INFO(r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Contains(message));
    CHECK_FALSE(fs::exists(out / "wmm2025.wmm.cof"));
  };
  check_refused("{ \"main_field_coeff_g\": [", "not valid JSON");
  check_refused(edited_json("\"n_max\": 12", "\"n_max\": \"twelve\""), "'n_max' must be an integer");
  // The degree-0 term must be zero.
  check_refused(edited_json("\"main_field_coeff_g\": [\n    0,", "\"main_field_coeff_g\": [\n    5,"),
                "'main_field_coeff_g'[0] (degree 0) must be 0");
  // h(1,0) at k = 1 must be zero: a shifted index layout shows up here.
  check_refused(edited_json("\"main_field_coeff_h\": [\n    0,\n    0,", "\"main_field_coeff_h\": [\n    0,\n    7,"),
                "for n = 1, m = 0 must be 0");
  check_refused(edited_json("\"secular_var_coeff_g\"", "\"renamed\""), "'secular_var_coeff_g' must be an array");

  const auto missing_dir = convert(source / "data" / "wmm-2025.json", out / "nowhere");
  CHECK(missing_dir.exit_code == 2);
  CHECK_THAT(missing_dir.err, Contains("not a directory"));
  CHECK(run_process({WMM_CONVERT_BIN_PATH, "--json", "x.json"}).exit_code == 2);
}
