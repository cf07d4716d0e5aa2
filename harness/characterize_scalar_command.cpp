// SPDX-License-Identifier: MIT
#include "harness/characterize_scalar_command.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include <fmt/format.h>

#include "cage/characterization.hpp"
#include "cage/characterization_check.hpp"
#include "cage/scalar_characterization.hpp"
#include "common/diagnostic_output.hpp"
#include "common/errors.hpp"
#include "common/file_text.hpp"
#include "common/stop_signal.hpp"
#include "common/time_format.hpp"
#include "harness/cage_cli.hpp"
#include "harness/characterization_output.hpp"
#include "harness/exit_codes.hpp"
#include "runner/characterize_cage_scalar.hpp"

namespace hh::cli {
namespace {

constexpr double arcsec_per_rad = 180.0 * 3600.0 / 3.14159265358979323846;

void progress_line(std::size_t done, std::size_t total, const cage::ScalarPoint& pt) {
  diag::print(stderr, "harness: characterize {}/{}: I = [{:+.3f}, {:+.3f}, {:+.3f}] A -> |B| = {:.5f} µT\n", done,
              total, pt.currents_A.x(), pt.currents_A.y(), pt.currents_A.z(), pt.magnitude_uT);
}

void print_result(const runner::ScalarCharacterizeResult& result, const cage::CageConfig& config) {
  const cage::ScalarCoilFit& fit = result.fit;
  const cage::CageConsistency& consistency = result.consistency;
  const cage::CoilConstantsAndAngles configured = cage::coil_constants_and_angles(config.coil_matrix_uT_per_A);
  diag::print(stdout,
              "scalar characterisation of cage '{}' against {} (the joint estimator, cage alone; ambient drift "
              "degree {}): {} points, |B| residual RMS {:.3f} nT, chi2 {:.1f} for {} dof (p = {:.3g})\n",
              config.name, result.reference_name, result.drift_degree, fit.points, fit.residual_rms_nT, fit.chi2,
              fit.dof, fit.chi2_p);
  const char* axes[] = {"x", "y", "z"};
  const char* pairs[] = {"x-y", "x-z", "y-z"};
  // The fit against the configuration, in the fit's own σ (the statement's judgement follows); a σ below 1 ppm
  // (an ideal reference) keeps two digits.
  const auto ppm = [](double v) { return v >= 1 ? fmt::format("{:.0f}", v) : fmt::format("{:.2g}", v); };
  for (int j = 0; j < 3; ++j) {
    const double c = configured.coil_constant_uT_per_A(j);
    diag::print(stdout, "  coil constant {}: {:.5f} ± {:.5f} µT/A (configured {:.5f}: {:+.1f} ± {} ppm)\n", axes[j],
                fit.geometry.coil_constant_uT_per_A(j), fit.coil_constant_sigma_uT_per_A(j), c,
                1e6 * (fit.geometry.coil_constant_uT_per_A(j) - c) / c,
                ppm(1e6 * fit.coil_constant_sigma_uT_per_A(j) / c));
  }
  for (int q = 0; q < 3; ++q)
    diag::print(stdout, "  orthogonality {}: {:+.1f} ± {:.1f} arcsec (configured {:+.1f}: {:+.1f} ± {:.1f} arcsec)\n",
                pairs[q], fit.geometry.orthogonality_rad(q) * arcsec_per_rad,
                fit.orthogonality_sigma_rad(q) * arcsec_per_rad, configured.orthogonality_rad(q) * arcsec_per_rad,
                (fit.geometry.orthogonality_rad(q) - configured.orthogonality_rad(q)) * arcsec_per_rad,
                fit.orthogonality_sigma_rad(q) * arcsec_per_rad);
  diag::print(stdout, "the configured cage is {} with it (chi2 {:.1f} for 6, p = {:.3g}): {}\n",
              consistency.consistent ? "consistent" : "NOT consistent", consistency.chi2, consistency.chi2_p,
              consistency.basis);
  if (const auto& truth = result.truth) {
    const cage::CoilConstantsAndAngles t = cage::coil_constants_and_angles(truth->coil_matrix_uT_per_A);
    diag::print(stdout,
                "simulator truth: coil constants [{:.5f}, {:.5f}, {:.5f}] µT/A, orthogonality [{:+.1f}, {:+.1f}, "
                "{:+.1f}] arcsec (supply gains [{:.6f}, {:.6f}, {:.6f}] scale what the fit sees)\n",
                t.coil_constant_uT_per_A(0), t.coil_constant_uT_per_A(1), t.coil_constant_uT_per_A(2),
                t.orthogonality_rad(0) * arcsec_per_rad, t.orthogonality_rad(1) * arcsec_per_rad,
                t.orthogonality_rad(2) * arcsec_per_rad, truth->supplies[0].gain, truth->supplies[1].gain,
                truth->supplies[2].gain);
  }
}

}  // namespace

int run_characterize_scalar(const ScalarCharacterizeArgs& r) {
  if (r.samples < 2) throw InputError(fmt::format("--samples {}: at least 2", r.samples));
  if (!(r.current_fraction > 0 && r.current_fraction <= 1))
    throw InputError(fmt::format("--current-fraction {}: must be in (0, 1]", r.current_fraction));
  runner::ScalarCharacterizeRequest request;
  request.cage = load_cage_with_ambient(r.cage_file);
  request.spec = r.spec;
  if (!r.sim_config.empty()) request.sim_config = r.sim_config;
  if (!r.sim_profile.empty()) request.sim_profile = r.sim_profile;
  request.seed = r.seed;
  request.samples = r.samples;
  request.current_fraction = r.current_fraction;
  const cage::CageConfig& config = request.cage;
  const std::string original = read_text_file(r.cage_file);
  if (!r.out.empty()) check_cage_output_file(r.out);  // before anything is energised
  stop_signal::install();
  const runner::ScalarCharacterizeResult result =
      runner::characterize_cage_scalar(request, stderr_event_sink(), progress_line);
  const cage::ScalarCoilFit& fit = result.fit;
  const std::string& name = result.reference_name;
  print_result(result, config);
  double sum2 = 0;
  for (const auto& p : result.points) sum2 += p.magnitude_uT * p.magnitude_uT;
  cage::refuse_absurd_characterization(
      fit.matrix_uT_per_A, fit.ambient_uT, config.coil_matrix_uT_per_A, fit.residual_rms_nT * 1e-3,
      std::sqrt(sum2 / static_cast<double>(std::max<std::size_t>(1, result.points.size()))),
      "the scalar characterisation against " + name);

  const std::string when = utc_iso8601(std::chrono::system_clock::now());
  const std::string source =
      fmt::format("scalar characterisation {} against {} ({} points x {} readings, joint estimator)", when, name,
                  fit.points, r.samples);
  const cage::CageUncertainty uncertainty = cage::scalar_characterized_uncertainty(fit, config.uncertainty, source);
  const std::string comment = fmt::format(
      "Characterised {} with `harness characterize` against {} from |B| alone (the joint estimator, cage alone):\n"
      "coil constants and axis angles measured; the orientation of the whole is the configured one's.\n"
      "|B| residual RMS {:.3f} nT. Uncertainties are 1 sigma ([uncertainty] below).",
      when, name, fit.residual_rms_nT);
  const std::string text = cage::updated_cage_config_text(original, r.out.empty() ? r.cage_file : r.out,
                                                          fit.matrix_uT_per_A, fit.ambient_uT, uncertainty, comment);
  return emit_characterized_config(text, r.out);
}

}  // namespace hh::cli
