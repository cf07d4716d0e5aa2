// harness characterize: measure the coil matrix and the ambient field with a reference magnetometer.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/LU>
#include <fmt/format.h>

#include "cage/characterization.hpp"
#include "cage/sim/ideal_reference.hpp"
#include "cage/sim/simulated_cage.hpp"
#include "common/clock.hpp"
#include "common/errors.hpp"
#include "common/stop_signal.hpp"
#include "common/time_format.hpp"
#include "common/toml_config.hpp"
#include "harness/cage_cli.hpp"
#include "harness/command_registry.hpp"
#include "harness/exit_codes.hpp"
#include "runner/campaign_sim_config.hpp"
#include "runner/magnetometer_reference.hpp"
#include "runner/rig.hpp"
#include "scenarios/scenario.hpp"

namespace hh::cli {
namespace {

struct CharacterizeOptions {
  std::string cage_file;
  std::string reference;
  std::string reference_calibration;
  bool sim = false;
  std::string bridge;
  std::string i2c_dev;
  std::string out;
  std::string sim_config;
  int samples = 20;
  double current_fraction = 0.5;
  std::optional<std::uint64_t> seed;
};

std::string read_text(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open file", file));
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

cage::sim::SimParameters sim_parameters(const CharacterizeOptions& o) {
  cage::sim::SimParameters p;
  if (!o.sim_config.empty()) {
    const TomlDocument doc = TomlDocument::load(o.sim_config);
    // The file may hold the sensors' sections too; only [cage] is ours.
    if (const auto section = doc.root().optional_section("cage"))
      p = cage::sim::SimParameters::from_section(*section);
  }
  if (o.seed) p.seed = *o.seed;
  return p;
}

void print_fit(const cage::CoilModelFit& fit, const cage::CageConfig& config, const std::string& reference,
               const cage::sim::SimTruth* truth, double now_s) {
  fmt::print("characterised cage '{}' against '{}': {} points, residual RMS [{:.4f}, {:.4f}, {:.4f}] µT\n",
             config.name, reference, fit.points, fit.residual_rms_uT.x(), fit.residual_rms_uT.y(),
             fit.residual_rms_uT.z());
  fmt::print("coil matrix (µT/A) ± 1σ:                             was:\n");
  for (int r = 0; r < 3; ++r) {
    fmt::print("  ");
    for (int c = 0; c < 3; ++c)
      fmt::print("{:9.4f} ±{:7.4f} ", fit.matrix_uT_per_A(r, c), fit.matrix_sigma_uT_per_A(r, c));
    fmt::print("   ");
    for (int c = 0; c < 3; ++c) fmt::print("{:9.4f}", config.coil_matrix_uT_per_A(r, c));
    fmt::print("\n");
  }
  fmt::print("ambient (µT): [{:.4f} ±{:.4f}, {:.4f} ±{:.4f}, {:.4f} ±{:.4f}]", fit.ambient_uT.x(),
             fit.ambient_sigma_uT.x(), fit.ambient_uT.y(), fit.ambient_sigma_uT.y(), fit.ambient_uT.z(),
             fit.ambient_sigma_uT.z());
  if (config.given_ambient_uT)
    fmt::print("   was [{:.4f}, {:.4f}, {:.4f}]", config.given_ambient_uT->x(), config.given_ambient_uT->y(),
               config.given_ambient_uT->z());
  else if (config.model_ambient_uT)
    fmt::print("   model {} gives [{:.4f}, {:.4f}, {:.4f}]", config.ambient_model->model,
               config.model_ambient_uT->x(), config.model_ambient_uT->y(), config.model_ambient_uT->z());
  fmt::print("\n");
  if (truth) {
    // What the fit can recover: the coil matrix as seen through each supply's gain error, and the ambient now.
    const auto& t = *truth;
    Eigen::Matrix3d seen = t.coil_matrix_uT_per_A;
    for (int j = 0; j < 3; ++j) seen.col(j) *= t.supplies[static_cast<std::size_t>(j)].gain;
    const double matrix_err = (fit.matrix_uT_per_A - seen).cwiseAbs().maxCoeff();
    const double ambient_err = (fit.ambient_uT - t.ambient_uT(now_s)).cwiseAbs().maxCoeff();
    fmt::print(
        "simulator truth (matrix × supply gains; ambient now): largest matrix error {:.4f} µT/A, largest "
        "ambient error {:.4f} µT\n",
        matrix_err, ambient_err);
  }
}

void progress_line(std::size_t done, std::size_t total, const cage::CharacterizationPoint& pt) {
  fmt::print(stderr,
             "harness: characterize {}/{}: I = [{:+.3f}, {:+.3f}, {:+.3f}] A -> B = [{:.3f}, {:.3f}, {:.3f}] µT\n",
             done, total, pt.currents_A.x(), pt.currents_A.y(), pt.currents_A.z(), pt.mean_field_uT.x(),
             pt.mean_field_uT.y(), pt.mean_field_uT.z());
}

// A magnetometer reference: the same rig as a campaign's (the cage's supplies and the sensor on its bus, real
// or simulated), the sensor's readings mapped into the cage frame by an independent calibration.
std::vector<cage::CharacterizationPoint> characterize_with_sensor(
    const CharacterizeOptions& o, const cage::CageConfig& config, const cage::CharacterizationOptions& options,
    std::string& reference_name, std::optional<cage::sim::SimTruth>& truth, double& now_s) {
  scenarios::Scenario scenario;
  scenario.name = "characterize";
  scenario.file = o.cage_file;
  scenarios::SensorPlan plan;
  plan.name = o.reference;
  plan.address = o.reference == "rm3100" ? 0x20 : 0x30;
  scenario.sensors.push_back(plan);
  scenario.bus = o.i2c_dev.empty() ? "mcp2221" : "i2c-dev:" + o.i2c_dev;
  scenario.bridge_serial = o.bridge;
  std::unique_ptr<runner::Rig> rig;
  if (o.sim) {
    runner::SimOptions sim;
    sim.config = runner::load_campaign_sim_config(
        o.sim_config.empty() ? std::nullopt : std::optional<std::filesystem::path>(o.sim_config));
    if (o.seed) sim.seed = *o.seed;
    rig = runner::Rig::simulated(config, scenario, sim, stderr_event_sink());
  } else {
    if (o.reference_calibration == "truth")
      throw InputError("--reference-calibration truth: only a simulated sensor (--sim) has a known truth");
    rig = runner::Rig::lab(config, scenario, stderr_event_sink());
  }
  runner::ReferenceCalibration calibration;
  if (o.reference_calibration == "truth") {
    // What a certified reference with a known mounting gives: the chip's own K and b, inverted.
    const auto j = rig->truth().at("sensor." + o.reference);
    Eigen::Matrix3d K;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) K(r, c) = j["K"][static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
    const Eigen::Vector3d b(j["b_uT"][0], j["b_uT"][1], j["b_uT"][2]);
    calibration.Kc = K.inverse();
    calibration.bc = -calibration.Kc * b;
    calibration.source = "the simulator's truth";
  } else {
    calibration = runner::load_reference_calibration(o.reference_calibration, o.reference);
  }
  runner::MagnetometerReference reference(*rig->sensors().at(o.reference), calibration);
  reference_name = reference.name();
  auto points = cage::run_characterization(rig->cage(), reference, options, progress_line);
  if (const auto* sim = rig->simulated_cage()) truth = sim->truth();
  now_s = rig->clock().now_s();
  return points;
}

int run_characterize(const CharacterizeOptions& o) {
  const cage::CageConfig config = load_cage_with_ambient(o.cage_file);
  const bool sensor = o.reference == "rm3100" || o.reference == "mmc5983";
  if (o.reference != "sim" && !sensor)
    throw InputError(fmt::format("--reference '{}': choose sim, rm3100 or mmc5983", o.reference));
  if (sensor && o.reference_calibration.empty())
    throw InputError(
        fmt::format("--reference {}: a magnetometer reference needs its calibration in the cage frame, "
                    "made independently of this cage (--reference-calibration FILE, or truth with --sim)",
                    o.reference));
  if (!sensor && (o.sim || !o.reference_calibration.empty() || !o.bridge.empty() || !o.i2c_dev.empty()))
    throw InputError(
        "--reference sim is always simulated and takes no --sim, --reference-calibration, --bridge or "
        "--i2c-dev");
  if (o.samples < 2) throw InputError(fmt::format("--samples {}: at least 2", o.samples));
  if (!(o.current_fraction > 0 && o.current_fraction <= 1))
    throw InputError(fmt::format("--current-fraction {}: must be in (0, 1]", o.current_fraction));
  const std::string original = read_text(o.cage_file);
  stop_signal::install();

  cage::CharacterizationOptions options;
  options.samples_per_point = o.samples;
  options.current_fraction = o.current_fraction;
  std::vector<cage::CharacterizationPoint> points;
  std::string reference_name;
  std::optional<cage::sim::SimTruth> truth;
  double now_s = 0;
  if (sensor) {
    points = characterize_with_sensor(o, config, options, reference_name, truth, now_s);
  } else {
    // The simulated cage in-process, in virtual time: fast, and its truth is known.
    VirtualClock clock;
    const cage::sim::SimParameters params = sim_parameters(o);
    cage::sim::SimulatedCage sim(config, params, clock);
    cage::sim::IdealReference reference(sim, clock, params.reference_noise_uT, params.seed + 17);
    {
      cage::Cage cage(sim.client_config(config), clock, stderr_event_sink());
      points = cage::run_characterization(cage, reference, options, progress_line);
    }
    reference_name = reference.name();
    truth = sim.truth();
    now_s = clock.now_s();
  }
  const cage::CoilModelFit fit = cage::fit_coil_model(points);
  print_fit(fit, config, reference_name, truth ? &*truth : nullptr, now_s);
  const std::string comment = fmt::format(
      "Characterised {} with `harness characterize` against '{}': {} points x {} samples,\n"
      "residual RMS [{:.4f}, {:.4f}, {:.4f}] µT. Uncertainties are 1 sigma.",
      utc_iso8601(std::chrono::system_clock::now()), reference_name, fit.points, o.samples, fit.residual_rms_uT.x(),
      fit.residual_rms_uT.y(), fit.residual_rms_uT.z());
  const std::string text =
      cage::updated_cage_config_text(original, o.out.empty() ? o.cage_file : o.out, fit, comment);
  if (o.out.empty()) {
    fmt::print("(no --out: nothing written; the new [coil] table would be:)\n");
    const auto begin = text.find("[coil]");
    const auto end = text.find("\n[", begin + 1);
    fmt::print("{}\n", text.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
  } else {
    const std::string tmp = o.out + ".tmp";
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) throw InputError(fmt::format("--out {}: cannot write", o.out));
      out << text;
      if (!out.flush()) throw InputError(fmt::format("--out {}: write error", o.out));
    }
    std::filesystem::rename(tmp, o.out);
    fmt::print("wrote {}\n", o.out);
  }
  return exit_code::ok;
}

}  // namespace

void add_characterize_command(CLI::App& app, CommandRegistry& registry) {
  auto o = std::make_shared<CharacterizeOptions>();
  CLI::App* c = app.add_subcommand(
      "characterize",
      "Drive a design of current combinations (zero, each axis +/-, each pair of axes), read a reference "
      "magnetometer, fit the coil matrix and ambient field by least squares (residuals, 1-sigma uncertainties) and "
      "write the updated cage configuration.");
  c->add_option("--cage", o->cage_file, "Cage configuration (TOML)")->required();
  c->add_option("--reference", o->reference,
                "Reference magnetometer: 'sim' (the simulated cage in-process with its ideal reference: the true "
                "field plus noise, in virtual time), or 'rm3100' / 'mmc5983' on the bridge (with --sim: the "
                "simulated cage and chips), read through --reference-calibration")
      ->required();
  c->add_option("--reference-calibration", o->reference_calibration,
                "FILE|truth: the magnetometer's calibration into the cage frame, made independently of this cage: "
                "JSON with Kc (3 rows) and bc (µT), or a campaign's results.json (its vector calibration of the "
                "sensor); 'truth' with --sim uses the simulated chip's true parameters");
  c->add_flag("--sim", o->sim, "with a magnetometer reference: the simulated cage and chips instead of the hardware");
  c->add_option("--bridge", o->bridge, "SERIAL: the MCP2221A to use when several are attached (lab)");
  c->add_option("--i2c-dev", o->i2c_dev, "/dev/i2c-N: read the magnetometer through Linux i2c-dev instead (lab)");
  c->add_option("--out", o->out, "Write the updated configuration here (default: print the new [coil] table only)");
  c->add_option("--samples", o->samples, "Reference samples averaged per design point (default 20)");
  c->add_option("--current-fraction", o->current_fraction,
                "Design amplitude as a fraction of each axis's max_current_A (default 0.5; also kept within 60 % of "
                "max_field_uT for a pair of axes)");
  c->add_option("--sim-config", o->sim_config,
                "Simulation config file; its [cage] section sets the simulator's truth");
  c->add_option("--seed", o->seed, "Seed of the simulation (overrides the file's)");
  c->footer(
      "Exit codes: 0 fitted (and written with --out); 1 other failure; 2 bad usage, configuration or reference "
      "calibration, or a design point beyond a limit (nothing energised); 4 a device or bus failed, or five "
      "flagged reference samples in a row (de-energised first); 128+N stopped by signal N (de-energised "
      "first).\n\n"
      "Examples:\n"
      "  harness characterize --cage cage/examples/sim.toml --reference sim --out characterized.toml\n"
      "  harness characterize --cage cage/examples/sim.toml --reference rm3100 --sim --reference-calibration truth");
  registry.add(c, [o] { return run_characterize(*o); });
}

}  // namespace hh::cli
