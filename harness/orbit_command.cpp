// SPDX-License-Identifier: MIT
// harness orbit: the geomagnetic field along an orbit, in the satellite's body frame (what the cage replays).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <fmt/os.h>
#include <nlohmann/json.hpp>

#include "common/errors.hpp"
#include "common/time_format.hpp"
#include "common/version.hpp"
#include "harness/command_registry.hpp"
#include "harness/exit_codes.hpp"
#include "harness/magnetic_model_options.hpp"
#include "scenarios/orbit.hpp"

namespace hh::cli {
namespace {
using scenarios::AttitudeMode;

struct OrbitOptions {
  std::optional<double> altitude_km, semi_major_axis_km;
  double eccentricity = 0, inclination_deg = 0, raan_deg = 0, arg_perigee_deg = 0, mean_anomaly_deg = 0;
  std::string epoch, start;
  bool epoch_given = false, start_given = false;  // --epoch "" is a mistake, not "now" (as field --time "")
  bool j2 = false;
  double duration_s = 0, step_s = 0;
  std::optional<double> playback_step_s;
  std::string attitude = "nadir";
  std::vector<double> quaternion{1, 0, 0, 0};
  std::vector<double> rate_deg_s;
  MagneticModelOptions model;
  std::string csv;
  bool json = false;
};

std::string attitude_text(const scenarios::Attitude& a) {
  switch (a.mode) {
    case AttitudeMode::inertial:
      return "inertial (body axes = ECI axes)";
    case AttitudeMode::nadir:
      return "nadir (LVLH: +z nadir, +x along velocity, +y negative orbit normal)";
    case AttitudeMode::tumble:
      return fmt::format("tumble (initial body-to-ECI quaternion w,x,y,z = {},{},{},{}; body rate {},{},{} deg/s)",
                         a.initial_body_to_eci.w(), a.initial_body_to_eci.x(), a.initial_body_to_eci.y(),
                         a.initial_body_to_eci.z(), a.body_rate_deg_s.x(), a.body_rate_deg_s.y(),
                         a.body_rate_deg_s.z());
  }
  return "";
}

// A model limit the file does not state is written as null.
nlohmann::ordered_json limit(double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nullptr; }

struct Run {
  scenarios::OrbitElements elements;
  scenarios::Attitude attitude;
  scenarios::ModelTime start;
  scenarios::OrbitSampling sampling;
  std::vector<scenarios::OrbitFieldSample> samples;
};

std::vector<std::string> header_lines(const Run& r, const scenarios::MagneticFieldModel& m) {
  const auto& e = r.elements;
  return {
      fmt::format("harness orbit, harness {}", version_string()),
      fmt::format("orbit: semi_major_axis_km={:.3f} altitude_km={:.3f} eccentricity={} inclination_deg={} "
                  "raan_deg={} arg_perigee_deg={} mean_anomaly_deg={} epoch={} j2={} period_s={:.3f}",
                  e.semi_major_axis_m / 1e3, e.altitude_m() / 1e3, e.eccentricity, e.inclination_deg, e.raan_deg,
                  e.arg_perigee_deg, e.mean_anomaly_deg, scenarios::utc_text(e.epoch), e.j2_secular, e.period_s()),
      fmt::format("attitude: {}", attitude_text(r.attitude)),
      fmt::format("model: {} \"{}\" epoch={} valid_years={}..{} valid_heights_m={}..{} dir={}", m.name(),
                  m.description(), m.epoch_year(), m.min_time_year(), m.max_time_year(), m.min_height_m(),
                  m.max_height_m(), m.directory().string()),
      fmt::format("sampling: start={} duration_s={} step_s={} points={} playback_step_s={} time_compression={} "
                  "playback_duration_s={}",
                  scenarios::utc_text(r.start), r.sampling.duration_s, r.sampling.step_s, r.samples.size(),
                  r.sampling.playback_step_s, r.sampling.time_compression(), r.sampling.playback_duration_s()),
      "columns: t_s since start, utc, geodetic lat/lon (deg) and height above WGS84 (m), body-frame field (µT)",
  };
}

constexpr const char* csv_columns = "t_s,utc,lat_deg,lon_deg,height_m,bx_uT,by_uT,bz_uT,b_uT";

void write_csv(const std::string& path, const Run& r, const scenarios::MagneticFieldModel& m) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) throw InputError(fmt::format("--csv {}: cannot open for writing", path));
  for (const auto& line : header_lines(r, m)) out << "# " << line << '\n';
  out << csv_columns << '\n';
  for (const auto& s : r.samples) {
    const auto& b = s.field_body_uT;
    out << fmt::format("{:.12g},{},{:.6f},{:.6f},{:.3f},{:.5f},{:.5f},{:.5f},{:.5f}\n", s.t_s, utc_iso8601(s.utc),
                       s.lat_deg, s.lon_deg, s.height_m, b.x(), b.y(), b.z(), b.norm());
  }
  out.close();
  if (!out) throw std::runtime_error(fmt::format("--csv {}: write failed", path));
}

