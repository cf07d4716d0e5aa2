#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/errors.hpp"
#include "common/toml_config.hpp"
#include "scenarios/magnetic_field_model.hpp"
#include "scenarios/orbit.hpp"
#include "scenarios/orbit_toml.hpp"
#include "scenarios/scenario.hpp"
#include "scenarios/sphere_sweep.hpp"

namespace hh::scenarios {
namespace {

const std::vector<std::string> kStepKinds = {"null",        "setpoints",    "sphere_sweep", "magnitude_steps",
                                             "axis_sweeps", "orbit_replay", "ambient_check"};
const std::vector<std::string> kThresholdKeys = {
    "magnitude_rms_uT",    "magnitude_p95_uT", "vector_rms_uT", "vector_p95_uT", "angle_rms_deg",
    "coverage_min",        "drift_max_uT",     "orbit_rms_uT",  "vector_U95_uT", "linearity_max_deviation_uT",
    "zero_field_offset_uT"};

struct Defaults {
  double settle_s = 0.2;
  double dwell_s = 0.2;
  std::optional<int> samples;
};

// Settle, dwell and samples of a step (or the campaign defaults), checked against the sample rate.
struct Timing {
  double settle_s, dwell_s;
  int samples;
};

Timing timing_of(const TomlSection& step, const Defaults& d, double rate_Hz) {
  Timing t{step.number_or("settle_s", d.settle_s), step.number_or("dwell_s", d.dwell_s), 0};
  if (t.settle_s < 0) step.fail("settle_s", "must be >= 0");
  if (!(t.dwell_s > 0)) step.fail("dwell_s", "must be > 0");
  if (step.has("samples")) {
    t.samples = static_cast<int>(step.integer_in("samples", 1, 1000000));
  } else if (d.samples) {
    t.samples = *d.samples;
  } else {
    t.samples = std::max(1, static_cast<int>(std::floor(t.dwell_s * rate_Hz + 1e-9)));
  }
  if (t.samples / rate_Hz > t.dwell_s * (1 + 1e-9))
    step.fail(step.has("samples") ? "samples" : "dwell_s",
              fmt::format("{} samples at {} Hz take {} s, longer than the dwell of {} s", t.samples, rate_Hz,
                          t.samples / rate_Hz, t.dwell_s));
  return t;
}

PlannedSetpoint planned(int step_index, const std::string& kind, const std::string& role, const Eigen::Vector3d& B,
                        const Timing& t, const std::string& origin) {
  PlannedSetpoint p;
  p.step_index = step_index;
  p.step_kind = kind;
  p.role = role;
  p.field_uT = B;
  p.settle_s = t.settle_s;
  p.dwell_s = t.dwell_s;
  p.samples = t.samples;
  p.origin = origin;
  return p;
}

Eigen::Vector3d vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

SensorPlan parse_sensor(const TomlSection& s, const std::string& name) {
  SensorPlan p;
  p.name = name;
  if (name == "rm3100") {
    p.address = static_cast<int>(s.integer_or("address", 0x20));
    if (p.address < 0x20 || p.address > 0x23) s.fail("address", "the RM3100 answers at 0x20 to 0x23 (32 to 35)");
    p.cycle_count = static_cast<int>(s.integer_or("cycle_count", 200));
    if (p.cycle_count < 1 || p.cycle_count > 65535)
      s.fail("cycle_count", "must be in [1, 65535] (PNI recommends 30 to 400)");
  } else {
    p.address = static_cast<int>(s.integer_or("address", 0x30));
    if (p.address != 0x30) s.fail("address", "the MMC5983MA answers only at 0x30 (48)");
    p.bandwidth_Hz = static_cast<int>(s.integer_or("bandwidth_Hz", 100));
    if (p.bandwidth_Hz != 100 && p.bandwidth_Hz != 200 && p.bandwidth_Hz != 400 && p.bandwidth_Hz != 800)
      s.fail("bandwidth_Hz", "must be 100, 200, 400 or 800");
    p.set_reset = s.boolean_or("set_reset", true);
  }
  s.reject_unknown();
  return p;
}

class ModelCache {
 public:
  ModelCache(std::string name, std::optional<std::filesystem::path> dir)
      : name_(std::move(name)), dir_(std::move(dir)) {}
  const MagneticFieldModel& get() {
    if (!model_) model_ = MagneticFieldModel::open(name_, dir_);
    return *model_;
  }
  [[nodiscard]] bool used() const { return model_.has_value(); }

