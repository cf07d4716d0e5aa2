// SPDX-License-Identifier: MIT
// harness apply CALIBRATION FILE [--out FILE] [--sensor NAME --model MODEL] [--columns X,Y,Z]
//   [--temperature-column T] [--disturbance-columns I1,I2,...] [--sigma]
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "calib_io/calibration_file.hpp"
#include "calib_io/samples_csv.hpp"
#include "common/errors.hpp"
#include "harness/command_registry.hpp"
#include "harness/exit_codes.hpp"

namespace hh::cli {
namespace {

struct ApplyArgs {
  std::string calibration;
  std::string file;
  std::string out = "-";
  std::string sensor;
  std::string model;
  std::string columns;
  std::optional<std::string> temperature_column;
  std::string disturbance_columns;
  bool sigma = false;
};

// 1σ of h = Kc·raw + bc from the per-entry σ of the calibration, taken as independent (the files carry no
// covariance): σ²(hᵢ) = Σⱼ (σKcᵢⱼ·rawⱼ)² + σbcᵢ² (+ the same for the temperature terms times ΔT).
// With disturbance terms raw is the undisturbed reading, and Kc·(σmⱼ·iⱼ) and Kc·(σrⱼ·sⱼ) add in quadrature.
Eigen::Vector3d sigma_of(const calib_io::LoadedCalibration& c, const Eigen::Vector3d& raw, double temperature_C,
                         const Eigen::VectorXd& current_A, const Eigen::VectorXd& state) {
  Eigen::Vector3d v = c.sigma_Kc.cwiseAbs2() * raw.cwiseAbs2() + c.sigma_bc.cwiseAbs2();
  const Eigen::Matrix3d Kc2 = c.Kc_at(temperature_C).cwiseAbs2();
  for (std::size_t j = 0; j < c.disturbances.size(); ++j) {
    const auto k = static_cast<Eigen::Index>(j);
    v += Kc2 * (c.disturbances[j].sigma_uT_per_A * current_A[k]).cwiseAbs2();
    if (c.disturbances[j].remanence_uT) v += Kc2 * (c.disturbances[j].sigma_remanence_uT * state[k]).cwiseAbs2();
  }
  if (c.temperature) {
    const double dT = temperature_C - c.temperature->reference_C;
    v += dT * dT *
         (c.temperature->sigma_Kc_per_C.cwiseAbs2() * raw.cwiseAbs2() + c.temperature->sigma_bc_per_C.cwiseAbs2());
  }
  return v.cwiseSqrt();
}

int run_apply(const ApplyArgs& a) {
  // --sensor alone with one calibration (calibrate's JSON) says whose it is, and so which rows of FILE to read;
  // --model has no meaning there and is refused.
  const calib_io::LoadedCalibration c =
      calib_io::load_calibration(a.calibration, a.sensor, a.model,
                                 a.model.empty() ? calib_io::SingleCalibration::belongs_to_sensor
                                                 : calib_io::SingleCalibration::refuse_selection);
  if (c.temperature && !a.temperature_column)
    throw InputError(
        fmt::format("{}: the calibration has temperature terms: name the temperature column with "
                    "--temperature-column",
                    c.source));
  calib_io::ColumnSpec spec;
  if (!a.columns.empty()) spec.raw = calib_io::split_column_list(a.columns, 3, "--columns");
  if (c.temperature) spec.temperature = a.temperature_column;
  // The currents: the columns the calibration was fitted with, or as renamed here (same count and order).
  if (!a.disturbance_columns.empty() && c.disturbances.empty())
    throw InputError(
        fmt::format("{}: the calibration has no disturbance terms: --disturbance-columns has nothing "
                    "to apply",
                    c.source));
  for (const auto& d : c.disturbances) spec.disturbance.push_back(d.name);
  if (!a.disturbance_columns.empty()) {
    spec.disturbance = calib_io::split_column_names(a.disturbance_columns, calib_io::kMaxDisturbanceColumns,
                                                    "--disturbance-columns");
    if (spec.disturbance.size() != c.disturbances.size())
      throw InputError(fmt::format("--disturbance-columns names {} columns; the calibration {} has {} channels ({})",
                                   spec.disturbance.size(), c.source, c.disturbances.size(),
                                   fmt::join(c.disturbance_names(), ",")));
  }
  // A results.json's sensor also chooses that sensor's rows of a file that names them (export's samples.csv);
  // every row is calibrated, flagged ones too, so that the output follows the input row for row.
  if (!c.sensor.empty()) spec.rows.sensor = c.sensor;
  spec.rows.sensor_column_required = false;
  spec.rows.skip_flagged = false;
  const calib_io::SampleTable table = calib_io::read_samples_csv(a.file, spec);

  std::string text = a.sigma ? "x,y,z,magnitude,sigma_x,sigma_y,sigma_z,sigma_magnitude\n" : "x,y,z,magnitude\n";
  // The remanence state of each channel follows the rows in file order (time order): the sign of the last
  // current that was on, while the channel is off.
  const auto channels = static_cast<Eigen::Index>(c.disturbances.size());
  Eigen::VectorXd state = Eigen::VectorXd::Zero(channels), last = Eigen::VectorXd::Zero(channels);
  for (Eigen::Index i = 0; i < table.raw.cols(); ++i) {
    const double T = c.temperature ? table.temperature_C[i] : 0.0;
    const Eigen::VectorXd current = channels ? Eigen::VectorXd(table.current_A.col(i)) : Eigen::VectorXd();
    for (Eigen::Index j = 0; j < channels; ++j) {
      const bool on = std::abs(current[j]) > c.disturbances[static_cast<std::size_t>(j)].zero_tolerance_A;
      if (on) last[j] = current[j] > 0 ? 1.0 : -1.0;
      state[j] = on ? 0.0 : last[j];
    }
    const Eigen::Vector3d raw = c.undisturbed(table.raw.col(i), current, state);
    const Eigen::Vector3d h = c.Kc_at(T) * raw + c.bc_at(T);
    const double m = h.norm();
    // A raw value (or a calibration entry) so large that the product overflows: no field a magnetometer
    // measures; refused rather than written as inf.
    auto refuse_unless_finite = [&](double x, const char* what) {
      if (!std::isfinite(x))
        throw InputError(fmt::format(
            "{}: row {} of the rows read: raw ({:g}, {:g}, {:g}) µT gives a calibrated {} that is not a finite "
            "number: beyond any magnetometer's range",
            table.source, i + 1, raw.x(), raw.y(), raw.z(), what));
    };
    refuse_unless_finite(m, "field");
    text += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g}", h.x(), h.y(), h.z(), m);
    if (a.sigma) {
      const Eigen::Vector3d s = sigma_of(c, raw, T, current, state);
      const double sm = m > 0 ? std::sqrt((h.cwiseAbs2().cwiseProduct(s.cwiseAbs2())).sum()) / m : s.norm();
      refuse_unless_finite(sm, "1 sigma");
      text += fmt::format(",{:.6g},{:.6g},{:.6g},{:.6g}", s.x(), s.y(), s.z(), sm);
    }
    text += '\n';
  }
  std::FILE* out = a.out == "-" ? stdout : std::fopen(a.out.c_str(), "w");  // once every row is calibrated
  if (!out) throw InputError(fmt::format("{}: cannot write", a.out));
  const bool ok = std::fwrite(text.data(), 1, text.size(), out) == text.size();
  if (out != stdout ? std::fclose(out) != 0 || !ok : std::fflush(out) != 0 || !ok)
    throw InputError(fmt::format("{}: write error", a.out));
  return exit_code::ok;
}

}  // namespace

