// SPDX-License-Identifier: MIT
#include "scenarios/magnetic_field_model.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <catch2/catch.hpp>

#include "common/errors.hpp"
#include "run_process.hpp"
#include "scenarios/model_time.hpp"

using namespace hh::scenarios;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

const fs::path source_models = fs::path(HARNESS_SOURCE_DIR) / "data" / "magnetic";

// Copies the bundled wmm2025 files into `dir` as model `name`.
void copy_model(const fs::path& dir, const std::string& name) {
  fs::copy_file(source_models / "wmm2025.wmm", dir / (name + ".wmm"));
  fs::copy_file(source_models / "wmm2025.wmm.cof", dir / (name + ".wmm.cof"));
}

// Sets an environment variable for the scope of a test.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_.empty())
      unsetenv(name_);
    else
      setenv(name_, old_.c_str(), 1);
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::string old_;
};

}  // namespace

// NOAA's official WMM2025 test values (public domain): NOAA NCEI / BGS, "The US/UK World Magnetic Model
// for 2025-2030", test-value table, as distributed with NOAA's WMM2025 software (WMM2025_TEST_VALUES.txt).
// Date (decimal year), height above WGS84 (km), geodetic lat, lon (deg); X, Y, Z, H, F (nT); I, D (deg);
// rates Xdot, Ydot, Zdot, Hdot, Fdot (nT/yr), Idot, Ddot (deg/yr). Printed to 0.1 nT and 0.01 deg.
TEST_CASE("bundled WMM2025 reproduces NOAA's official test values to their printed rounding", "[field][noaa]") {
  struct Row {
    double year, h_km, lat, lon, x, y, z, h, f, i, d, xdot, ydot, zdot, hdot, fdot, idot, ddot;
  };
  const Row rows[] = {
      {2025.0, 0, 80, 0, 6521.6, 145.9, 54791.5, 6523.2, 55178.5, 83.21, 1.28, -8.3, 59.5, 31.1, -7.0, 30.1, 0.01,
       0.52},
      {2025.0, 0, 0, 120, 39677.8, -109.6, -10580.2, 39677.9, 41064.3, -14.93, -0.16, 9.5, -23.1, 79.4, 9.6, -11.2,
       0.11, -0.03},
      {2025.0, 0, -80, 240, 6117.5, 15751.9, -52022.5, 16898.1, 54698.2, -72.00, 68.78, 33.3, -8.6, 95.5, 4.0, -89.6,
       0.03, -0.12},
      {2025.0, 100, 80, 0, 6216.0, 92.4, 52598.8, 6216.7, 52964.9, 83.26, 0.85, -7.7, 56.5, 28.7, -6.9, 27.6, 0.01,
       0.52},
      {2025.0, 100, 0, 120, 37688.6, -96.2, -10152.1, 37688.7, 39032.1, -15.08, -0.15, 9.2, -21.0, 72.9, 9.2, -10.0,
       0.11, -0.03},
      {2025.0, 100, -80, 240, 5907.6, 14780.3, -49540.7, 15917.1, 52035.0, -72.19, 68.21, 30.6, -8.0, 89.2, 3.9,
       -83.8, 0.03, -0.11},
      {2027.5, 0, 80, 0, 6500.8, 294.5, 54869.4, 6507.5, 55253.9, 83.24, 2.59, -8.3, 59.5, 31.1, -5.6, 30.3, 0.01,
       0.53},
      {2027.5, 0, 0, 120, 39701.6, -167.4, -10381.8, 39702.0, 41036.9, -14.65, -0.24, 9.5, -23.1, 79.4, 9.6, -10.7,
       0.11, -0.03},
      {2027.5, 0, -80, 240, 6200.7, 15730.3, -51783.7, 16908.3, 54474.2, -71.92, 68.49, 33.3, -8.6, 95.5, 4.2, -89.5,
       0.04, -0.12},
      {2027.5, 100, 80, 0, 6196.7, 233.8, 52670.5, 6201.1, 53034.3, 83.29, 2.16, -7.7, 56.5, 28.7, -5.6, 27.8, 0.01,
       0.52},
      {2027.5, 100, 0, 120, 37711.5, -148.7, -9969.8, 37711.8, 39007.4, -14.81, -0.23, 9.2, -21.0, 72.9, 9.3, -9.7,
       0.11, -0.03},
      {2027.5, 100, -80, 240, 5984.0, 14760.1, -49317.7, 15927.0, 51825.7, -72.10, 67.93, 30.6, -8.0, 89.2, 4.0,
       -83.7, 0.03, -0.11},
  };
  const MagneticFieldModel model = MagneticFieldModel::open("wmm2025", source_models);
  // A value printed to 0.1 lies within 0.05 of the exact one (plus a hair for the binary representation).
  const double nT = 0.05 + 1e-9, deg = 0.005 + 1e-9;
  for (const Row& r : rows) {
    INFO("year " << r.year << " h " << r.h_km << " km lat " << r.lat << " lon " << r.lon);
    const FieldNed f = model.field_ned_nT(r.lat, r.lon, r.h_km * 1e3, r.year);
    CHECK(std::abs(f.north_nT - r.x) <= nT);
    CHECK(std::abs(f.east_nT - r.y) <= nT);
    CHECK(std::abs(f.down_nT - r.z) <= nT);
    CHECK(std::abs(f.horizontal_nT - r.h) <= nT);
    CHECK(std::abs(f.total_nT - r.f) <= nT);
    CHECK(std::abs(f.inclination_deg - r.i) <= deg);
    CHECK(std::abs(f.declination_deg - r.d) <= deg);
    CHECK(std::abs(f.north_nT_per_year - r.xdot) <= nT);
    CHECK(std::abs(f.east_nT_per_year - r.ydot) <= nT);
    CHECK(std::abs(f.down_nT_per_year - r.zdot) <= nT);
    CHECK(std::abs(f.horizontal_nT_per_year - r.hdot) <= nT);
    CHECK(std::abs(f.total_nT_per_year - r.fdot) <= nT);
    CHECK(std::abs(f.inclination_deg_per_year - r.idot) <= deg);
    CHECK(std::abs(f.declination_deg_per_year - r.ddot) <= deg);
  }
}

