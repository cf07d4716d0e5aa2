// harness calibrate FILE [--model diagonal|full|auto] [--field-magnitude UT] [--robust] [--min-coverage C]
//                        [--noise-sigma UT] [--json]
#include <memory>
#include <optional>
#include <string>

#include <fmt/core.h>

#include "calib/calibrate.hpp"
#include "calib/errors.hpp"
#include "harness/calibration_output.hpp"
#include "harness/command_registry.hpp"
#include "harness/exit_codes.hpp"
#include "harness/samples_csv.hpp"

namespace hh::cli {
namespace {

struct CalibrateArgs {
  std::string file;
  std::string model = "full";
  std::optional<double> field_magnitude_uT;
  bool robust = false;
  std::optional<double> min_coverage;
  std::optional<double> noise_sigma_uT;
  bool json = false;
};

int run_calibrate(const CalibrateArgs& a) {
  calib::CalibrationOptions options;
  options.model = *calib::parse_model(a.model);
  options.field_magnitude_uT = a.field_magnitude_uT;
  options.robust = a.robust;
  options.min_coverage = a.min_coverage;
  options.noise_sigma_uT = a.noise_sigma_uT;
  const std::string source = a.file == "-" ? "stdin" : a.file;
  try {
    const SampleTable table = read_samples_csv(a.file);
    const calib::CalibrationResult result = calib::calibrate(table.raw, options);
    if (a.json) {
      fmt::print("{}\n", calibration_json(result).dump(2));
    } else {
      fmt::print("{}", calibration_summary(result, source));
    }
    return exit_code::ok;
  } catch (const calib::CalibrationRefused& e) {
    fmt::print(stderr, "harness calibrate: {}: cannot calibrate: {}\n", source, e.what());
    return exit_code::undetermined;
  }
}

}  // namespace

void add_calibrate_command(CLI::App& app, CommandRegistry& registry) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Fit a magnetometer calibration h = Kc·raw + bc with |h| = H0 to samples taken in a constant field "
      "rotated through many orientations.");
  cmd->add_option("FILE", args->file,
                  "CSV with a header naming columns x, y, z (µT; any order and case; other columns ignored; "
                  "lines starting with # skipped); - reads standard input")
      ->required();
  cmd->add_option("--model", args->model,
                  "diagonal: the seed's axis-aligned ellipsoid (Hu et al. 2019), exact, unrefined; full: "
                  "ellipsoid with cross terms refined on the geometric residual; auto: diagonal or full by BIC")
      ->check(CLI::IsMember({"diagonal", "full", "auto"}))
      ->capture_default_str();
  cmd->add_option("--field-magnitude", args->field_magnitude_uT,
                  "UT: hold H0 at the known (commanded) field magnitude in µT, recovering the absolute scale")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--robust", args->robust,
                "flag and exclude outliers of any size (up to half the samples): a least-median-of-squares start "
                "over random minimal subsets, then trimming beyond 4-6 robust sigmas (docs/calibrate.md); their "
                "0-based data-row indices are reported");
  cmd->add_option("--min-coverage", args->min_coverage,
                  "C: refuse (exit 3) when the coverage factor (hull volume / sphere volume) is below C")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--noise-sigma", args->noise_sigma_uT,
                  "UT: the raw samples' per-axis noise in µT: enables the chi-square adequacy test (chi2_p) and "
                  "sets the noise of the predicted sigmas")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--json", args->json, "print exactly one JSON object (keys in the README) instead of a summary");
  cmd->footer(
      "Exit codes: 0 ok; 2 file missing, unreadable or malformed (file and line named); 3 the data do "
      "not determine a calibration (reason given); 1 anything else.");
  registry.add(cmd, [args] { return run_calibrate(*args); });
}

}  // namespace hh::cli