void add_apply_command(CLI::App& app, CommandRegistry& registry) {
  auto args = std::make_shared<ApplyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "apply", "Apply a calibration to raw samples: writes the calibrated x, y, z and |B| (µT) as CSV.");
  cmd->add_option("CALIBRATION", args->calibration,
                  "the JSON of harness calibrate --json, or a campaign's results.json (then --sensor, --model)")
      ->required();
  cmd->add_option("FILE", args->file, "CSV of raw samples (the column rules of harness calibrate); - reads stdin")
      ->required();
  cmd->add_option("--out", args->out, "FILE: where the calibrated CSV goes (default -: standard output)")
      ->capture_default_str();
  cmd->add_option("--sensor", args->sensor,
                  "NAME: the sensor in a results.json (needed when it holds several); in a FILE with a sensor "
                  "column (export's samples.csv) only its rows are read");
  cmd->add_option("--model", args->model, "MODEL: the calibration in a results.json (default vector)");
  cmd->add_option("--columns", args->columns, "X,Y,Z: the raw columns' names (default x,y,z or x_uT,y_uT,z_uT)");
  cmd->add_option("--temperature-column", args->temperature_column,
                  "T: the temperature column (°C), required by a calibration with temperature terms");
  cmd->add_option("--disturbance-columns", args->disturbance_columns,
                  "I1,I2,...: the current columns (A) of a calibration fitted with --disturbance-columns, in its "
                  "order (default: the names it was fitted with); rows in time order, for the remanence after a "
                  "channel returns to zero");
  cmd->add_flag("--sigma", args->sigma,
                "also write each sample's propagated 1σ (sigma_x, sigma_y, sigma_z, sigma_magnitude, µT) from the "
                "calibration's per-entry σ, taken as independent");
  cmd->footer(
      "Output columns: x,y,z,magnitude (µT, 17 significant digits)[,sigma_x,sigma_y,sigma_z,sigma_magnitude].\n"
      "Exit codes: 0 ok; 2 a file missing or malformed, or a key or column missing (named); 1 anything else.\n\n"
      "Examples:\n"
      "  harness calibrate rotation.csv --json > cal.json && harness apply cal.json flight_log.csv --out h.csv\n"
      "  harness apply run/results.json export/samples.csv --sensor rm3100 --model vector --sigma\n"
      "  harness apply cal.json flight_log.csv --disturbance-columns mtq1_A,mtq2_A,mtq3_A");
  registry.add(cmd, [args] { return run_apply(*args); });
}

}  // namespace hh::cli