// Figures from an independent implementation: the JavaScript WMM code of the npm package
// geomagnetism@0.2.0 (lib/model.js, same NOAA coefficients), run once under node 20 with
// geomagnetism.model(new Date(T)).point([lat, lon, h_km]). Its decimal year is (t − 1 Jan)/365 d, the same
// as ours in these non-leap years. The two agree to ~1e-6 nT; the tolerance is 1e-3 nT and 1e-6 deg.
TEST_CASE("field agrees with an independent WMM implementation, surface to 850 km", "[field][independent]") {
  struct Point {
    double lat, lon, h_m;
    const char* time;
    double x, y, z, f, incl, decl;
  };
  const Point points[] = {
      // La Plata, the lab of the first users.
      {-34.92, -57.95, 0, "2025-08-01T00:00:00Z", 16617.18867032479, -3007.414236931833, -15036.81527696054,
       22611.530540215645, -41.68282572938948, -10.258470408670986},
      {-23.5, -46.6, 500e3, "2026-03-15T06:00:00Z", 13806.883697160665, -4752.426409873923, -11655.235790132338,
       18683.15057830905, -38.59685826420294, -18.993823086642507},
      {78.2, 15.6, 850e3, "2029-06-30T00:00:00Z", 4894.629992716908, 696.9389285370573, 39049.895532181916,
       39361.62430223168, 82.78433096935684, 8.103785316200035},
      {10.0, 200.0, -1000, "2025-01-01T00:00:00Z", 29790.696096085998, 4652.430280559393, 11442.975931441593,
       32250.153171300924, 20.782368505070032, 8.876217098947176},
  };
  const MagneticFieldModel model = MagneticFieldModel::open();
  for (const Point& p : points) {
    INFO(p.time << " lat " << p.lat << " lon " << p.lon << " h " << p.h_m);
    const FieldNed f = model.field_ned_nT(p.lat, p.lon, p.h_m, parse_time(p.time).decimal_year);
    CHECK(f.north_nT == Approx(p.x).epsilon(0).margin(1e-3));
    CHECK(f.east_nT == Approx(p.y).epsilon(0).margin(1e-3));
    CHECK(f.down_nT == Approx(p.z).epsilon(0).margin(1e-3));
    CHECK(f.total_nT == Approx(p.f).epsilon(0).margin(1e-3));
    CHECK(f.inclination_deg == Approx(p.incl).epsilon(0).margin(1e-6));
    CHECK(f.declination_deg == Approx(p.decl).epsilon(0).margin(1e-6));
  }
  CHECK(model.total_field_uT(-34.92, -57.95, 0, parse_time("2025-08-01").decimal_year) ==
        Approx(22.611530540215645).epsilon(0).margin(1e-6));
}

