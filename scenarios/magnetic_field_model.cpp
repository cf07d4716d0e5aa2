// SPDX-License-Identifier: MIT
#include "scenarios/magnetic_field_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <system_error>

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/MagneticModel.hpp>
#include <fmt/format.h>

#include "common/errors.hpp"

namespace hh::scenarios {
namespace fs = std::filesystem;

namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();

bool valid_model_name(std::string_view name) {
  if (name.empty() || name.front() == '.') return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
           c == '.';
  });
}

std::string listing_text(const std::vector<MagneticModelListing>& models) {
  if (models.empty()) return "none";
  std::string out;
  for (const auto& m : models) {
    if (!out.empty()) out += ", ";
    out += fmt::format("{} ({})", m.name, m.directory.string());
  }
  return out;
}

std::string directories_text(const std::vector<fs::path>& dirs) {
  std::string out;
  for (const auto& d : dirs) {
    if (!out.empty()) out += ", ";
    out += d.string();
  }
  return out;
}

bool has_model(const fs::path& dir, std::string_view name) {
  std::error_code ec;
  return fs::is_regular_file(dir / (std::string(name) + ".wmm"), ec);
}

// GeographicLib keeps the epoch to itself; the metadata file states it as "Epoch VALUE".
double read_epoch(const fs::path& wmm_file) {
  std::ifstream in(wmm_file);
  std::string line;
  while (std::getline(in, line)) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    if (line.rfind("Epoch", 0) == 0 && line.size() > 5 && (line[5] == ' ' || line[5] == '\t')) {
      try {
        return std::stod(line.substr(6));
      } catch (const std::exception&) {
        break;
      }
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

// A limit the file does not state is no limit.
double or_unbounded(double value, double unbounded) { return std::isfinite(value) ? value : unbounded; }

fs::path executable_path() {
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path{} : exe;
}

bool is_inside(const fs::path& path, const fs::path& dir) {
  const fs::path relative = path.lexically_normal().lexically_relative(dir.lexically_normal());
  return !relative.empty() && *relative.begin() != "..";
}

}  // namespace

fs::path bundled_magnetic_dir() {
  std::error_code ec;
  const fs::path source_dir = HH_SOURCE_MAGNETIC_DIR;
  const fs::path install_dir = HH_INSTALL_MAGNETIC_DIR;
  const fs::path exe = executable_path();
  // A program of the build tree uses the source tree's data, even if an older version is installed.
  if (!exe.empty() && is_inside(exe, HH_BUILD_DIR) && fs::is_directory(source_dir, ec)) return source_dir;
  // An installed program finds its data relative to itself, so an install with --prefix works too.
  if (!exe.empty()) {
    const fs::path relative = (exe.parent_path() / HH_INSTALL_MAGNETIC_FROM_BINDIR).lexically_normal();
    if (fs::is_directory(relative, ec)) return relative;
  }
  if (fs::is_directory(install_dir, ec)) return install_dir;
  if (fs::is_directory(source_dir, ec)) return source_dir;
  return install_dir;
}

std::vector<fs::path> magnetic_search_path() {
  std::vector<fs::path> dirs;
  auto add = [&](fs::path dir) {
    if (dir.empty()) return;
    if (std::find(dirs.begin(), dirs.end(), dir) == dirs.end()) dirs.push_back(std::move(dir));
  };
  if (const char* env = std::getenv("GEOGRAPHICLIB_MAGNETIC_PATH"); env && *env) add(env);
  add(bundled_magnetic_dir());
  add(GeographicLib::MagneticModel::DefaultMagneticPath());
  return dirs;
}

std::vector<MagneticModelListing> list_magnetic_models(const std::vector<fs::path>& directories) {
  std::vector<MagneticModelListing> out;
  for (const auto& dir : directories) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const fs::path& p = entry.path();
      if (p.extension() == ".wmm" && entry.is_regular_file(ec)) names.push_back(p.stem().string());
    }
    std::sort(names.begin(), names.end());
    for (auto& n : names) out.push_back({std::move(n), dir});
  }
  return out;
}

MagneticFieldModel MagneticFieldModel::open(std::string_view name, const std::optional<fs::path>& directory) {
  if (!valid_model_name(name))
    throw InputError(fmt::format("magnetic model name '{}': use letters, digits, '_', '-' or '.'", name));
  fs::path dir;
  if (directory) {
    std::error_code ec;
    if (!fs::is_directory(*directory, ec))
      throw InputError(fmt::format("magnetic model directory '{}' does not exist", directory->string()));
    if (!has_model(*directory, name))
      throw InputError(fmt::format("unknown magnetic model '{}': no {}.wmm in {}; models there: {}", name, name,
                                   directory->string(), listing_text(list_magnetic_models({*directory}))));
    dir = *directory;
  } else {
    const auto search = magnetic_search_path();
    const auto found =
        std::find_if(search.begin(), search.end(), [&](const fs::path& d) { return has_model(d, name); });
    if (found == search.end())
      throw InputError(fmt::format("unknown magnetic model '{}' (searched {}); models found: {}", name,
                                   directories_text(search), listing_text(list_magnetic_models(search))));
    dir = *found;
  }

  MagneticFieldModel m;
  try {
    m.model_ = std::make_shared<const GeographicLib::MagneticModel>(std::string(name), dir.string());
  } catch (const GeographicLib::GeographicErr& e) {
    throw InputError(fmt::format("magnetic model '{}' in {}: {}", name, dir.string(), e.what()));
  }
  m.name_ = std::string(name);
  m.description_ = m.model_->Description();
  m.release_date_ = m.model_->DateTime();
  m.directory_ = dir;
  m.epoch_year_ = read_epoch(dir / (m.name_ + ".wmm"));
  m.min_time_year_ = or_unbounded(m.model_->MinTime(), -infinity);
  m.max_time_year_ = or_unbounded(m.model_->MaxTime(), infinity);
  m.min_height_m_ = or_unbounded(m.model_->MinHeight(), -infinity);
  m.max_height_m_ = or_unbounded(m.model_->MaxHeight(), infinity);
  m.degree_ = m.model_->Degree();
  return m;
}