void print_json(const Run& r, const scenarios::MagneticFieldModel& m) {
  const auto& e = r.elements;
  nlohmann::ordered_json j;
  j["orbit"] = {{"semi_major_axis_m", e.semi_major_axis_m},
                {"altitude_m", e.altitude_m()},
                {"eccentricity", e.eccentricity},
                {"inclination_deg", e.inclination_deg},
                {"raan_deg", e.raan_deg},
                {"arg_perigee_deg", e.arg_perigee_deg},
                {"mean_anomaly_deg", e.mean_anomaly_deg},
                {"epoch_utc", scenarios::utc_text(e.epoch)},
                {"epoch_decimal_year", e.epoch.decimal_year},
                {"j2_secular", e.j2_secular},
                {"period_s", e.period_s()}};
  nlohmann::ordered_json attitude = {{"mode", std::string(scenarios::to_string(r.attitude.mode))}};
  if (r.attitude.mode == AttitudeMode::tumble) {
    const auto& q = r.attitude.initial_body_to_eci;
    attitude["initial_quaternion_wxyz"] = {q.w(), q.x(), q.y(), q.z()};
    attitude["body_rate_deg_s"] = {r.attitude.body_rate_deg_s.x(), r.attitude.body_rate_deg_s.y(),
                                   r.attitude.body_rate_deg_s.z()};
  }
  j["attitude"] = attitude;
  j["model"] = {{"name", m.name()},
                {"description", m.description()},
                {"directory", m.directory().string()},
                {"epoch_year", limit(m.epoch_year())},
                {"min_time_year", limit(m.min_time_year())},
                {"max_time_year", limit(m.max_time_year())},
                {"min_height_m", limit(m.min_height_m())},
                {"max_height_m", limit(m.max_height_m())}};
  j["sampling"] = {{"start_utc", scenarios::utc_text(r.start)},
                   {"duration_s", r.sampling.duration_s},
                   {"step_s", r.sampling.step_s},
                   {"points", r.samples.size()},
                   {"playback_step_s", r.sampling.playback_step_s},
                   {"time_compression", r.sampling.time_compression()},
                   {"playback_duration_s", r.sampling.playback_duration_s()}};
  // The samples are streamed, one small object at a time: a DOM of every point (about 2 KB each, up to 1e7
  // points) would not fit in memory. The text is the same as dumping the whole object would give.
  std::string head = j.dump(1);
  head.resize(head.size() - 2);  // "\n}"
  std::fputs(head.c_str(), stdout);
  std::fputs(",\n \"samples\": [", stdout);
  bool first = true;
  for (const auto& s : r.samples) {
    const auto& b = s.field_body_uT;
    nlohmann::ordered_json one = {{"t_s", s.t_s},           {"utc", utc_iso8601(s.utc)},
                                  {"lat_deg", s.lat_deg},   {"lon_deg", s.lon_deg},
                                  {"height_m", s.height_m}, {"bx_uT", b.x()},
                                  {"by_uT", b.y()},         {"bz_uT", b.z()},
                                  {"b_uT", b.norm()}};
    std::string text = one.dump(1);
    // Indent the sample as it sits inside "samples" (two levels in).
    std::string indented = "\n  ";
    for (const char c : text) {
      indented += c;
      if (c == '\n') indented += "  ";
    }
    std::fputs(first ? "" : ",", stdout);
    std::fputs(indented.c_str(), stdout);
    first = false;
  }
  std::fputs(r.samples.empty() ? "]\n}\n" : "\n ]\n}\n", stdout);
}