TEST_CASE("derived quantities are consistent with the components", "[field]") {
  const MagneticFieldModel model = MagneticFieldModel::open();
  const FieldNed f = model.field_ned_nT(51.5, -0.1, 35, 2026.9);
  CHECK(f.horizontal_nT == Approx(std::hypot(f.north_nT, f.east_nT)).epsilon(1e-14));
  CHECK(f.total_nT == Approx(std::hypot(f.horizontal_nT, f.down_nT)).epsilon(1e-14));
  CHECK(f.declination_deg == Approx(std::atan2(f.east_nT, f.north_nT) * 180 / M_PI).epsilon(1e-12));
  CHECK(f.inclination_deg == Approx(std::atan2(f.down_nT, f.horizontal_nT) * 180 / M_PI).epsilon(1e-12));
  CHECK(f.ned_uT().x() == Approx(f.north_nT / 1000).epsilon(1e-15));
  // The rates are the model's linear secular variation: a year later the field has moved by them.
  const FieldNed later = model.field_ned_nT(51.5, -0.1, 35, 2027.9);
  CHECK(later.north_nT - f.north_nT == Approx(f.north_nT_per_year).epsilon(0).margin(1e-9));
  CHECK(later.down_nT - f.down_nT == Approx(f.down_nT_per_year).epsilon(0).margin(1e-9));
  // Longitude 360 is longitude 0.
  CHECK(model.field_ned_nT(10, 360, 0, 2026).north_nT ==
        Approx(model.field_ned_nT(10, 0, 0, 2026).north_nT).epsilon(1e-12));
}