 private:
  std::string name_;
  std::optional<std::filesystem::path> dir_;
  std::optional<MagneticFieldModel> model_;
};

// The magnitude of a sweep: `magnitude_uT = 50`, or `magnitude = "model"` with lat_deg, lon_deg, height_m and
// date: the main-field total intensity there and then.
double sweep_magnitude(const TomlSection& step, ModelCache& models) {
  if (step.has("magnitude_uT")) {
    if (step.has("magnitude")) step.fail("magnitude", "give either magnitude_uT or magnitude = \"model\", not both");
    return step.positive_number("magnitude_uT");
  }
  if (!step.has("magnitude")) step.fail("magnitude_uT", "is required (a number of µT, or magnitude = \"model\")");
  (void)step.choice("magnitude", {"model"});  // the only word accepted
  const double lat = step.number_in("lat_deg", -90, 90), lon = step.number_in("lon_deg", -180, 360);
  const double height = step.number_or("height_m", 0.0);
  const ModelTime t = parse_time_key(step, "date");
  try {
    return models.get().total_field_uT(lat, lon, height, t.decimal_year);
  } catch (const InputError& e) {
    step.fail("date", e.what());
  }
}

}  // namespace

Scenario parse_scenario(const std::string& text, const std::filesystem::path& file) {
  const TomlDocument doc = TomlDocument::parse(text, file.string());
  const TomlSection root = doc.root();
  Scenario sc;
  sc.file = file;
  sc.text = text;

  const TomlSection c = root.section("campaign");
  sc.name = c.string("name");
  if (sc.name.empty() || sc.name.find_first_of("/\\") != std::string::npos)
    c.fail("name", "must be a non-empty name without slashes (it names the run directory)");
  sc.description = c.string_or("description", "");
  if (c.has("cage")) {
    const std::filesystem::path cage = c.string("cage");
    sc.cage_file = cage.is_absolute() ? cage : file.parent_path() / cage;
  }
  sc.sample_rate_Hz = c.has("sample_rate_Hz") ? c.positive_number("sample_rate_Hz") : 50.0;
  const double default_holdout = c.has("holdout") ? c.number_in("holdout", 0.0, 0.9) : 0.2;
  sc.magnetic_model = c.string_or("magnetic_model", std::string(MagneticFieldModel::default_name));
  if (c.has("magnetic_model_dir")) sc.magnetic_model_dir = c.string("magnetic_model_dir");
  sc.bus = c.has("bus") ? c.string("bus") : "mcp2221";
  if (sc.bus != "mcp2221" && sc.bus.rfind("i2c-dev:", 0) != 0)
    c.fail("bus", "must be \"mcp2221\" or \"i2c-dev:/dev/i2c-N\"");
  sc.bridge_serial = c.string_or("bridge", "");
  Defaults defaults;
  if (const auto d = c.optional_section("defaults")) {
    defaults.settle_s = d->number_or("settle_s", defaults.settle_s);
    defaults.dwell_s = d->number_or("dwell_s", defaults.dwell_s);
    if (d->has("samples")) defaults.samples = static_cast<int>(d->integer_in("samples", 1, 1000000));
    d->reject_unknown();
  }
  const TomlSection sensors = c.section("sensors");
  for (const auto& name : sensors.keys()) {
    if (name != "rm3100" && name != "mmc5983")
      sensors.fail(name, "is not a sensor this harness reads (rm3100, mmc5983)");
    sc.sensors.push_back(parse_sensor(sensors.section(name), name));
  }
  if (sc.sensors.empty())
    c.fail("sensors", "names no sensor ([campaign.sensors.rm3100] and/or [campaign.sensors.mmc5983])");
  if (const auto t = c.optional_section("thresholds")) {
    for (const auto& name : t->keys()) {
      const bool configured =
          std::any_of(sc.sensors.begin(), sc.sensors.end(), [&](const SensorPlan& s) { return s.name == name; });
      if (!configured) t->fail(name, "has thresholds but is not in [campaign.sensors]");
      const TomlSection s = t->section(name);
      Thresholds th;
      th.model = s.has("model") ? s.choice("model", {"diagonal", "full", "known_magnitude", "vector"}) : "vector";
      for (const auto& key : s.keys()) {
        if (key == "model") continue;
        if (std::find(kThresholdKeys.begin(), kThresholdKeys.end(), key) == kThresholdKeys.end())
          s.fail(key, fmt::format("is not a threshold (known: {})", fmt::join(kThresholdKeys, ", ")));
        th.limits[key] = s.number(key);
      }
      sc.thresholds[name] = th;
    }
  }
  c.reject_unknown();

  ModelCache models(sc.magnetic_model, sc.magnetic_model_dir);
  std::optional<int> ambient_every;
  std::optional<Timing> ambient_timing;
  std::string ambient_origin;
  int ambient_step = 0;
  const auto steps = root.sections("step");
  if (steps.empty()) root.fail("step", "the scenario has no [[step]]");
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const TomlSection& s = steps[i];
    const int index = static_cast<int>(i);
    const std::string kind = s.choice("kind", kStepKinds);
    const std::string origin = fmt::format("{} (step {}, {})", s.where("kind"), i + 1, kind);
    const Timing t = timing_of(s, defaults, sc.sample_rate_Hz);
    auto add = [&](const std::string& role, const Eigen::Vector3d& B) {
      sc.setpoints.push_back(planned(index, kind, role, B, t, origin));
    };
    if (kind == "null") {
      add("check", Eigen::Vector3d::Zero());
    } else if (kind == "setpoints") {
      for (const auto& v : s.vec3_list("fields_uT")) add("check", vec(v));
    } else if (kind == "sphere_sweep") {
      const int n = static_cast<int>(s.integer_in("directions", 12, 100000));
      const double magnitude = sweep_magnitude(s, models);
      const double holdout = s.has("holdout") ? s.number_in("holdout", 0.0, 0.9) : default_holdout;
      const auto dirs = fibonacci_lattice(n);
      const auto held = holdout_mask(n, holdout);
      for (int k : low_slew_order(dirs))
        add(held[static_cast<std::size_t>(k)] ? "holdout" : "fit", magnitude * dirs[static_cast<std::size_t>(k)]);
    } else if (kind == "magnitude_steps") {
      const Eigen::Vector3d d = vec(s.vec3("direction"));
      if (!(d.norm() > 0)) s.fail("direction", "must not be the zero vector");
      for (double m : s.numbers("magnitudes_uT")) add("check", m * d.normalized());
    } else if (kind == "axis_sweeps") {
      const std::vector<double> magnitudes = s.has("magnitudes_uT")
                                                 ? s.numbers("magnitudes_uT")
                                                 : std::vector<double>{s.positive_number("magnitude_uT")};
      for (double m : magnitudes)
        for (int axis = 0; axis < 3; ++axis)
          for (double sign : {1.0, -1.0}) add("check", sign * m * Eigen::Vector3d::Unit(axis));
    } else if (kind == "orbit_replay") {
      const OrbitSpec spec = parse_orbit_spec(s.section("orbit"));
      const OrbitSampling sampling = parse_orbit_sampling(s);
      const ModelTime start = s.has("start") ? parse_time_key(s, "start") : spec.elements.epoch;
      std::vector<OrbitFieldSample> orbit;
      try {
        orbit = generate_orbit_field(spec.elements, spec.attitude, models.get(), start, sampling.duration_s,
                                     sampling.step_s);
      } catch (const InputError& e) {
        s.fail("orbit", e.what());
      }
      // Each orbit point lasts exactly the playback step: settle, then dwell for the rest of it, so the time
      // compression is step_s / playback_step_s.
      Timing ot = t;
      ot.dwell_s = sampling.playback_step_s - t.settle_s;
      if (!(ot.dwell_s > 0))
        s.fail("settle_s", fmt::format("{} s leaves no dwell within playback_step_s = {} s", t.settle_s,
                                       sampling.playback_step_s));
      if (!s.has("samples") && !defaults.samples)
        ot.samples = std::max(1, static_cast<int>(std::floor(ot.dwell_s * sc.sample_rate_Hz + 1e-9)));
      for (const auto& p : orbit) {
        PlannedSetpoint sp = planned(index, kind, "orbit", p.field_body_uT, ot, origin);
        sp.orbit_t_s = p.t_s;
        sc.setpoints.push_back(sp);
      }
    } else if (kind == "ambient_check") {
      if (s.has("every")) {
        if (ambient_every) s.fail("every", "only one ambient_check step may set 'every'");
        ambient_every = static_cast<int>(s.integer_in("every", 1, 1000000));
        ambient_timing = t;
        ambient_origin = origin;
        ambient_step = index;
      } else {
        PlannedSetpoint p = planned(index, kind, "ambient", Eigen::Vector3d::Zero(), t, origin);
        p.coils_off = true;
        sc.setpoints.push_back(p);
      }
    }
    s.reject_unknown();
  }
  if (models.used()) sc.model_epoch = models.get().epoch_year();

  if (ambient_every) {
    // Coils off before the first set point, after every N, and after the last: the drift is bracketed.
    PlannedSetpoint off =
        planned(ambient_step, "ambient_check", "ambient", Eigen::Vector3d::Zero(), *ambient_timing, ambient_origin);
    off.coils_off = true;
    std::vector<PlannedSetpoint> with;
    with.push_back(off);
    for (std::size_t i = 0; i < sc.setpoints.size(); ++i) {
      with.push_back(sc.setpoints[i]);
      if ((i + 1) % static_cast<std::size_t>(*ambient_every) == 0 && i + 1 < sc.setpoints.size()) with.push_back(off);
    }
    with.push_back(off);
    sc.setpoints = std::move(with);
  }
  if (sc.setpoints.empty()) root.fail("step", "the steps expand to no set point");
  return sc;
}

Scenario load_scenario(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open scenario file", file.string()));
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scenario(text.str(), file);
}

std::string thresholds_json(const Scenario& scenario) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [sensor, t] : scenario.thresholds) {
    j[sensor]["model"] = t.model;
    for (const auto& [key, value] : t.limits) j[sensor][key] = value;
  }
  return j.dump();
}

}  // namespace hh::scenarios
