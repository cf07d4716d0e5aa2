// SPDX-License-Identifier: MIT
// The one reader of calibration files (calib_io/calibration_file.hpp): the model a file names, parsed once.
#include "calib_io/calibration_file.hpp"

#include <catch2/catch.hpp>

#include "calib/calibrate.hpp"
#include "calib_io/c_header.hpp"
#include "calib_io/calibration_json.hpp"
#include "common/errors.hpp"
#include "run_process.hpp"
#include "synthetic.hpp"

using Catch::Matchers::Contains;
using hh::test::TempDir;

namespace {
const char* kIdentity = R"("Kc": [[1,0,0],[0,1,0],[0,0,1]], "bc": [0,0,0])";
}  // namespace

TEST_CASE("a calibration file's model is one of the model vocabulary, or none", "[calib_io][vocabulary]") {
  const TempDir dir;
  const auto load = [&](const std::string& text) {
    return hh::calib_io::load_calibration(dir.write("cal.json", text), "", "");
  };
  CHECK(load(std::string("{") + kIdentity + R"(, "model": "auto"})").model == hh::Model::automatic);
  CHECK(load(std::string("{") + kIdentity + R"(, "model": "vector"})").model == hh::Model::vector);
  // A bare {Kc, bc} names no model, and an export of one writes "?": both read back as none.
  const auto bare = load(std::string("{") + kIdentity + "}");
  CHECK_FALSE(bare.model);
  CHECK(std::string(bare.model_text()) == "?");
  CHECK(hh::calib_io::export_json(bare, "2026-01-01T00:00:00Z")["model"] == "?");
  CHECK_FALSE(load(std::string("{") + kIdentity + R"(, "model": "?"})").model);
  // Any other name is refused, naming the file and the key.
  CHECK_THROWS_AS(load(std::string("{") + kIdentity + R"(, "model": "ellipsoid"})"), hh::InputError);
  CHECK_THROWS_WITH(load(std::string("{") + kIdentity + R"(, "model": "ellipsoid"})"),
                    Contains("cal.json: key 'model'") && Contains("unknown model 'ellipsoid'"));
}

TEST_CASE("calibrate fits the ellipsoid models only", "[calib][vocabulary]") {
  using namespace hh::calib;
  const Samples raw = test::make_raw(test::uniform_directions(200, 1), test::cross_coupled_truth(), 2);
  for (const Model m : {hh::Model::vector, hh::Model::known_magnitude})
    CHECK_THROWS_AS(calibrate(raw, test::with_model(m)), std::invalid_argument);
  CHECK_NOTHROW(calibrate(raw, test::with_model(hh::Model::automatic)));
}