void print_summary(const Run& r, const scenarios::MagneticFieldModel& m, bool with_table) {
  for (const auto& line : header_lines(r, m)) fmt::print("{}\n", line);
  double b_min = INFINITY, b_max = 0, lat_min = 90, lat_max = -90;
  for (const auto& s : r.samples) {
    b_min = std::min(b_min, s.field_body_uT.norm());
    b_max = std::max(b_max, s.field_body_uT.norm());
    lat_min = std::min(lat_min, s.lat_deg);
    lat_max = std::max(lat_max, s.lat_deg);
  }
  fmt::print("|B| {:.3f} to {:.3f} µT; latitude {:.3f} to {:.3f} deg\n", b_min, b_max, lat_min, lat_max);
  if (!with_table) return;
  fmt::print("\n{:>10} {:>24} {:>11} {:>11} {:>12} {:>10} {:>10} {:>10} {:>10}\n", "t_s", "utc", "lat_deg", "lon_deg",
             "height_m", "bx_uT", "by_uT", "bz_uT", "b_uT");
  for (const auto& s : r.samples) {
    const auto& b = s.field_body_uT;
    fmt::print("{:>10.12g} {:>24} {:>11.5f} {:>11.5f} {:>12.1f} {:>10.4f} {:>10.4f} {:>10.4f} {:>10.4f}\n", s.t_s,
               utc_iso8601(s.utc), s.lat_deg, s.lon_deg, s.height_m, b.x(), b.y(), b.z(), b.norm());
  }
}

int run(const OrbitOptions& o) {
  Run r;
  if (o.altitude_km.has_value() == o.semi_major_axis_km.has_value())
    throw InputError("give exactly one of --altitude-km and --semi-major-axis-km");
  if (o.epoch_given && o.epoch.empty()) throw InputError("--epoch '': give a time, or leave --epoch out for now");
  if (o.start_given && o.start.empty())
    throw InputError("--start '': give a time, or leave --start out to start at the epoch");
  const scenarios::ModelTime epoch = o.epoch.empty() ? scenarios::time_now() : scenarios::parse_time(o.epoch);
  r.elements.semi_major_axis_m =
      o.altitude_km ? scenarios::earth_equatorial_radius_m() + *o.altitude_km * 1e3 : *o.semi_major_axis_km * 1e3;
  r.elements.eccentricity = o.eccentricity;
  r.elements.inclination_deg = o.inclination_deg;
  r.elements.raan_deg = o.raan_deg;
  r.elements.arg_perigee_deg = o.arg_perigee_deg;
  r.elements.mean_anomaly_deg = o.mean_anomaly_deg;
  r.elements.epoch = epoch;
  r.elements.j2_secular = o.j2;
  scenarios::validate(r.elements);

  const AttitudeMode mode = scenarios::attitude_mode_from_string(o.attitude);
  if (mode == AttitudeMode::tumble) {
    if (o.rate_deg_s.empty()) throw InputError("--attitude tumble needs --rate-deg-s X,Y,Z");
    r.attitude = scenarios::Attitude::tumble(
        Eigen::Quaterniond(o.quaternion[0], o.quaternion[1], o.quaternion[2], o.quaternion[3]),
        Eigen::Vector3d(o.rate_deg_s[0], o.rate_deg_s[1], o.rate_deg_s[2]));
  } else {
    if (!o.rate_deg_s.empty()) throw InputError(fmt::format("--rate-deg-s applies to --attitude tumble only"));
    r.attitude = mode == AttitudeMode::inertial ? scenarios::Attitude::inertial() : scenarios::Attitude::nadir();
  }
  scenarios::validate(r.attitude);

  r.start = o.start.empty() ? epoch : scenarios::parse_time(o.start);
  r.sampling = {o.duration_s, o.step_s, o.playback_step_s.value_or(o.step_s)};
  scenarios::validate(r.sampling);

  const scenarios::MagneticFieldModel model = o.model.open();
  r.samples = scenarios::generate_orbit_field(r.elements, r.attitude, model, r.start, o.duration_s, o.step_s,
                                              o.model.extrapolation());
  const auto [low, high] = std::minmax_element(r.samples.begin(), r.samples.end(),
                                               [](const auto& a, const auto& b) { return a.height_m < b.height_m; });
  warn_if_extrapolating(model, low->height_m, high->height_m, r.samples.front().decimal_year,
                        r.samples.back().decimal_year);

  if (!o.csv.empty()) write_csv(o.csv, r, model);
  if (o.json)
    print_json(r, model);
  else
    print_summary(r, model, o.csv.empty());
  return exit_code::ok;
}

}  // namespace

