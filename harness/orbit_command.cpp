// SPDX-License-Identifier: MIT
// harness orbit: the geomagnetic field along an orbit, in the satellite's body frame (what the cage replays),
// from Keplerian elements or a TLE (SGP4).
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

#include "common/echo.hpp"
#include "common/errors.hpp"
#include "common/time_format.hpp"
#include "common/version.hpp"
#include "harness/command_registry.hpp"
#include "harness/exit_codes.hpp"
#include "harness/magnetic_model_options.hpp"
#include "scenarios/orbit.hpp"
#include "scenarios/tle.hpp"

namespace hh::cli {
namespace {
using scenarios::AttitudeMode;

struct OrbitOptions {
  std::optional<double> altitude_km, semi_major_axis_km;
  std::optional<double> inclination_deg;
  double eccentricity = 0, raan_deg = 0, arg_perigee_deg = 0, mean_anomaly_deg = 0;
  std::string epoch, start;
  bool epoch_given = false, start_given = false;  // --epoch "" is a mistake, not "now" (as field --time "")
  bool j2 = false;
  double duration_s = 0, step_s = 0;
  std::optional<double> playback_step_s;
  std::string tle_file;
  std::vector<std::string> tle_lines;
  std::vector<double> polar_motion_arcsec;
  std::vector<std::string> element_options_given;  // Kepler options on the command line, refused with a TLE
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
    case AttitudeMode::file:
      return fmt::format("file {} ({} rows, {}; body-to-ECI quaternions w,x,y,z, slerp between rows)",
                         a.history->file_name(), a.history->rows(), a.history->span_text());
  }
  return "";
}

// A model limit the file does not state is written as null.
nlohmann::ordered_json limit(double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nullptr; }

// "sdp4" when the period (of Brouwer's mean motion) is 225 min or more: the deep-space terms apply.
std::string sgp4_variant(const scenarios::Tle& t) { return scenarios::Sgp4(t).deep_space() ? "sdp4" : "sgp4"; }

struct Run {
  scenarios::OrbitElements elements;  // the Kepler orbit, or
  std::optional<scenarios::Tle> tle;  // the TLE
  scenarios::PolarMotion polar_motion;
  scenarios::Attitude attitude;
  scenarios::ModelTime start;
  scenarios::OrbitSampling sampling;
  std::vector<scenarios::OrbitFieldSample> samples;
};

std::string orbit_line(const Run& r) {
  if (r.tle) {
    const scenarios::Tle& t = *r.tle;
    return fmt::format(
        "orbit: tle satellite={} name=\"{}\" epoch={} propagator={} frame=TEME inclination_deg={} raan_deg={} "
        "eccentricity={} arg_perigee_deg={} mean_anomaly_deg={} mean_motion_rev_day={} bstar={} period_s={:.3f} "
        "polar_motion_arcsec={},{}",
        t.satellite_number, t.name, utc_iso8601(t.epoch_utc), sgp4_variant(t), t.inclination_deg, t.raan_deg,
        t.eccentricity, t.arg_perigee_deg, t.mean_anomaly_deg, t.mean_motion_rev_day, t.bstar_per_earth_radius,
        86400.0 / t.mean_motion_rev_day, r.polar_motion.xp_arcsec, r.polar_motion.yp_arcsec);
  }
  const auto& e = r.elements;
  return fmt::format(
      "orbit: semi_major_axis_km={:.3f} altitude_km={:.3f} eccentricity={} inclination_deg={} "
      "raan_deg={} arg_perigee_deg={} mean_anomaly_deg={} epoch={} j2={} period_s={:.3f}",
      e.semi_major_axis_m / 1e3, e.altitude_m() / 1e3, e.eccentricity, e.inclination_deg, e.raan_deg,
      e.arg_perigee_deg, e.mean_anomaly_deg, scenarios::utc_text(e.epoch), e.j2_secular, e.period_s());
}

std::vector<std::string> header_lines(const Run& r, const scenarios::MagneticFieldModel& m) {
  return {
      fmt::format("harness orbit, harness {}", version_string()),
      orbit_line(r),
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

nlohmann::ordered_json orbit_json(const Run& r) {
  if (r.tle) {
    const scenarios::Tle& t = *r.tle;
    return {{"propagator", sgp4_variant(t)},
            {"frame", "TEME"},
            {"tle", {{"name", t.name}, {"line1", t.line1}, {"line2", t.line2}}},
            {"satellite_number", t.satellite_number},
            {"international_designator", t.international_designator},
            {"epoch_utc", utc_iso8601(t.epoch_utc)},
            {"inclination_deg", t.inclination_deg},
            {"raan_deg", t.raan_deg},
            {"eccentricity", t.eccentricity},
            {"arg_perigee_deg", t.arg_perigee_deg},
            {"mean_anomaly_deg", t.mean_anomaly_deg},
            {"mean_motion_rev_day", t.mean_motion_rev_day},
            {"bstar_per_earth_radius", t.bstar_per_earth_radius},
            {"period_s", 86400.0 / t.mean_motion_rev_day},
            {"polar_motion_arcsec", {r.polar_motion.xp_arcsec, r.polar_motion.yp_arcsec}}};
  }
  const auto& e = r.elements;
  return {{"propagator", "kepler"},
          {"semi_major_axis_m", e.semi_major_axis_m},
          {"altitude_m", e.altitude_m()},
          {"eccentricity", e.eccentricity},
          {"inclination_deg", e.inclination_deg},
          {"raan_deg", e.raan_deg},
          {"arg_perigee_deg", e.arg_perigee_deg},
          {"mean_anomaly_deg", e.mean_anomaly_deg},
          {"epoch_utc", scenarios::utc_text(e.epoch)},
          {"epoch_decimal_year", e.epoch.decimal_year},
          {"j2_secular", e.j2_secular},
          {"period_s", e.period_s()},
          {"polar_motion_arcsec", {r.polar_motion.xp_arcsec, r.polar_motion.yp_arcsec}}};
}

void print_json(const Run& r, const scenarios::MagneticFieldModel& m) {
  nlohmann::ordered_json j;
  j["orbit"] = orbit_json(r);
  nlohmann::ordered_json attitude = {{"mode", std::string(scenarios::to_string(r.attitude.mode))}};
  if (r.attitude.mode == AttitudeMode::tumble) {
    const auto& q = r.attitude.initial_body_to_eci;
    attitude["initial_quaternion_wxyz"] = {q.w(), q.x(), q.y(), q.z()};
    attitude["body_rate_deg_s"] = {r.attitude.body_rate_deg_s.x(), r.attitude.body_rate_deg_s.y(),
                                   r.attitude.body_rate_deg_s.z()};
  }
  if (r.attitude.mode == AttitudeMode::file) {
    const auto& h = *r.attitude.history;
    attitude["file"] = h.file_name();
    attitude["rows"] = h.rows();
    attitude["time_column"] = h.time_base() == scenarios::AttitudeHistory::TimeBase::utc ? "utc" : "t_s";
    attitude["span"] = h.span_text();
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

// The Kepler orbit from the element options.
scenarios::OrbitElements kepler_elements(const OrbitOptions& o) {
  if (o.altitude_km.has_value() == o.semi_major_axis_km.has_value())
    throw InputError("give exactly one of --altitude-km and --semi-major-axis-km (or --tle / --tle-lines)");
  if (!o.inclination_deg) throw InputError("--inclination-deg is required for a Kepler orbit (or give --tle)");
  if (o.epoch_given && o.epoch.empty()) throw InputError("--epoch '': give a time, or leave --epoch out for now");
  scenarios::OrbitElements e;
  e.semi_major_axis_m =
      o.altitude_km ? scenarios::earth_equatorial_radius_m() + *o.altitude_km * 1e3 : *o.semi_major_axis_km * 1e3;
  e.eccentricity = o.eccentricity;
  e.inclination_deg = *o.inclination_deg;
  e.raan_deg = o.raan_deg;
  e.arg_perigee_deg = o.arg_perigee_deg;
  e.mean_anomaly_deg = o.mean_anomaly_deg;
  e.epoch = o.epoch.empty() ? scenarios::time_now() : scenarios::parse_time(o.epoch);
  e.j2_secular = o.j2;
  scenarios::validate(e);
  return e;
}

scenarios::Tle tle_from_options(const OrbitOptions& o) {
  if (!o.tle_file.empty() && !o.tle_lines.empty()) throw InputError("give one of --tle FILE and --tle-lines L1 L2");
  if (!o.element_options_given.empty())
    throw InputError(fmt::format("{} does not apply with a TLE: the TLE gives the orbit and its epoch",
                                 o.element_options_given.front()));
  if (!o.tle_file.empty()) return scenarios::read_tle_file(o.tle_file);
  return scenarios::parse_tle(o.tle_lines[0], o.tle_lines[1], "--tle-lines");
}

scenarios::Attitude attitude_from_options(const OrbitOptions& o) {
  if (o.attitude.rfind("file:", 0) == 0) {
    const std::string path = o.attitude.substr(5);
    if (path.empty()) throw InputError("--attitude file: needs a path, e.g. --attitude file:adcs.csv");
    if (!o.rate_deg_s.empty()) throw InputError("--rate-deg-s applies to --attitude tumble only");
    return scenarios::Attitude::from_file(
        std::make_shared<const scenarios::AttitudeHistory>(scenarios::AttitudeHistory::read(path)));
  }
  AttitudeMode mode{};
  try {
    mode = scenarios::attitude_mode_from_string(o.attitude);
  } catch (const InputError&) {
    throw InputError(fmt::format("--attitude {}: must be inertial, nadir, tumble or file:PATH", echo(o.attitude)));
  }
  if (mode == AttitudeMode::file) throw InputError("--attitude file needs its path: --attitude file:PATH");
  if (mode == AttitudeMode::tumble) {
    if (o.rate_deg_s.empty()) throw InputError("--attitude tumble needs --rate-deg-s X,Y,Z");
    return scenarios::Attitude::tumble(
        Eigen::Quaterniond(o.quaternion[0], o.quaternion[1], o.quaternion[2], o.quaternion[3]),
        Eigen::Vector3d(o.rate_deg_s[0], o.rate_deg_s[1], o.rate_deg_s[2]));
  }
  if (!o.rate_deg_s.empty()) throw InputError(fmt::format("--rate-deg-s applies to --attitude tumble only"));
  return mode == AttitudeMode::inertial ? scenarios::Attitude::inertial() : scenarios::Attitude::nadir();
}

int run(const OrbitOptions& o) {
  Run r;
  if (o.start_given && o.start.empty())
    throw InputError("--start '': give a time, or leave --start out to start at the epoch");
  const bool from_tle = !o.tle_file.empty() || !o.tle_lines.empty();
  if (from_tle)
    r.tle = tle_from_options(o);
  else
    r.elements = kepler_elements(o);
  const scenarios::OrbitPropagator orbit =
      r.tle ? scenarios::OrbitPropagator(*r.tle) : scenarios::OrbitPropagator(r.elements);
  const scenarios::ModelTime epoch = orbit.epoch();
  if (!o.polar_motion_arcsec.empty()) r.polar_motion = {o.polar_motion_arcsec[0], o.polar_motion_arcsec[1]};
  scenarios::validate(r.polar_motion);
  r.attitude = attitude_from_options(o);
  scenarios::validate(r.attitude);

  r.start = o.start.empty() ? epoch : scenarios::parse_time(o.start);
  r.sampling = {o.duration_s, o.step_s, o.playback_step_s.value_or(o.step_s)};
  scenarios::validate(r.sampling);

  const scenarios::MagneticFieldModel model = o.model.open();
  r.samples = scenarios::generate_orbit_field(orbit, r.attitude, model, r.start, o.duration_s, o.step_s,
                                              o.model.extrapolation(), r.polar_motion);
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
      "Geomagnetic field along an orbit in the satellite's body frame (µT): a TLE propagated by SGP4 (deep-space "
      "SDP4 terms for periods of 225 min or more) or Keplerian elements (two-body, optional J2 drift of RAAN and "
      "perigee); GMST (and polar motion) to ECEF, WGS84 geodetic position, the field from a GeographicLib model, "
      "rotated by the attitude");
  cmd->add_option("--tle", o->tle_file,
                  "The orbit from a TLE file: two lines, or three with a title line first (CelesTrak's form); "
                  "SGP4 in TEME, WGS72 constants. Instead of the element options")
      ->type_name("FILE");
  cmd->add_option("--tle-lines", o->tle_lines, "The orbit from a TLE's two lines, each one argument (quoted)")
      ->expected(2)
      ->type_name("LINE");
  std::vector<CLI::Option*> elements;
  elements.push_back(cmd->add_option(
      "--altitude-km", o->altitude_km,
      "Kepler: semi-major axis minus the WGS84 equatorial radius (6378.137 km), km; a circular orbit's altitude"));
  elements.push_back(cmd->add_option("--semi-major-axis-km", o->semi_major_axis_km,
                                     "Kepler: semi-major axis, km (instead of --altitude-km)"));
  elements.push_back(
      cmd->add_option("--eccentricity", o->eccentricity, "Kepler: eccentricity in [0, 1) (default 0)"));
  elements.push_back(cmd->add_option("--inclination-deg", o->inclination_deg,
                                     "Kepler: inclination, degrees in [0, 180] (required without a TLE)"));
  elements.push_back(cmd->add_option("--raan-deg", o->raan_deg,
                                     "Kepler: right ascension of the ascending node at the epoch, deg (default 0)"));
  elements.push_back(cmd->add_option("--arg-perigee-deg", o->arg_perigee_deg,
                                     "Kepler: argument of perigee at the epoch, deg (default 0)"));
  elements.push_back(cmd->add_option("--mean-anomaly-deg", o->mean_anomaly_deg,
                                     "Kepler: mean anomaly at the epoch, deg (default 0)"));
  auto* epoch_option =
      cmd->add_option("--epoch", o->epoch,
                      "Kepler: epoch of the elements: decimal year, UTC date or date-time (2025-08-01T00:00:00Z); "
                      "default now (a TLE carries its own)")
          ->type_name("T");
  elements.push_back(epoch_option);
  auto* start_option =
      cmd->add_option("--start", o->start, "Start of the samples (same forms as --epoch); default the epoch")
          ->type_name("T");
  elements.push_back(
      cmd->add_flag("--j2", o->j2, "Kepler: apply the secular J2 drift of RAAN and argument of perigee"));
  cmd->parse_complete_callback([o, epoch_option, start_option, elements] {
    o->epoch_given = epoch_option->count() > 0;
    o->start_given = start_option->count() > 0;
    o->element_options_given.clear();
    for (const CLI::Option* e : elements)
      if (e->count() > 0) o->element_options_given.push_back(e->get_name());
  });
  cmd->add_option("--duration-s", o->duration_s, "Orbit time covered, s (samples at 0, step, ... <= duration)")
      ->required();
  cmd->add_option("--step-s", o->step_s, "Orbit time between samples, s (> 0)")->required();
  cmd->add_option("--playback-step-s", o->playback_step_s,
                  "Cage time each sample is held when replayed, s (> 0; default --step-s, i.e. real time); "
                  "time compression = step / playback step");
  cmd->add_option("--polar-motion-arcsec", o->polar_motion_arcsec,
                  "Polar motion XP,YP in arcseconds (IERS Bulletin A), applied after GMST on the way to ECEF; "
                  "default 0,0")
      ->expected(2)
      ->delimiter(',');
  cmd->add_option("--attitude", o->attitude,
                  "Body frame: inertial (= ECI, TEME for a TLE), nadir (LVLH: +z nadir, +x along velocity), tumble "
                  "(constant body rate from --quaternion), or file:PATH (a CSV of t_s or utc, qw,qx,qy,qz: "
                  "body-to-ECI quaternions, slerp between rows; docs/file-formats.md); default nadir")
      ->type_name("MODE");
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
      "Exit codes: 0 ok; 1 other failure (e.g. the --csv file cannot be written); 2 bad usage, a TLE line that "
      "is malformed (named with its line and columns: format, checksum, line number, catalogue numbers), an SGP4 "
      "error at a sample (decayed, eccentricity out of range: named with its time), bad elements (e < 0 or >= 1, "
      "perigee below the surface, inclination outside [0, 180]), step or playback step <= 0, a bad time, "
      "attitude, attitude file (named with its line) or model, a sample outside the attitude file's span, or a "
      "point outside the model's validity without --allow-extrapolation.\n\n"
      "Examples:\n"
      "  harness orbit --tle iss.tle --duration-s 5580 --step-s 10 --csv iss.csv\n"
      "  harness orbit --tle-lines '1 25544U 98067A   25213.50000000  .00016717  00000-0  30057-3 0  9993' "
      "'2 25544  51.6400 120.5000 0005000  90.0000 270.0000 15.50000000 12345' --duration-s 600 --step-s 60 "
      "--attitude file:adcs.csv --json\n"
      "  harness orbit --altitude-km 500 --inclination-deg 97.4 --epoch 2025-08-01T00:00:00Z --duration-s 5700 "
      "--step-s 10 --playback-step-s 1 --csv orbit.csv\n"
      "  harness orbit --altitude-km 550 --inclination-deg 53 --duration-s 600 --step-s 60 --attitude tumble "
      "--rate-deg-s 0,0,2 --json");
  registry.add(cmd, [o] { return run(*o); });
}

}  // namespace hh::cli
