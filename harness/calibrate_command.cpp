// SPDX-License-Identifier: MIT
// harness calibrate FILE [--columns X,Y,Z] [--sensor NAME] [--model diagonal|full|auto|vector]
//   [--field-magnitude UT | --magnitude-column NAME] [--reference-columns BX,BY,BZ]
//   [--temperature-column T [--reference-temperature C]]
//   [--disturbance-columns I1,I2,... [--zero-current A] [--given-calibration CAL]]
//   [--robust] [--min-coverage C] [--noise-sigma UT] [--json]
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include <Eigen/LU>
#include <fmt/format.h>

#include "calib/calibrate.hpp"
#include "calib/disturbance_fit.hpp"
#include "calib/errors.hpp"
#include "calib/robust_vector_fit.hpp"
#include "calib/temperature_vector_fit.hpp"
#include "calib/vector_fit.hpp"
#include "calib_io/calibration_file.hpp"
#include "calib_io/calibration_json.hpp"
#include "calib_io/input_bytes.hpp"
#include "calib_io/samples_csv.hpp"
#include "common/errors.hpp"
#include "common/sha256.hpp"
#include "harness/calibration_output.hpp"
#include "harness/command_registry.hpp"
#include "harness/exit_codes.hpp"
#include "harness/option_checks.hpp"

