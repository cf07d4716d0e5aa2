#include "harness/scalar_characterize.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include <fmt/format.h>

#include "cage/characterization.hpp"
#include "cage/scalar_characterization.hpp"
#include "cage/sim/simulated_cage.hpp"
#include "common/clock.hpp"
#include "common/errors.hpp"
#include "common/stop_signal.hpp"
#include "common/time_format.hpp"
#include "common/toml_config.hpp"
#include "harness/cage_cli.hpp"
#include "harness/exit_codes.hpp"
#include "sensors/scalar_reference.hpp"

namespace hh::cli {
namespace {

constexpr double arcsec_per_rad = 180.0 * 3600.0 / 3.14159265358979323846;

std::string read_text(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open file", file));
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void progress_line(std::size_t done, std::size_t total, const cage::ScalarPoint& pt) {
  fmt::print(stderr, "harness: characterize {}/{}: I = [{:+.3f}, {:+.3f}, {:+.3f}] A -> |B| = {:.5f} µT\n", done,
             total, pt.currents_A.x(), pt.currents_A.y(), pt.currents_A.z(), pt.magnitude_uT);
}

void print_result(const cage::ScalarCoilFit& fit, const cage::CageConfig& config, const std::string& name,
                  const cage::CageConsistency& consistency, const cage::sim::SimTruth* truth) {
  const cage::CoilGeometry configured = cage::coil_geometry(config.coil_matrix_uT_per_A);
  fmt::print(
      "scalar characterisation of cage '{}' against {}: {} points, |B| residual RMS {:.3f} nT, chi2 {:.1f} "
      "for {} dof (p = {:.3g})\n",
      config.name, name, fit.points, fit.residual_rms_nT, fit.chi2, fit.dof, fit.chi2_p);
  const char* axes[] = {"x", "y", "z"};
  const char* pairs[] = {"x-y", "x-z", "y-z"};
  for (int j = 0; j < 3; ++j)
    fmt::print("  coil constant {}: {:.5f} ± {:.5f} µT/A (configured {:.5f}: {:+.0f} ± {:.0f} ppm)\n", axes[j],
               fit.geometry.coil_constant_uT_per_A(j), fit.coil_constant_sigma_uT_per_A(j),
               configured.coil_constant_uT_per_A(j), consistency.coil_constant_error_ppm(j),
               consistency.coil_constant_sigma_ppm(j));
  for (int q = 0; q < 3; ++q)
    fmt::print("  orthogonality {}: {:+.1f} ± {:.1f} arcsec (configured {:+.1f}: {:+.1f} ± {:.1f} arcsec)\n",
               pairs[q], fit.geometry.orthogonality_rad(q) * arcsec_per_rad,
               fit.orthogonality_sigma_rad(q) * arcsec_per_rad, configured.orthogonality_rad(q) * arcsec_per_rad,
               consistency.orthogonality_error_arcsec(q), consistency.orthogonality_sigma_arcsec(q));
  fmt::print("the configured cage is {} with it (chi2 {:.1f} for 6, p = {:.3g}): {}\n",
             consistency.consistent ? "consistent" : "NOT consistent", consistency.chi2, consistency.chi2_p,
             consistency.basis);
  if (truth) {
    const cage::CoilGeometry t = cage::coil_geometry(truth->coil_matrix_uT_per_A);
    fmt::print(
        "simulator truth: coil constants [{:.5f}, {:.5f}, {:.5f}] µT/A, orthogonality [{:+.1f}, {:+.1f}, "
        "{:+.1f}] arcsec (supply gains [{:.6f}, {:.6f}, {:.6f}] scale what the fit sees)\n",
        t.coil_constant_uT_per_A(0), t.coil_constant_uT_per_A(1), t.coil_constant_uT_per_A(2),
        t.orthogonality_rad(0) * arcsec_per_rad, t.orthogonality_rad(1) * arcsec_per_rad,
        t.orthogonality_rad(2) * arcsec_per_rad, truth->supplies[0].gain, truth->supplies[1].gain,
        truth->supplies[2].gain);
  }
}

}  // namespace

int run_scalar_characterize(const ScalarCharacterizeRequest& r) {
  const cage::CageConfig config = load_cage_with_ambient(r.cage_file);
  sensors::ScalarReferenceSpec spec = sensors::parse_scalar_reference_spec(r.spec);
  const bool sim = spec.kind == sensors::ScalarReferenceSpec::Kind::sim;
  if (!sim && (!r.sim_config.empty() || r.seed))
    throw InputError("--sim-config and --seed are for a simulated scalar reference (--reference scalar:sim)");
  if (r.samples < 2) throw InputError(fmt::format("--samples {}: at least 2", r.samples));
  if (!(r.current_fraction > 0 && r.current_fraction <= 1))
    throw InputError(fmt::format("--current-fraction {}: must be in (0, 1]", r.current_fraction));
  const std::string original = read_text(r.cage_file);
  stop_signal::install();

  std::vector<cage::ScalarPoint> points;
  std::string name;
  std::optional<cage::sim::SimTruth> truth;
  auto measure = [&](cage::Cage& cage, sensors::ScalarReference& reference) {
    name = reference.name();
    cage::ScalarSampler sampler;
    sampler.name = name;
    sampler.sigma_uT = reference.stated_sigma_uT();
    sampler.read_uT = [&] { return reference.read_magnitude_uT(); };
    sampler.discard_pending = [&] { reference.discard_pending(); };
    points = cage::run_scalar_characterization(cage, sampler, r.samples, r.current_fraction, progress_line);
  };
  if (sim) {
    // The simulated cage in-process, in virtual time; the instrument reads the true field once a second.
    VirtualClock clock;
    cage::sim::SimParameters params;
    if (!r.sim_config.empty())
      if (const auto section = TomlDocument::load(r.sim_config).root().optional_section("cage"))
        params = cage::sim::SimParameters::from_section(*section);
    if (r.seed) params.seed = *r.seed;
    spec.seed += 7919 * params.seed;  // the instrument's noise follows the simulation's seed
    cage::sim::SimulatedCage simulated(config, params, clock);
    auto reference = sensors::make_scalar_reference(spec, [&] {
      clock.sleep_s(1.0);
      return simulated.true_field_uT(clock.now_s());
    });
    {
      cage::Cage cage(simulated.client_config(config), clock, stderr_event_sink());
      measure(cage, *reference);
    }
    truth = simulated.truth();
  } else {
    auto reference = sensors::make_scalar_reference(spec);  // the port opened before anything is energised
    SteadyClock clock;
    cage::Cage cage(config, clock, stderr_event_sink());
    measure(cage, *reference);
  }

  const cage::ScalarCoilFit fit = cage::fit_scalar_coil_model(points, config.coil_matrix_uT_per_A);
  std::vector<cage::ScalarObservation> observations;
  for (const auto& p : points) {
    cage::ScalarObservation o;
    o.currents_A = p.currents_A;
    o.commanded_field_uT = config.coil_matrix_uT_per_A * p.currents_A + config.ambient_uT();
    o.reference_magnitude_uT = p.magnitude_uT;
    o.reference_sigma_uT = p.sigma_uT;
    observations.push_back(o);
  }
  const cage::CageConsistency consistency = cage::check_cage_consistency(config, observations);
  print_result(fit, config, name, consistency, truth ? &*truth : nullptr);

  const std::string when = utc_iso8601(std::chrono::system_clock::now());
  const std::string source = fmt::format("scalar characterisation {} against {} ({} points x {} readings)", when,
                                         name, fit.points, r.samples);
  const cage::CageUncertainty uncertainty = cage::scalar_characterized_uncertainty(fit, config.uncertainty, source);
  const std::string comment = fmt::format(
      "Characterised {} with `harness characterize` against {} from |B| alone:\n"
      "coil constants and axis angles measured; the orientation of the whole is the configured one's.\n"
      "|B| residual RMS {:.3f} nT. Uncertainties are 1 sigma ([uncertainty] below).",
      when, name, fit.residual_rms_nT);
  const std::string text = cage::updated_cage_config_text(original, r.out.empty() ? r.cage_file : r.out,
                                                          fit.matrix_uT_per_A, fit.ambient_uT, uncertainty, comment);
  if (r.out.empty()) {
    fmt::print("(no --out: nothing written; the new [coil] and [uncertainty] tables would be:)\n");
    for (const char* table : {"[coil]", "[uncertainty]"}) {
      const auto begin = text.find(std::string("\n") + table + "\n") + 1;  // the header, not a mention
      const auto end = text.find("\n[", begin + 1);
      fmt::print("{}\n", text.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
    }
    return exit_code::ok;
  }
  const std::string tmp = r.out + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(fmt::format("--out {}: cannot write", r.out));
    out << text;
    if (!out.flush()) throw InputError(fmt::format("--out {}: write error", r.out));
  }
  std::filesystem::rename(tmp, r.out);
  fmt::print("wrote {}\n", r.out);
  return exit_code::ok;
}

}  // namespace hh::cli