TEST_CASE("the bundled model states WMM2025's validity and the range is enforced", "[field]") {
  const MagneticFieldModel model = MagneticFieldModel::open();
  CHECK(model.name() == "wmm2025");
  CHECK(model.description() == "World Magnetic Model 2025");
  CHECK(model.epoch_year() == 2025.0);
  CHECK(model.min_time_year() == 2025.0);
  CHECK(model.max_time_year() == 2030.0);
  CHECK(model.min_height_m() == -1000.0);
  CHECK(model.max_height_m() == 850000.0);
  CHECK(model.degree() == 12);

  CHECK_NOTHROW(model.field_ned_nT(90, -180, -1000, 2025.0));
  CHECK_NOTHROW(model.field_ned_nT(-90, 360, 850000, 2030.0));
  CHECK_THROWS_WITH(model.field_ned_nT(90.001, 0, 0, 2026), Contains("latitude 90.001"));
  CHECK_THROWS_WITH(model.field_ned_nT(-91, 0, 0, 2026), Contains("latitude -91"));
  CHECK_THROWS_WITH(model.field_ned_nT(0, 360.5, 0, 2026), Contains("longitude 360.5"));
  CHECK_THROWS_WITH(model.field_ned_nT(0, -181, 0, 2026), Contains("longitude -181"));
  CHECK_THROWS_WITH(model.field_ned_nT(NAN, 0, 0, 2026), Contains("latitude nan"));
  CHECK_THROWS_WITH(model.field_ned_nT(0, 0, 850001, 2026), Contains("height 850001 m"));
  CHECK_THROWS_WITH(model.field_ned_nT(0, 0, -1001, 2026), Contains("height -1001 m"));
  CHECK_THROWS_WITH(model.field_ned_nT(0, 0, 0, 2030.01), Contains("time 2030.010000"));
  CHECK_THROWS_WITH(model.field_ned_nT(0, 0, 0, 2024.99), Contains("2025 to 2030"));
  // Extrapolation is allowed on request for time and height, never for impossible coordinates.
  CHECK_NOTHROW(model.field_ned_nT(0, 0, 900000, 2031, Extrapolation::allow));
  CHECK_THROWS_AS(model.field_ned_nT(95, 0, 0, 2026, Extrapolation::allow), hh::InputError);
  CHECK(model.time_in_range(2027.3));
  CHECK_FALSE(model.height_in_range(900000));
}

TEST_CASE("models are opened by name from a directory, the environment or the bundled default", "[field][models]") {
  hh::test::TempDir tmp;
  const fs::path dir = tmp.path();
  copy_model(dir, "labcopy");

  const MagneticFieldModel from_dir = MagneticFieldModel::open("labcopy", dir);
  CHECK(from_dir.directory() == dir);
  CHECK(from_dir.field_ned_nT(0, 0, 0, 2026).total_nT ==
        MagneticFieldModel::open().field_ned_nT(0, 0, 0, 2026).total_nT);

  // Not on the default search path ...
  CHECK_THROWS_WITH(MagneticFieldModel::open("labcopy"), Contains("unknown magnetic model 'labcopy'") &&
                                                             Contains("models found: ") && Contains("wmm2025"));
  {
    // ... but found through GEOGRAPHICLIB_MAGNETIC_PATH, which is searched first.
    ScopedEnv env("GEOGRAPHICLIB_MAGNETIC_PATH", dir.string());
    CHECK(magnetic_search_path().front() == dir);
    CHECK(MagneticFieldModel::open("labcopy").directory() == dir);
    CHECK(MagneticFieldModel::open("wmm2025").directory() == bundled_magnetic_dir());
  }
  // A test program of the build tree uses the source tree's data.
  CHECK(fs::equivalent(bundled_magnetic_dir(), source_models));

  const auto listing = list_magnetic_models({dir, source_models, dir / "missing"});
  REQUIRE(listing.size() == 2);
  CHECK(listing[0].name == "labcopy");
  CHECK(listing[1].name == "wmm2025");
}

TEST_CASE("bad model names, directories and files are input errors", "[field][models]") {
  hh::test::TempDir tmp;
  const fs::path dir = tmp.path();
  CHECK_THROWS_WITH(MagneticFieldModel::open("../wmm2025"), Contains("'../wmm2025'"));
  CHECK_THROWS_WITH(MagneticFieldModel::open(""), Contains("name ''"));
  CHECK_THROWS_WITH(MagneticFieldModel::open("wmm2025", dir / "nowhere"), Contains("does not exist"));
  CHECK_THROWS_WITH(MagneticFieldModel::open("wmm2025", dir), Contains("models there: none"));

  // A truncated coefficient file is reported, not read as garbage.
  copy_model(dir, "broken");
  fs::resize_file(dir / "broken.wmm.cof", 2000);
  CHECK_THROWS_AS(MagneticFieldModel::open("broken", dir), hh::InputError);
  CHECK_THROWS_WITH(MagneticFieldModel::open("broken", dir), Contains("broken"));
}
