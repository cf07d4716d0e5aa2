// SPDX-License-Identifier: MIT
// The [campaign] table of a scenario file.
#include <algorithm>

#include <fmt/format.h>

#include "common/errors.hpp"
#include "scenarios/scenario_steps.hpp"

namespace hh::scenarios {
namespace {

SensorPlan parse_sensor(const TomlSection& s, SensorKind sensor) {
  SensorPlan p;
  p.sensor = sensor;
  if (sensor == SensorKind::rm3100) {
    // Checked as the 64-bit integers TOML gives, before any narrowing: 4294967328 is not 0x20.
    const std::int64_t address = s.integer_or("address", 0x20);
    if (address < 0x20 || address > 0x23) s.fail("address", "the RM3100 answers at 0x20 to 0x23 (32 to 35)");
    p.address = static_cast<int>(address);
    const std::int64_t cycle_count = s.integer_or("cycle_count", 200);
    if (cycle_count < 1 || cycle_count > 65535)
      s.fail("cycle_count", "must be in [1, 65535] (PNI recommends 30 to 400)");
    p.cycle_count = static_cast<int>(cycle_count);
  } else {
    if (s.integer_or("address", 0x30) != 0x30) s.fail("address", "the MMC5983MA answers only at 0x30 (48)");
    p.address = 0x30;
    const std::int64_t bandwidth = s.integer_or("bandwidth_Hz", 100);
    if (bandwidth != 100 && bandwidth != 200 && bandwidth != 400 && bandwidth != 800)
      s.fail("bandwidth_Hz", "must be 100, 200, 400 or 800");
    p.bandwidth_Hz = static_cast<int>(bandwidth);
    p.set_reset = s.boolean_or("set_reset", true);
  }
  s.reject_unknown();
  return p;
}

void parse_thresholds(const TomlSection& t, Scenario& sc) {
  for (const auto& name : t.keys()) {
    const bool configured = std::any_of(sc.sensors.begin(), sc.sensors.end(),
                                        [&](const SensorPlan& s) { return to_string(s.sensor) == name; });
    if (!configured) t.fail(name, "has thresholds but is not in [campaign.sensors]");
    const TomlSection s = t.section(name);
    Thresholds th;
    th.model = s.has("model") ? s.word("model", kCampaignModels) : Model::vector;
    if (th.model == Model::joint) th.where = s.where("model");
    for (const auto& key : s.keys()) {
      if (key == "model") continue;
      const std::optional<CheckName> check = parse_threshold_check(key);
      if (!check) {
        std::vector<std::string> known;
        for (const CheckName c : kThresholdChecks) known.emplace_back(to_string(c));
        s.fail(key, fmt::format("is not a threshold (known: {})", fmt::join(known, ", ")));
      }
      // A limit is a size (an RMS, a drift, a coverage share): a negative one could never pass.
      th.limits[*check] = *check == CheckName::coverage_min ? s.number_in(key, 0, 1) : s.number_in(key, 0, 1e9);
    }
    sc.thresholds[name] = th;
  }
}

ReferencePlan parse_reference(const TomlSection& r) {
  ReferencePlan p;
  p.connection = r.string("connection");
  // The characterize option's prefix is accepted too, so that one spec can be pasted between the two.
  if (p.connection.starts_with("scalar:")) p.connection = p.connection.substr(7);
  if (p.connection.empty())
    r.fail("connection",
           "must name the instrument: \"serial:/dev/ttyUSB1?baud=9600&column=2\" or \"sim?noise_nT=0.01\"");
  p.where = fmt::format("{}: key '{}'", r.where("connection"), "campaign.reference.connection");
  if (r.has("readings")) p.readings = static_cast<int>(r.integer_in("readings", 1, 1000));
  if (r.has("scale_sigma_ppm")) p.scale_sigma = 1e-6 * r.number_in("scale_sigma_ppm", 0.0, 1e4);
  if (r.has("min_field_uT")) p.min_field_uT = r.number_in("min_field_uT", 0.0, 1000.0);
  r.reject_unknown();
  return p;
}

}  // namespace

CampaignTable parse_campaign_table(const TomlSection& c, const std::filesystem::path& file, Scenario& sc) {
  CampaignTable table;
  sc.name = c.string("name");
  if (sc.name.empty() || sc.name.find_first_of("/\\") != std::string::npos)
    c.fail("name", "must be a non-empty name without slashes (it names the run directory)");
  sc.description = c.string_or("description", "");
  if (c.has("cage")) {
    const std::filesystem::path cage = c.string("cage");
    sc.cage_file = cage.is_absolute() ? cage : file.parent_path() / cage;
  }
  // Bounded here, in the double TOML gives, before any count is derived from it; the chips' own maxima (which
  // depend on their settings) are checked by the runner against the drivers, as `sensors read` does.
  sc.sample_rate_Hz = c.has("sample_rate_Hz") ? c.positive_number("sample_rate_Hz") : 50.0;
  if (sc.sample_rate_Hz < kMinSampleRate_Hz || sc.sample_rate_Hz > kMaxSampleRate_Hz)
    c.fail("sample_rate_Hz", fmt::format("must be in [{:g}, {:g}] Hz, got {:g}", kMinSampleRate_Hz, kMaxSampleRate_Hz,
                                         sc.sample_rate_Hz));
  if (c.has("mains_Hz")) {
    sc.mains_Hz = c.number("mains_Hz");
    if (sc.mains_Hz != 50 && sc.mains_Hz != 60 && sc.mains_Hz != 0)
      c.fail("mains_Hz",
             fmt::format("must be 50 or 60 (the lab's mains), or 0 (no mains to average), got {:g}", sc.mains_Hz));
  }
  table.default_holdout = c.has("holdout") ? c.number_in("holdout", 0.0, 0.9) : 0.2;
  sc.magnetic_model = c.string_or("magnetic_model", std::string(MagneticFieldModel::default_name));
  if (c.has("magnetic_model_dir")) sc.magnetic_model_dir = c.string("magnetic_model_dir");
  sc.bus = c.has("bus") ? c.string("bus") : "mcp2221";
  if (sc.bus != "mcp2221" && sc.bus.rfind("i2c-dev:", 0) != 0)
    c.fail("bus", "must be \"mcp2221\" or \"i2c-dev:/dev/i2c-N\"");
  sc.bridge_serial = c.string_or("bridge", "");
  if (const auto d = c.optional_section("defaults")) {
    StepDefaults& defaults = table.defaults;
    // Checked here so that an error names the line of [campaign.defaults], not the first step using it.
    if (d->has("settle_s")) defaults.settle_s = d->number_in("settle_s", 0, kMaxStepTime_s);
    if (d->has("dwell_s")) {
      defaults.dwell_s = d->number_in("dwell_s", 0, kMaxStepTime_s);
      if (!(defaults.dwell_s > 0)) d->fail("dwell_s", "must be > 0");
    }
    if (d->has("samples")) defaults.samples = static_cast<int>(d->integer_in("samples", 1, 1000000));
    d->reject_unknown();
  }
  const TomlSection sensors = c.section("sensors");
  for (const auto& name : sensors.keys()) {
    const std::optional<SensorKind> sensor = parse_sensor_kind(name);
    if (!sensor) sensors.fail(name, "is not a sensor this harness reads (rm3100, mmc5983)");
    sc.sensors.push_back(parse_sensor(sensors.section(name), *sensor));
  }
  if (sc.sensors.empty())
    c.fail("sensors", "names no sensor ([campaign.sensors.rm3100] and/or [campaign.sensors.mmc5983])");
  if (const auto t = c.optional_section("thresholds")) parse_thresholds(*t, sc);
  if (const auto r = c.optional_section("reference")) sc.reference = parse_reference(*r);
  for (const auto& [name, th] : sc.thresholds)
    if (th.model == Model::joint && !sc.reference)
      throw InputError(
          fmt::format("{}: key 'campaign.thresholds.{}.model': \"joint\" fits the cage and the sensors "
                      "against a scalar reference: it needs [campaign.reference]",
                      th.where, name));
  c.reject_unknown();
  return table;
}

}  // namespace hh::scenarios
