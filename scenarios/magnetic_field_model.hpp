// SPDX-License-Identifier: MIT
#pragma once
// The Earth's main field from a GeographicLib magnetic model: the bundled WMM2025 by default, or any model
// installed on the machine (IGRF, EMM, older WMMs) by name. Results use NOAA's convention: X north, Y east,
// Z down, in nT, at a geodetic latitude, longitude and height above the WGS84 ellipsoid.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace GeographicLib {
class MagneticModel;
}

namespace hh::scenarios {

// Where a model may be extrapolated at all (Extrapolation::allow): 6000 km below the ellipsoid (about 370 km
// from the centre, where the series diverges) up to 1e9 m.
inline constexpr double kMinExtrapolatedHeight_m = -6.0e6;
inline constexpr double kMaxExtrapolatedHeight_m = 1.0e9;

// The field and its secular variation at one place and time. Angles in degrees: inclination positive when
// the field points down, declination positive east of true north.
struct FieldNed {
  double north_nT = 0, east_nT = 0, down_nT = 0;
  double north_nT_per_year = 0, east_nT_per_year = 0, down_nT_per_year = 0;
  double horizontal_nT = 0, total_nT = 0;
  double inclination_deg = 0, declination_deg = 0;
  double horizontal_nT_per_year = 0, total_nT_per_year = 0;
  double inclination_deg_per_year = 0, declination_deg_per_year = 0;

  // (north, east, down) in µT, the harness's unit.
  [[nodiscard]] Eigen::Vector3d ned_uT() const { return Eigen::Vector3d(north_nT, east_nT, down_nT) * 1e-3; }
};

// Whether a time or height outside the model's stated validity is refused (hh::InputError) or evaluated.
enum class Extrapolation { refuse, allow };

// A model file found in a directory.
struct MagneticModelListing {
  std::string name;  // NAME of NAME.wmm
  std::filesystem::path directory;
};

class MagneticFieldModel {
 public:
  static constexpr std::string_view default_name = "wmm2025";

  // Opens NAME.wmm (+ NAME.wmm.cof) from `directory` when given, else from the first directory of
  // magnetic_search_path() that holds it. Throws hh::InputError for a bad name, a missing directory, an
  // unknown model (the message lists the models found) or a file GeographicLib cannot read.
  static MagneticFieldModel open(std::string_view name = default_name,
                                 const std::optional<std::filesystem::path>& directory = std::nullopt);

  // Field at a geodetic latitude [-90, 90] and longitude [-180, 360] (degrees), height above the WGS84
  // ellipsoid (m) and decimal year. Throws hh::InputError naming the value when latitude or longitude is out
  // of range, or (with Extrapolation::refuse) when height or time is outside the model's stated validity.
  [[nodiscard]] FieldNed field_ned_nT(double lat_deg, double lon_deg, double height_m, double decimal_year,
                                      Extrapolation extrapolation = Extrapolation::refuse) const;
  // |B| in µT: the "Earth-like magnitude" for a location and date.
  [[nodiscard]] double total_field_uT(double lat_deg, double lon_deg, double height_m, double decimal_year,
                                      Extrapolation extrapolation = Extrapolation::refuse) const;
  // Throws what field_ned_nT would throw for these arguments, and nothing else.
  void check_query(double lat_deg, double lon_deg, double height_m, double decimal_year,
                   Extrapolation extrapolation = Extrapolation::refuse) const;

  // The model's stated validity. A model file without these keys states no limit (the range is infinite).
  [[nodiscard]] double min_time_year() const { return min_time_year_; }
  [[nodiscard]] double max_time_year() const { return max_time_year_; }
  [[nodiscard]] double min_height_m() const { return min_height_m_; }
  [[nodiscard]] double max_height_m() const { return max_height_m_; }
  [[nodiscard]] bool time_in_range(double decimal_year) const;
  [[nodiscard]] bool height_in_range(double height_m) const;

  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] const std::string& description() const { return description_; }
  [[nodiscard]] const std::string& release_date() const { return release_date_; }
  [[nodiscard]] const std::filesystem::path& directory() const { return directory_; }
  [[nodiscard]] double epoch_year() const { return epoch_year_; }
  [[nodiscard]] int degree() const { return degree_; }

  // The GeographicLib model, for callers that need more (e.g. MagneticCircle). Shared, immutable.
  [[nodiscard]] const GeographicLib::MagneticModel& geographiclib_model() const { return *model_; }

 private:
  MagneticFieldModel() = default;

  std::shared_ptr<const GeographicLib::MagneticModel> model_;
  std::string name_, description_, release_date_;
  std::filesystem::path directory_;
  double epoch_year_ = 0, min_time_year_ = 0, max_time_year_ = 0, min_height_m_ = 0, max_height_m_ = 0;
  int degree_ = 0;
};

// The directory of the models shipped with the harness: data/magnetic of the source tree for programs in the
// build tree, else <prefix>/share/helmholtz-harness/magnetic next to the installed program (or the configured
// install prefix).
[[nodiscard]] std::filesystem::path bundled_magnetic_dir();
// Where a model is looked for by name, in order: $GEOGRAPHICLIB_MAGNETIC_PATH (when set), the bundled
// directory, GeographicLib's default ($GEOGRAPHICLIB_DATA/magnetic or /usr/share/GeographicLib/magnetic).
[[nodiscard]] std::vector<std::filesystem::path> magnetic_search_path();
// Every NAME.wmm in `directories` (missing directories are skipped), sorted by name within each directory.
[[nodiscard]] std::vector<MagneticModelListing> list_magnetic_models(
    const std::vector<std::filesystem::path>& directories);

}  // namespace hh::scenarios