void add_orbit_command(CLI::App& app, CommandRegistry& registry) {
  auto o = std::make_shared<OrbitOptions>();
  CLI::App* cmd = app.add_subcommand(
      "orbit",
      "Geomagnetic field along an orbit in the satellite's body frame (µT): two-body Kepler propagation "
      "(optional J2 drift of RAAN and perigee), GMST to ECEF, WGS84 geodetic position, the field from a "
      "GeographicLib model, rotated by the attitude mode");
  cmd->add_option("--altitude-km", o->altitude_km,
                  "Semi-major axis minus the WGS84 equatorial radius (6378.137 km), km; a circular orbit's altitude");
  cmd->add_option("--semi-major-axis-km", o->semi_major_axis_km, "Semi-major axis, km (instead of --altitude-km)");
  cmd->add_option("--eccentricity", o->eccentricity, "Eccentricity in [0, 1) (default 0)");
  cmd->add_option("--inclination-deg", o->inclination_deg, "Inclination, degrees in [0, 180]")->required();
  cmd->add_option("--raan-deg", o->raan_deg, "Right ascension of the ascending node at the epoch, deg (default 0)");
  cmd->add_option("--arg-perigee-deg", o->arg_perigee_deg, "Argument of perigee at the epoch, deg (default 0)");
  cmd->add_option("--mean-anomaly-deg", o->mean_anomaly_deg, "Mean anomaly at the epoch, deg (default 0)");
  auto* epoch_option =
      cmd->add_option(
             "--epoch", o->epoch,
             "Epoch of the elements: decimal year, UTC date or date-time (2025-08-01T00:00:00Z); default now")
          ->type_name("T");
  auto* start_option =
      cmd->add_option("--start", o->start, "Start of the samples (same forms as --epoch); default the epoch")
          ->type_name("T");
  cmd->parse_complete_callback([o, epoch_option, start_option] {
    o->epoch_given = epoch_option->count() > 0;
    o->start_given = start_option->count() > 0;
  });
  cmd->add_flag("--j2", o->j2, "Apply the secular J2 drift of RAAN and argument of perigee");
  cmd->add_option("--duration-s", o->duration_s, "Orbit time covered, s (samples at 0, step, ... <= duration)")
      ->required();
  cmd->add_option("--step-s", o->step_s, "Orbit time between samples, s (> 0)")->required();
  cmd->add_option("--playback-step-s", o->playback_step_s,
                  "Cage time each sample is held when replayed, s (> 0; default --step-s, i.e. real time); "
                  "time compression = step / playback step");
  cmd->add_option("--attitude", o->attitude,
                  "Body frame: inertial (= ECI), nadir (LVLH: +z nadir, +x along velocity), tumble (constant body "
                  "rate from --quaternion); default nadir")
      ->check(CLI::IsMember({"inertial", "nadir", "tumble"}));
  cmd->add_option("--quaternion", o->quaternion,
                  "tumble: initial attitude as the unit quaternion W,X,Y,Z taking body vectors into ECI "
                  "(default 1,0,0,0)")
      ->expected(4)
      ->delimiter(',');
  cmd->add_option("--rate-deg-s", o->rate_deg_s, "tumble: constant body rate X,Y,Z in body axes, deg/s (required)")
      ->expected(3)
      ->delimiter(',');
  o->model.add_to(*cmd);
  cmd->add_option("--csv", o->csv,
                  "Write the samples to FILE: '# ' lines with the orbit, attitude, model and sampling, then the "
                  "columns t_s,utc,lat_deg,lon_deg,height_m,bx_uT,by_uT,bz_uT,b_uT")
      ->type_name("FILE");
  cmd->add_flag("--json", o->json,
                "Print one JSON object (orbit, attitude, model, sampling, samples with the CSV's keys) instead of "
                "the summary");
  cmd->footer(
      "Without --json: a summary, and the samples as a table unless --csv is given.\n\n"
      "Exit codes: 0 ok; 1 other failure (e.g. the --csv file cannot be written); 2 bad usage, bad elements "
      "(e < 0 or >= 1, perigee below the surface, inclination outside [0, 180]), step or playback step <= 0, a "
      "bad time, attitude or model, or a point outside the model's validity without --allow-extrapolation.\n\n"
      "Examples:\n"
      "  harness orbit --altitude-km 500 --inclination-deg 97.4 --epoch 2025-08-01T00:00:00Z --duration-s 5700 "
      "--step-s 10 --playback-step-s 1 --csv orbit.csv\n"
      "  harness orbit --altitude-km 550 --inclination-deg 53 --duration-s 600 --step-s 60 --attitude tumble "
      "--rate-deg-s 0,0,2 --json");
  registry.add(cmd, [o] { return run(*o); });
}

}  // namespace hh::cli