namespace hh::cli {
namespace {

struct CalibrateArgs {
  std::string file;
  std::string columns;
  std::optional<std::string> sensor;
  std::string model = "full";  // CLI11 checks it is one of the models --model names
  std::optional<double> field_magnitude_uT;
  std::optional<std::string> magnitude_column;
  std::string reference_columns;
  std::optional<std::string> temperature_column;
  std::optional<double> reference_temperature_C;
  std::string disturbance_columns;
  std::optional<double> zero_current_A;
  std::optional<std::string> given_calibration;
  bool robust = false;
  std::optional<double> min_coverage;
  std::optional<double> noise_sigma_uT;
  bool json = false;
};

// Options that only make sense together, checked before the file is read.
void check_combinations(const CalibrateArgs& a, Model model) {
  const bool vector = model == Model::vector;
  if (vector && a.reference_columns.empty())
    throw InputError("--model vector needs --reference-columns BX,BY,BZ (each row's reference field)");
  if (!vector && !a.reference_columns.empty())
    throw InputError("--reference-columns is for --model vector (the ellipsoid models use no reference)");
  if (a.temperature_column && !vector)
    throw InputError(
        "--temperature-column needs --model vector and --reference-columns (the temperature terms "
        "are fitted against the reference field)");
  if (a.reference_temperature_C && !a.temperature_column)
    throw InputError("--reference-temperature needs --temperature-column");
  const bool disturbed = !a.disturbance_columns.empty();
  if (disturbed && !vector)
    throw InputError(
        "--disturbance-columns needs --model vector and --reference-columns (the couplings are fitted with K and b "
        "against the reference field)");
  if (disturbed && (a.temperature_column || a.robust))
    throw InputError("--disturbance-columns does not go with --temperature-column or --robust (not implemented)");
  if (a.zero_current_A && !disturbed) throw InputError("--zero-current needs --disturbance-columns");
  if (a.given_calibration && !disturbed) throw InputError("--given-calibration needs --disturbance-columns");
  if (vector && (a.field_magnitude_uT || a.magnitude_column || a.min_coverage || (a.noise_sigma_uT && !disturbed)))
    throw InputError(
        "--model vector takes none of --field-magnitude, --magnitude-column, --min-coverage, --noise-sigma (the "
        "reference vectors hold the magnitude; --noise-sigma goes with --disturbance-columns)");
}

calib::CalibrationResult fit_ellipsoid(const CalibrateArgs& a, Model model, const calib_io::SampleTable& table) {
  calib::CalibrationOptions options;
  options.model = model;
  options.field_magnitude_uT = a.field_magnitude_uT;
  options.field_magnitudes_uT = table.magnitude_uT;
  options.robust = a.robust;
  options.min_coverage = a.min_coverage;
  options.noise_sigma_uT = a.noise_sigma_uT;
  return calib::calibrate(table.raw, options);
}

// The number of samples the robust version of the requested fit leaves out, and of all samples, when it
// succeeds by leaving some out; nothing otherwise.
std::optional<std::pair<std::size_t, std::size_t>> outliers_a_robust_fit_drops(const CalibrateArgs& a, Model model,
                                                                               const calib_io::SampleTable& table) {
  try {
    std::size_t used = 0, all = 0;
    if (model != Model::vector) {
      CalibrateArgs robust = a;
      robust.robust = true;
      const calib::CalibrationResult r = fit_ellipsoid(robust, model, table);
      used = r.n_used;
      all = r.n_samples;
    } else if (a.temperature_column) {
      const auto t = calib::fit_vector_with_temperature_robust(table.raw, table.reference_uT, table.temperature_C,
                                                               a.reference_temperature_C);
      used = t.n_used;
      all = t.n_samples;
    } else {
      const calib::VectorCalibration v = calib::fit_vector_robust(table.raw, table.reference_uT);
      used = v.n_used;
      all = v.n_samples;
    }
    if (used < all) return std::pair{all - used, all};
  } catch (const calib::CalibrationRefused&) {
    // Not outliers, then: the original refusal stands.
  }
  return std::nullopt;
}

int run_calibrate(const CalibrateArgs& a) {
  const Model model = required(parse_model(a.model), "--model", "model", a.model);
  check_combinations(a, model);
  calib_io::ColumnSpec spec;
  if (!a.columns.empty()) spec.raw = calib_io::split_column_list(a.columns, 3, "--columns");
  if (!a.reference_columns.empty())
    spec.reference = calib_io::split_column_list(a.reference_columns, 3, "--reference-columns");
  spec.magnitude = a.magnitude_column;
  spec.temperature = a.temperature_column;
  if (!a.disturbance_columns.empty())
    spec.disturbance = calib_io::split_column_names(a.disturbance_columns, calib_io::kMaxDisturbanceColumns,
                                                    "--disturbance-columns");
  spec.rows.sensor = a.sensor;
  const calib_io::SampleTable table = calib_io::read_samples_csv(a.file, spec);
  calib_io::CalibrationInput input{.source = table.source,
                                   .path = a.file == "-" ? std::string() : a.file,
                                   .raw_columns = table.raw_columns,
                                   .sha256 = std::nullopt,
                                   .sensor = table.sensor,
                                   .other_sensor_rows = table.other_sensor_rows,
                                   .flagged_rows = table.flagged_rows};
  // The summary names the rows read when some were left out or the file names the sensor.
  std::string described = table.source;
  if (table.sensor || table.flagged_rows) {
    std::vector<std::string> notes;
    if (table.sensor) notes.push_back("sensor " + *table.sensor);
    if (table.other_sensor_rows)
      notes.push_back(fmt::format("{} rows of other sensors left out", table.other_sensor_rows));
    if (table.flagged_rows) notes.push_back(fmt::format("{} flagged rows left out", table.flagged_rows));
    described += fmt::format(" ({})", fmt::join(notes, "; "));
  }
  // The provenance's SHA-256 of the file, computed while the fit runs: after it, it would add to the wall time.
  std::future<std::string> hash;
  if (a.json && !input.path.empty())
    hash = std::async(std::launch::async, [&input] { return sha256_hex(calib_io::InputBytes(input.path).text()); });
  auto with_hash = [&]() -> const calib_io::CalibrationInput& {
    if (hash.valid()) input.sha256 = hash.get();
    return input;
  };
  try {
    if (model != Model::vector) {
      const calib::CalibrationResult r = fit_ellipsoid(a, model, table);
      fmt::print("{}", a.json ? calib_io::calibration_json(r, with_hash()).dump(2) + "\n"
                              : calibration_summary(r, described));
    } else if (!spec.disturbance.empty()) {
      calib::DisturbanceInput in;
      in.names = table.disturbance_columns;
      in.current_A = table.current_A;
      in.zero_tolerance_A = a.zero_current_A;
      in.noise_sigma_uT = a.noise_sigma_uT;
      calib::DisturbanceFit f;
      if (a.given_calibration) {
        // K and b of a calibration made with the channels off: raw = K·B + b with K = Kc⁻¹, b = −K·bc.
        const calib_io::LoadedCalibration c = calib_io::load_calibration(*a.given_calibration, "", "");
        if (c.temperature || !c.disturbances.empty())
          throw InputError(
              fmt::format("{}: --given-calibration takes a calibration without temperature or "
                          "disturbance terms",
                          c.source));
        const Eigen::Matrix3d K = c.Kc.inverse();
        f = calib::fit_disturbances_given(table.raw, table.reference_uT, K, -K * c.bc, in);
      } else {
        f = calib::fit_vector_with_disturbances(table.raw, table.reference_uT, in);
      }
      fmt::print("{}", a.json ? calib_io::disturbance_calibration_json(f, with_hash()).dump(2) + "\n"
                              : disturbance_calibration_summary(f, described));
    } else if (a.temperature_column) {
      const auto t = a.robust ? calib::fit_vector_with_temperature_robust(
                                    table.raw, table.reference_uT, table.temperature_C, a.reference_temperature_C)
                              : calib::fit_vector_with_temperature(table.raw, table.reference_uT, table.temperature_C,
                                                                   a.reference_temperature_C);
      fmt::print("{}", a.json ? calib_io::temperature_calibration_json(t, with_hash()).dump(2) + "\n"
                              : temperature_calibration_summary(t, described));
    } else {
      const calib::VectorCalibration v = a.robust ? calib::fit_vector_robust(table.raw, table.reference_uT)
                                                  : calib::fit_vector(table.raw, table.reference_uT);
      fmt::print("{}", a.json ? calib_io::vector_calibration_json(v, with_hash()).dump(2) + "\n"
                              : vector_calibration_summary(v, described));
    }
  } catch (const calib::CalibrationRefused& e) {
    // Without --robust, a few gross outliers (a spike, a bad read, a magnet passing) can wreck the fit, and the
    // refusal then gives advice for the wrong fault ("rotate the sensor through more orientations"). When the
    // robust fit of the same data succeeds by leaving some samples out, say that instead.
    if (!a.robust)
      if (const auto outliers = outliers_a_robust_fit_drops(a, model, table))
        throw calib::CalibrationRefused(fmt::format(
            "{}: {} of {} samples ({:.1f} %) lie far from the calibration the other {} determine: gross outliers "
            "(spikes, a bad read, a magnet passing), which the fit without --robust cannot leave out ({}); run "
            "again with --robust, which does (docs/calibrate.md)",
            table.source, outliers->first, outliers->second,
            100.0 * static_cast<double>(outliers->first) / static_cast<double>(outliers->second),
            outliers->second - outliers->first, e.what()));
    throw calib::CalibrationRefused(table.source + ": " + e.what());  // main maps it to exit 3
  }
  return exit_code::ok;
}

}  // namespace

void add_calibrate_command(CLI::App& app, CommandRegistry& registry) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Fit a magnetometer calibration h = Kc·raw + bc: |h| = H0 for samples rotated through many orientations "
      "in a constant field (ellipsoid models), or h = B against each sample's reference vector (vector model).");
  cmd->add_option("FILE", args->file,
                  "CSV with a header naming the columns (µT; any order and case; other columns ignored; lines "
                  "starting with # and a UTF-8 byte-order mark skipped); - reads standard input")
      ->required();
  cmd->add_option("--columns", args->columns,
                  "X,Y,Z: the raw columns' names (default x,y,z, or x_uT,y_uT,z_uT when the header has those "
                  "and no x: the samples.csv of harness export)");
  cmd->add_option("--sensor", args->sensor,
                  "NAME: read only this sensor's rows of a FILE with a sensor column (harness export's samples.csv "
                  "holds every sensor of a run, and is refused without it when it holds several)");
  cmd->add_option("--model", args->model,
                  "diagonal: the axis-aligned ellipsoid of Hu et al. 2019 (as used by UNLP for USAT-1), exact, "
                  "unrefined; full: ellipsoid with cross terms refined on the geometric residual; auto: diagonal "
                  "or full by BIC; vector: raw = K·B + b against --reference-columns (12 parameters, mounting "
                  "rotation), as the campaign fits it")
      ->check(CLI::IsMember({"diagonal", "full", "auto", "vector"}))
      ->capture_default_str();
  auto* magnitude =
      cmd->add_option("--field-magnitude", args->field_magnitude_uT,
                      "UT: hold H0 at the known (commanded) field magnitude in µT, recovering the absolute scale")
          ->check(finite_positive());
  cmd->add_option("--magnitude-column", args->magnitude_column,
                  "NAME: each row's known |B| in µT (a cage's commanded magnitude, a scalar reference): residuals "
                  "|Kc·raw + bc| − |B|ᵢ, absolute scale recovered (diagonal is then refined too)")
      ->excludes(magnitude);
  cmd->add_option("--reference-columns", args->reference_columns,
                  "BX,BY,BZ: each row's reference field in µT (commanded, or measured by a reference), for "
                  "--model vector");
  cmd->add_option("--temperature-column", args->temperature_column,
                  "T: each row's temperature in °C (--model vector): Kc and bc linear in T − T0, with σ; refused "
                  "(exit 3) when the spread is under 0.1 °C");
  cmd->add_option("--reference-temperature", args->reference_temperature_C,
                  "C: T0 of the temperature terms in °C (default: the mean temperature)");
  cmd->add_option("--disturbance-columns", args->disturbance_columns,
                  "I1,I2,...: each row's on-board currents in A (magnetorquers, heaters; up to 16 columns, rows in "
                  "time order), for --model vector: raw = K·B + b + Σ m·i + Σ r·s fitted together, with each "
                  "channel's coupling m (µT/A, raw frame), remanence r after the channel returns to zero, and a χ² "
                  "test of linearity in the current (docs/calibrate.md)");
  cmd->add_option("--given-calibration", args->given_calibration,
                  "CAL: with --disturbance-columns, fit only the couplings and remanence, K and b taken from CAL (a "
                  "calibration made with the channels off: the JSON of harness calibrate, an export, a bare Kc, bc); "
                  "their σ then leave out CAL's own");
  cmd->add_option("--zero-current", args->zero_current_A,
                  "A: a channel is off when |i| is at most this (default 1 % of its largest |i|)")
      ->check(finite_non_negative());
  cmd->add_flag("--robust", args->robust,
                "flag and exclude outliers of any size (up to half the samples): a least-median-of-squares start "
                "over random minimal subsets, then trimming beyond 4-6 robust sigmas (docs/calibrate.md); their "
                "0-based data-row indices are reported. Every model, with or without --magnitude-column or "
                "--temperature-column");
  cmd->add_option("--min-coverage", args->min_coverage,
                  "C: refuse (exit 3) when the coverage factor (hull volume / sphere volume) is below C")
      ->check(finite_non_negative());
  cmd->add_option("--noise-sigma", args->noise_sigma_uT,
                  "UT: the raw samples' per-axis noise in µT: enables the chi-square adequacy test (chi2_p) and "
                  "sets the noise of the predicted sigmas (ellipsoid models; with --disturbance-columns the noise of "
                  "the couplings' σ and of the linearity χ², otherwise estimated from the residual)")
      ->check(finite_positive());
  cmd->add_flag("--json", args->json,
                "print exactly one JSON object (keys in docs/calibrate.md) instead of a summary; harness apply "
                "and harness calibration export read it");
  cmd->footer(
      "Exit codes: 0 ok; 2 file missing, unreadable or malformed, or options that do not go together (file, "
      "line and column named); 3 the data do not determine a calibration (reason given); 1 anything else.\n\n"
      "Examples:\n"
      "  harness calibrate rotation.csv\n"
      "  harness calibrate log.csv --columns mx,my,mz --model auto --robust --json > cal.json\n"
      "  harness calibrate rotation.csv --field-magnitude 23.4 --noise-sigma 0.05 --min-coverage 0.6\n"
      "  harness calibrate cage.csv --magnitude-column B_cmd --robust\n"
      "  harness calibrate export/samples.csv --sensor rm3100 --model vector --robust \\\n"
      "      --reference-columns commanded_x_uT,commanded_y_uT,commanded_z_uT\n"
      "  harness calibrate flatsat.csv --model vector --reference-columns bx,by,bz --temperature-column T \\\n"
      "      --reference-temperature 20\n"
      "  harness calibrate mtq.csv --model vector --reference-columns bx,by,bz \\\n"
      "      --disturbance-columns i_mtq_x,i_mtq_y,i_mtq_z --zero-current 0.005 --noise-sigma 0.05 --json > "
      "cal.json\n"
      "  harness calibrate mtq.csv --model vector --reference-columns bx,by,bz \\\n"
      "      --disturbance-columns i_mtq_x,i_mtq_y,i_mtq_z --given-calibration off.json");
  registry.add(cmd, [args] { return run_calibrate(*args); });
}

}  // namespace hh::cli
