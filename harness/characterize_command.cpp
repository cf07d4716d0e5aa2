// SPDX-License-Identifier: MIT
// harness characterize: measure the coil matrix and the ambient field with a reference magnetometer.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "cage/characterization.hpp"
#include "cage/characterization_check.hpp"
#include "common/diagnostic_output.hpp"
#include "common/errors.hpp"
#include "common/file_text.hpp"
#include "common/stop_signal.hpp"
#include "common/time_format.hpp"
#include "harness/cage_cli.hpp"
#include "harness/characterization_output.hpp"
#include "harness/characterize_scalar_command.hpp"
#include "harness/command_registry.hpp"
#include "harness/exit_codes.hpp"
#include "runner/characterize_cage.hpp"

namespace hh::cli {
namespace {

// The words of --reference and --reference-calibration besides a sensor, a spec and a file.
constexpr std::string_view kIdealReference = "sim";      // the simulator's ideal reference
constexpr std::string_view kTruthCalibration = "truth";  // the simulated chip's own K and b, inverted

struct CharacterizeOptions {
  std::string cage_file;
  std::string reference;
  std::string reference_calibration;
  std::string reference_uncertainty;
  bool sim = false;
  std::string bridge;
  std::string i2c_dev;
  std::string out;
  std::string sim_config;
  std::string sim_profile;
  int samples = 20;
  double current_fraction = 0.5;
  std::optional<std::uint64_t> seed;
};

void print_fit(const cage::CoilModelFit& fit, const cage::CageConfig& config, const std::string& reference,
               const cage::sim::SimulatedCageTruth* truth, double now_s) {
  diag::print(stdout, "characterised cage '{}' against '{}': {} points, residual RMS [{:.4f}, {:.4f}, {:.4f}] µT\n",
              config.name, reference, fit.points, fit.residual_rms_uT.x(), fit.residual_rms_uT.y(),
              fit.residual_rms_uT.z());
  diag::print(stdout, "coil matrix (µT/A) ± 1σ:                             was:\n");
  for (int r = 0; r < 3; ++r) {
    diag::print(stdout, "  ");
    for (int c = 0; c < 3; ++c)
      diag::print(stdout, "{:9.4f} ±{:7.4f} ", fit.matrix_uT_per_A(r, c), fit.matrix_sigma_uT_per_A(r, c));
    diag::print(stdout, "   ");
    for (int c = 0; c < 3; ++c) diag::print(stdout, "{:9.4f}", config.coil_matrix_uT_per_A(r, c));
    diag::print(stdout, "\n");
  }
  diag::print(stdout, "ambient (µT): [{:.4f} ±{:.4f}, {:.4f} ±{:.4f}, {:.4f} ±{:.4f}]", fit.ambient_uT.x(),
              fit.ambient_sigma_uT.x(), fit.ambient_uT.y(), fit.ambient_sigma_uT.y(), fit.ambient_uT.z(),
              fit.ambient_sigma_uT.z());
  if (config.given_ambient_uT)
    diag::print(stdout, "   was [{:.4f}, {:.4f}, {:.4f}]", config.given_ambient_uT->x(), config.given_ambient_uT->y(),
                config.given_ambient_uT->z());
  else if (config.model_ambient_uT)
    diag::print(stdout, "   model {} gives [{:.4f}, {:.4f}, {:.4f}]", config.ambient_model->model,
                config.model_ambient_uT->x(), config.model_ambient_uT->y(), config.model_ambient_uT->z());
  diag::print(stdout, "\n");
  if (truth) {
    const runner::FitErrors e = runner::fit_errors(fit, *truth, now_s);
    diag::print(stdout,
                "simulator truth (matrix × supply gains; ambient now): largest matrix error {:.4f} µT/A, largest "
                "ambient error {:.4f} µT\n",
                e.matrix_uT_per_A, e.ambient_uT);
  }
}

void progress_line(std::size_t done, std::size_t total, const cage::CharacterizationPoint& pt) {
  diag::print(stderr,
              "harness: characterize {}/{}: I = [{:+.3f}, {:+.3f}, {:+.3f}] A -> B = [{:.3f}, {:.3f}, {:.3f}] µT\n",
              done, total, pt.currents_A.x(), pt.currents_A.y(), pt.currents_A.z(), pt.mean_field_uT.x(),
              pt.mean_field_uT.y(), pt.mean_field_uT.z());
}

int run_characterize(const CharacterizeOptions& o) {
  if (o.reference.starts_with("scalar:")) {
    const std::string spec = o.reference.substr(7);
    if (!o.reference_calibration.empty() || !o.reference_uncertainty.empty() || !o.bridge.empty() ||
        !o.i2c_dev.empty() || (o.sim && !spec.starts_with("sim")))
      throw InputError(
          "--reference scalar:...: the instrument's spec holds its settings (sigma_nT, ...); it takes "
          "no --reference-calibration, --reference-uncertainty, --bridge or --i2c-dev, and --sim only "
          "with scalar:sim");
    return run_characterize_scalar(
        {o.cage_file, spec, o.out, o.sim_config, o.sim_profile, o.seed, o.samples, o.current_fraction});
  }
  const cage::CageConfig config = load_cage_with_ambient(o.cage_file);
  const std::optional<SensorKind> reference_sensor = parse_sensor_kind(o.reference);
  const bool sensor = reference_sensor.has_value();
  if (o.reference != kIdealReference && !sensor)
    throw InputError(fmt::format("--reference '{}': choose sim, rm3100, mmc5983 or scalar:SPEC", o.reference));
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
  const std::string original = read_text_file(o.cage_file);
  if (!o.out.empty()) check_cage_output_file(o.out);  // before anything is energised
  stop_signal::install();

  runner::CharacterizeRequest request;
  request.cage = config;
  request.sensor = reference_sensor;
  if (sensor && o.reference_calibration != kTruthCalibration) request.sensor_calibration = o.reference_calibration;
  request.sim = o.sim;
  request.bus = runner::bus_from_options(o.i2c_dev, o.bridge, 400);
  if (!o.sim_config.empty()) request.sim_config = o.sim_config;
  if (!o.sim_profile.empty()) request.sim_profile = o.sim_profile;
  request.seed = o.seed;
  request.options.samples_per_point = o.samples;
  request.options.current_fraction = o.current_fraction;
  const runner::CharacterizeResult result = runner::characterize_cage(request, stderr_event_sink(), progress_line);
  const cage::CoilModelFit& fit = result.fit;
  const std::string& reference_name = result.reference_name;
  print_fit(fit, config, reference_name, result.truth ? &*result.truth : nullptr, result.end_time_s);
  double sum2 = 0;
  for (const auto& p : result.points) sum2 += p.mean_field_uT.squaredNorm();
  cage::refuse_absurd_characterization(
      fit.matrix_uT_per_A, fit.ambient_uT, config.coil_matrix_uT_per_A, fit.residual_rms_uT.norm(),
      std::sqrt(sum2 / static_cast<double>(std::max<std::size_t>(1, result.points.size()))),
      "the characterisation against " + reference_name);
  const std::string comment = fmt::format(
      "Characterised {} with `harness characterize` against '{}': {} points x {} samples,\n"
      "residual RMS [{:.4f}, {:.4f}, {:.4f}] µT. Uncertainties are 1 sigma.",
      utc_iso8601(std::chrono::system_clock::now()), reference_name, fit.points, o.samples, fit.residual_rms_uT.x(),
      fit.residual_rms_uT.y(), fit.residual_rms_uT.z());
  // The reference's own uncertainty: stated, or exact where it is the simulator's truth.
  std::optional<cage::ReferenceUncertainty> reference_uncertainty;
  if (!o.reference_uncertainty.empty())
    reference_uncertainty = cage::parse_reference_uncertainty(o.reference_uncertainty);
  else if (!sensor || o.reference_calibration == kTruthCalibration)
    reference_uncertainty = cage::ReferenceUncertainty{0, 0, Eigen::Vector3d::Zero(), "exact in simulation"};
  const cage::CageUncertainty uncertainty = cage::vector_characterization_uncertainty(
      fit, reference_uncertainty, config.uncertainty, reference_name, utc_iso8601(std::chrono::system_clock::now()));
  const std::string text =
      cage::updated_cage_config_text(original, o.out.empty() ? o.cage_file : o.out, fit, comment, uncertainty);
  return emit_characterized_config(text, o.out);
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
                "simulated cage and chips), read through --reference-calibration; or scalar:SPEC, a total-field "
                "magnetometer (coil constants and axis angles from |B|): scalar:serial:/dev/ttyUSB1?baud=9600&"
                "column=2&unit=nT&sigma_nT=0.1[&quality_column=3&min_quality=50&window_s=S&range_uT=LO,HI], "
                "or scalar:sim?noise_nT=0.01 (docs/cage-uncertainty.md)")
      ->required();
  c->add_option("--reference-calibration", o->reference_calibration,
                "FILE|truth: the magnetometer's calibration into the cage frame, made independently of this cage: "
                "JSON with Kc (3 rows) and bc (µT), or a campaign's results.json (its vector calibration of the "
                "sensor); 'truth' with --sim uses the simulated chip's true parameters");
  c->add_option("--reference-uncertainty", o->reference_uncertainty,
                "The vector reference's own stated uncertainty (1 sigma, cage frame), carried into the written "
                "[uncertainty]: scale_ppm=N,angle_arcsec=N,offset_nT=N[,source=TEXT]");
  c->add_flag("--sim", o->sim, "with a magnetometer reference: the simulated cage and chips instead of the hardware");
  c->add_option("--bridge", o->bridge, "SERIAL: the MCP2221A to use when several are attached (lab)");
  c->add_option("--i2c-dev", o->i2c_dev, "/dev/i2c-N: read the magnetometer through Linux i2c-dev instead (lab)");
  c->add_option("--out", o->out,
                "Write the updated configuration here (default: print the new [coil] and [uncertainty] tables only)");
  c->add_option("--samples", o->samples, "Reference samples averaged per design point (default 20)");
  c->add_option("--current-fraction", o->current_fraction,
                "Design amplitude as a fraction of each axis's max_current_A (default 0.5; also kept within 60 % of "
                "max_field_uT for a pair of axes)");
  auto* sim_config = c->add_option("--sim-config", o->sim_config,
                                   "Simulation config file; its [cage] section sets the simulator's truth");
  c->add_option("--sim-profile", o->sim_profile,
                "A compiled-in simulation profile instead of --sim-config: ideal, realistic or harsh "
                "(scenarios/sim/NAME.toml; default: the built-in simulation, which is ideal)")
      ->excludes(sim_config);
  c->add_option("--seed", o->seed, "Seed of the simulation (overrides the file's)");
  c->footer(
      "Exit codes: 0 fitted (and written with --out); 1 other failure; 2 bad usage, configuration or reference "
      "calibration, a design point beyond a limit, or an --out that is not a cage file or cannot be written "
      "(nothing energised); 3 the fit is absurd: residual RMS above 1 % of |B|, or a coil constant a factor 2 "
      "from the configured one (nothing written); 4 a device or bus failed, five flagged reference samples in a "
      "row, or a reading refused as implausible (de-energised first); 128+N stopped by signal N (de-energised "
      "first).\n\n"
      "Examples:\n"
      "  harness characterize --cage cage/examples/sim.toml --reference sim --out characterized.toml\n"
      "  harness characterize --cage cage/examples/sim.toml --reference rm3100 --sim --reference-calibration truth");
  registry.add(c, [o] { return run_characterize(*o); });
}

}  // namespace hh::cli
