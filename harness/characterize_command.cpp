// harness characterize: measure the coil matrix and the ambient field with a reference magnetometer.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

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

namespace hh::cli {
namespace {

struct CharacterizeOptions {
  std::string cage_file;
  std::string reference;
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
               const cage::sim::SimulatedCage* sim, double now_s) {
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
  if (sim) {
    // What the fit can recover: the coil matrix as seen through each supply's gain error, and the ambient now.
    const auto& t = sim->truth();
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

int run_characterize(const CharacterizeOptions& o) {
  const cage::CageConfig config = load_cage_with_ambient(o.cage_file);
  if (o.reference != "sim")
    throw InputError(fmt::format(
        "--reference '{}': this build provides only 'sim' (the simulator's ideal reference: the true field plus "
        "noise); real magnetometers plug in through hh::cage::FieldReference once the sensor drivers land",
        o.reference));
  if (o.samples < 2) throw InputError(fmt::format("--samples {}: at least 2", o.samples));
  if (!(o.current_fraction > 0 && o.current_fraction <= 1))
    throw InputError(fmt::format("--current-fraction {}: must be in (0, 1]", o.current_fraction));
  const std::string original = read_text(o.cage_file);
  stop_signal::install();

  // The simulated cage in-process, in virtual time: fast, and its truth is known.
  VirtualClock clock;
  const cage::sim::SimParameters params = sim_parameters(o);
  cage::sim::SimulatedCage sim(config, params, clock);
  cage::sim::IdealReference reference(sim, clock, params.reference_noise_uT, params.seed + 17);
  cage::CharacterizationOptions options;
  options.samples_per_point = o.samples;
  options.current_fraction = o.current_fraction;
  std::vector<cage::CharacterizationPoint> points;
  {
    cage::Cage cage(sim.client_config(config), clock, stderr_event_sink());
    points =
        cage::run_characterization(cage, reference, options, [](std::size_t done, std::size_t total, const auto& pt) {
          fmt::print(
              stderr,
              "harness: characterize {}/{}: I = [{:+.3f}, {:+.3f}, {:+.3f}] A -> B = [{:.3f}, {:.3f}, {:.3f}] µT\n",
              done, total, pt.currents_A.x(), pt.currents_A.y(), pt.currents_A.z(), pt.mean_field_uT.x(),
              pt.mean_field_uT.y(), pt.mean_field_uT.z());
        });
  }
  const cage::CoilModelFit fit = cage::fit_coil_model(points);
  print_fit(fit, config, reference.name(), &sim, clock.now_s());
  const std::string comment = fmt::format(
      "Characterised {} with `harness characterize` against '{}': {} points x {} samples,\n"
      "residual RMS [{:.4f}, {:.4f}, {:.4f}] µT. Uncertainties are 1 sigma.",
      utc_iso8601(std::chrono::system_clock::now()), reference.name(), fit.points, o.samples, fit.residual_rms_uT.x(),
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
                "Reference magnetometer. 'sim': the simulated cage in-process with its ideal reference (true field "
                "plus noise), in virtual time — the only one until the sensor drivers land")
      ->required();
  c->add_option("--out", o->out, "Write the updated configuration here (default: print the new [coil] table only)");
  c->add_option("--samples", o->samples, "Reference samples averaged per design point (default 20)");
  c->add_option("--current-fraction", o->current_fraction,
                "Design amplitude as a fraction of each axis's max_current_A (default 0.5; also kept within 60 % of "
                "max_field_uT for a pair of axes)");
  c->add_option("--sim-config", o->sim_config,
                "Simulation config file; its [cage] section sets the simulator's truth");
  c->add_option("--seed", o->seed, "Seed of the simulation (overrides the file's)");
  registry.add(c, [o] { return run_characterize(*o); });
}

}  // namespace hh::cli