bool MagneticFieldModel::time_in_range(double decimal_year) const {
  return decimal_year >= min_time_year_ && decimal_year <= max_time_year_;
}

bool MagneticFieldModel::height_in_range(double height_m) const {
  return height_m >= min_height_m_ && height_m <= max_height_m_;
}

void MagneticFieldModel::check_query(double lat_deg, double lon_deg, double height_m, double decimal_year,
                                     Extrapolation extrapolation) const {
  if (!(lat_deg >= -90.0 && lat_deg <= 90.0))
    throw InputError(fmt::format("latitude {} deg is outside [-90, 90]", lat_deg));
  if (!(lon_deg >= -180.0 && lon_deg <= 360.0))
    throw InputError(fmt::format("longitude {} deg is outside [-180, 360]", lon_deg));
  if (!std::isfinite(height_m)) throw InputError(fmt::format("height {} m is not a finite number", height_m));
  if (!std::isfinite(decimal_year))
    throw InputError(fmt::format("time {} is not a finite decimal year", decimal_year));
  // Extrapolation still stays where a spherical-harmonic model gives a number: above the centre of the Earth
  // (at its centre the series diverges: NaN) and within a millennium of the epoch.
  if (!(height_m >= kMinExtrapolatedHeight_m && height_m <= kMaxExtrapolatedHeight_m))
    throw InputError(fmt::format("height {:g} m is outside [{:g}, {:g}] m, where model {} can be extrapolated",
                                 height_m, kMinExtrapolatedHeight_m, kMaxExtrapolatedHeight_m, name_));
  if (std::isfinite(epoch_year_) && !(std::abs(decimal_year - epoch_year_) <= 1000))
    throw InputError(fmt::format("time {:g} (decimal year) is more than 1000 years from the epoch of model {}",
                                 decimal_year, name_));
  if (extrapolation == Extrapolation::allow) return;
  if (!height_in_range(height_m))
    throw InputError(
        fmt::format("height {} m is outside the range of model {}, {} to {} m (extrapolation not "
                    "allowed)",
                    height_m, name_, min_height_m_, max_height_m_));
  if (!time_in_range(decimal_year))
    throw InputError(
        fmt::format("time {:.6f} (decimal year) is outside the validity of model {}, {} to {} "
                    "(extrapolation not allowed)",
                    decimal_year, name_, min_time_year_, max_time_year_));
}

FieldNed MagneticFieldModel::field_ned_nT(double lat_deg, double lon_deg, double height_m, double decimal_year,
                                          Extrapolation extrapolation) const {
  check_query(lat_deg, lon_deg, height_m, decimal_year, extrapolation);
  // GeographicLib returns east, north, up (Bx, By, Bz) and their rates.
  double east = 0, north = 0, up = 0, east_rate = 0, north_rate = 0, up_rate = 0;
  (*model_)(decimal_year, lat_deg, lon_deg, height_m, east, north, up, east_rate, north_rate, up_rate);
  FieldNed f;
  f.north_nT = north;
  f.east_nT = east;
  f.down_nT = -up;
  f.north_nT_per_year = north_rate;
  f.east_nT_per_year = east_rate;
  f.down_nT_per_year = -up_rate;
  GeographicLib::MagneticModel::FieldComponents(east, north, up, east_rate, north_rate, up_rate, f.horizontal_nT,
                                                f.total_nT, f.declination_deg, f.inclination_deg,
                                                f.horizontal_nT_per_year, f.total_nT_per_year,
                                                f.declination_deg_per_year, f.inclination_deg_per_year);
  if (!std::isfinite(f.total_nT) || !std::isfinite(f.total_nT_per_year))
    throw InputError(fmt::format("model {} gives no finite field at lat {} deg, lon {} deg, height {:g} m, time {}",
                                 name_, lat_deg, lon_deg, height_m, decimal_year));
  return f;
}

double MagneticFieldModel::total_field_uT(double lat_deg, double lon_deg, double height_m, double decimal_year,
                                          Extrapolation extrapolation) const {
  return field_ned_nT(lat_deg, lon_deg, height_m, decimal_year, extrapolation).total_nT * 1e-3;
}

}  // namespace hh::scenarios
