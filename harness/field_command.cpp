// SPDX-License-Identifier: MIT
// harness field: the geomagnetic field at one place and time, from a GeographicLib magnetic model.
#include <cstdio>
#include <optional>
#include <string>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "common/errors.hpp"
#include "harness/command_registry.hpp"
#include "harness/exit_codes.hpp"
#include "harness/magnetic_model_options.hpp"
#include "scenarios/magnetic_field_model.hpp"
#include "scenarios/model_time.hpp"

namespace hh::cli {
namespace {

struct FieldOptions {
  double lat_deg = 0, lon_deg = 0, height_m = 0;
  std::string time;
  bool time_given = false;  // --time "" is a mistake, not "now"
  MagneticModelOptions model;
  bool json = false;
};

void print_table(const scenarios::MagneticFieldModel& model, const scenarios::ModelTime& time, const FieldOptions& o,
                 const scenarios::FieldNed& f) {
  fmt::print("Model     {} ({}), epoch {}, valid {} to {}\n", model.name(), model.description(), model.epoch_year(),
             model.min_time_year(), model.max_time_year());
  fmt::print("          {}\n", model.directory().string());
  fmt::print("Time      {:.6f} ({})\n", time.decimal_year, scenarios::utc_text(time));
  fmt::print("Location  lat {:.6f} deg, lon {:.6f} deg, height {:.1f} m above the WGS84 ellipsoid\n\n", o.lat_deg,
             o.lon_deg, o.height_m);
  fmt::print("{:<16} {:>12}  {:>12}\n", "", "value", "rate");
  auto row = [](const char* name, double value, double rate) {
    fmt::print("{:<16} {:>9.1f} nT  {:>6.1f} nT/yr\n", name, value, rate);
  };
  row("north (X)", f.north_nT, f.north_nT_per_year);
  row("east (Y)", f.east_nT, f.east_nT_per_year);
  row("down (Z)", f.down_nT, f.down_nT_per_year);
  row("horizontal (H)", f.horizontal_nT, f.horizontal_nT_per_year);
  row("total (F)", f.total_nT, f.total_nT_per_year);
  fmt::print("{:<16} {:>8.3f} deg  {:>6.3f} deg/yr\n", "inclination (I)", f.inclination_deg,
             f.inclination_deg_per_year);
  fmt::print("{:<16} {:>8.3f} deg  {:>6.3f} deg/yr\n", "declination (D)", f.declination_deg,
             f.declination_deg_per_year);
}

int run(const FieldOptions& o) {
  const scenarios::MagneticFieldModel model = o.model.open();
  if (o.time_given && o.time.empty()) throw InputError("--time '': give a time, or leave --time out for now");
  const scenarios::ModelTime time = o.time.empty() ? scenarios::time_now() : scenarios::parse_time(o.time);
  const scenarios::FieldNed f =
      model.field_ned_nT(o.lat_deg, o.lon_deg, o.height_m, time.decimal_year, o.model.extrapolation());
  warn_if_extrapolating(model, o.height_m, o.height_m, time.decimal_year, time.decimal_year);
  if (!o.json) {
    print_table(model, time, o, f);
    return exit_code::ok;
  }
  nlohmann::ordered_json j;
  j["model"] = model.name();
  j["time_decimal_year"] = time.decimal_year;
  j["lat_deg"] = o.lat_deg;
  j["lon_deg"] = o.lon_deg;
  j["height_m"] = o.height_m;
  j["north_nT"] = f.north_nT;
  j["east_nT"] = f.east_nT;
  j["down_nT"] = f.down_nT;
  j["horizontal_nT"] = f.horizontal_nT;
  j["total_nT"] = f.total_nT;
  j["inclination_deg"] = f.inclination_deg;
  j["declination_deg"] = f.declination_deg;
  j["north_nT_per_year"] = f.north_nT_per_year;
  j["east_nT_per_year"] = f.east_nT_per_year;
  j["down_nT_per_year"] = f.down_nT_per_year;
  j["total_nT_per_year"] = f.total_nT_per_year;
  fmt::print("{}\n", j.dump(2));
  return exit_code::ok;
}

}  // namespace

void add_field_command(CLI::App& app, CommandRegistry& registry) {
  auto options = std::make_shared<FieldOptions>();
  CLI::App* cmd = app.add_subcommand(
      "field",
      "Geomagnetic field (north/east/down, H, F, inclination, declination and their secular rates, nT) "
      "at a place and time, from a GeographicLib magnetic model (bundled WMM2025 by default)");
  cmd->add_option("--lat", options->lat_deg, "Geodetic latitude, degrees in [-90, 90], north positive")->required();
  cmd->add_option("--lon", options->lon_deg, "Longitude, degrees in [-180, 360], east positive")->required();
  cmd->add_option("--height", options->height_m,
                  "Height above the WGS84 ellipsoid, metres (default 0); must lie in the model's stated range")
      ->type_name("M");
  auto* time_option =
      cmd->add_option("--time", options->time,
                      "Decimal year (2025.5), UTC date (2025-08-01) or UTC date-time (2025-08-01T12:00:00Z); "
                      "default now; must lie in the model's validity")
          ->type_name("T");
  options->model.add_to(*cmd);
  cmd->parse_complete_callback([options, time_option] { options->time_given = time_option->count() > 0; });
  cmd->add_flag("--json", options->json,
                "Print one JSON object (model, time_decimal_year, lat_deg, lon_deg, height_m, north_nT, east_nT, "
                "down_nT, horizontal_nT, total_nT, inclination_deg, declination_deg, north_nT_per_year, "
                "east_nT_per_year, down_nT_per_year, total_nT_per_year) instead of a table");
  cmd->footer(
      "Exit codes: 0 ok; 1 other failure; 2 bad usage, or a latitude, longitude, height, time or model refused "
      "(the message names the value).\n\n"
      "Examples:\n"
      "  harness field --lat -34.92 --lon -57.95 --time 2025-08-01\n"
      "  harness field --lat -34.92 --lon -57.95 --height 20 --time 2026-12-01 --json");
  registry.add(cmd, [options] { return run(*options); });
}

}  // namespace hh::cli
