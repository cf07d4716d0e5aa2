// SPDX-License-Identifier: MIT
// helmholtz_harness._core: the harness's own libraries for Python (docs/python.md). The calibration goes
// through the same calib::calibrate and the same JSON shaping as `harness calibrate --json`
// (calib_io/calibration_json), so the two agree to the last bit on the same samples; the Python layer
// (helmholtz_harness/__init__.py) turns that JSON into a dict with numpy arrays.
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "calib/calibrate.hpp"
#include "calib/coverage.hpp"
#include "calib/errors.hpp"
#include "calib/temperature_vector_fit.hpp"
#include "calib/vector_fit.hpp"
#include "calib_io/calibration_json.hpp"
#include "calib_io/run_comparison.hpp"
#include "calib_io/run_listing.hpp"
#include "calib_io/samples_csv.hpp"
#include "common/errors.hpp"
#include "common/version.hpp"
#include "scenarios/magnetic_field_model.hpp"
#include "scenarios/model_time.hpp"

namespace py = pybind11;

namespace {

using RowSamples = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

// numpy (N, 3) rows → the library's 3 x N columns.
hh::calib::Samples columns_of(const RowSamples& rows) { return rows.transpose(); }

struct CalibrateRequest {
  hh::Model model = hh::Model::full;
  std::optional<double> field_magnitude_uT;
  std::optional<Eigen::VectorXd> field_magnitudes_uT;
  bool robust = false;
  std::optional<double> min_coverage;
  std::optional<double> noise_sigma_uT;
  std::optional<RowSamples> reference_uT;
  std::optional<Eigen::VectorXd> temperature_C;
  std::optional<double> reference_temperature_C;
};

// The same combinations the CLI accepts (harness/calibrate_command.cpp), with the keyword names of Python.
// model=: the models the CLI's --model takes (known_magnitude is a campaign's fit, not one of them).
hh::Model model_of(const std::string& text) {
  const std::optional<hh::Model> model = hh::parse_model(text);
  if (!model || *model == hh::Model::known_magnitude)
    throw hh::InputError("model '" + text + "': expected diagonal, full, auto or vector");
  return *model;
}

void check_request(const CalibrateRequest& r, Eigen::Index n) {
  const bool vector = r.model == hh::Model::vector;
  if (vector && !r.reference_uT) throw hh::InputError("model='vector' needs reference= (N, 3), each row's field");
  if (!vector && r.reference_uT) throw hh::InputError("reference= is for model='vector'");
  if (r.temperature_C && !vector) throw hh::InputError("temperature= needs model='vector' and reference=");
  if (r.reference_temperature_C && !r.temperature_C)
    throw hh::InputError("reference_temperature= needs temperature=");
  if (vector && (r.robust || r.field_magnitude_uT || r.field_magnitudes_uT || r.min_coverage || r.noise_sigma_uT))
    throw hh::InputError(
        "model='vector' takes none of robust, field_magnitude, field_magnitudes, min_coverage, noise_sigma");
  if (r.field_magnitude_uT && r.field_magnitudes_uT)
    throw hh::InputError("field_magnitude= and field_magnitudes=: one or the other");
  if (r.field_magnitude_uT && !(*r.field_magnitude_uT > 0))
    throw hh::InputError("field_magnitude=" + std::to_string(*r.field_magnitude_uT) + ": must be > 0");
  if (r.noise_sigma_uT && !(*r.noise_sigma_uT > 0))
    throw hh::InputError("noise_sigma=" + std::to_string(*r.noise_sigma_uT) + ": must be > 0");
  if (r.min_coverage && !(*r.min_coverage >= 0))
    throw hh::InputError("min_coverage=" + std::to_string(*r.min_coverage) + ": must be >= 0");
  auto check_length = [n](const char* what, Eigen::Index m) {
    if (m != n)
      throw hh::InputError(std::string(what) + " has " + std::to_string(m) + " rows, samples has " +
                           std::to_string(n));
  };
  if (r.field_magnitudes_uT) check_length("field_magnitudes", r.field_magnitudes_uT->size());
  if (r.reference_uT) check_length("reference", r.reference_uT->rows());
  if (r.temperature_C) check_length("temperature", r.temperature_C->size());
}

// `harness calibrate --json` of these samples, as JSON text. `path` non-empty: the file the samples were read
// from, hashed into the provenance as the CLI does.
std::string calibrate_json(const RowSamples& samples, const CalibrateRequest& r,
                           const hh::calib_io::CalibrationInput& input) {
  check_request(r, samples.rows());
  const hh::calib::Samples raw = columns_of(samples);
  if (r.model != hh::Model::vector) {
    hh::calib::CalibrationOptions options;
    options.model = r.model;
    options.field_magnitude_uT = r.field_magnitude_uT;
    if (r.field_magnitudes_uT) options.field_magnitudes_uT = *r.field_magnitudes_uT;
    options.robust = r.robust;
    options.min_coverage = r.min_coverage;
    options.noise_sigma_uT = r.noise_sigma_uT;
    return hh::calib_io::calibration_json(hh::calib::calibrate(raw, options), input).dump();
  }
  const hh::calib::Samples reference = columns_of(*r.reference_uT);
  if (r.temperature_C)
    return hh::calib_io::temperature_calibration_json(
               hh::calib::fit_vector_with_temperature(raw, reference, *r.temperature_C, r.reference_temperature_C),
               input)
        .dump();
  return hh::calib_io::vector_calibration_json(hh::calib::fit_vector(raw, reference), input).dump();
}

// The samples CSV as `harness calibrate` reads it (calib_io): a dict of numpy arrays and the names read.
py::dict read_samples(const std::string& path, const std::vector<std::string>& columns,
                      const std::optional<std::string>& magnitude_column,
                      const std::vector<std::string>& reference_columns,
                      const std::optional<std::string>& temperature_column,
                      const std::optional<std::string>& sensor) {
  hh::calib_io::ColumnSpec spec;
  spec.rows.sensor = sensor;
  spec.raw = columns;
  spec.magnitude = magnitude_column;
  spec.reference = reference_columns;
  spec.temperature = temperature_column;
  const hh::calib_io::SampleTable t = hh::calib_io::read_samples_csv(path, spec);
  py::dict d;
  d["samples"] = RowSamples(t.raw.transpose());
  d["field_magnitudes"] = t.magnitude_uT.size() ? py::cast(t.magnitude_uT) : py::none();
  d["reference"] = t.reference_uT.cols() ? py::cast(RowSamples(t.reference_uT.transpose())) : py::none();
  d["temperature"] = t.temperature_C.size() ? py::cast(t.temperature_C) : py::none();
  d["columns"] = t.raw_columns;
  d["source"] = t.source;
  d["sensor"] = t.sensor ? py::cast(*t.sensor) : py::none();
  d["other_sensor_rows"] = t.other_sensor_rows;
  d["flagged_rows"] = t.flagged_rows;
  return d;
}

// The coverage factor of Hu et al. 2019 of the calibrated samples Kc·raw + bc against a sphere of radius H0.
// Kc and bc arrive as dynamic-size arrays (checked here): pybind11's fixed-size Eigen caster trips a GCC 12
// -Wmaybe-uninitialized false positive.
double coverage(const RowSamples& samples, const Eigen::MatrixXd& Kc_any, const Eigen::VectorXd& bc_any,
                std::optional<double> H0) {
  if (Kc_any.rows() != 3 || Kc_any.cols() != 3 || bc_any.size() != 3)
    throw hh::InputError("coverage: Kc must be 3 x 3 and bc of length 3");
  const Eigen::Matrix3d Kc = Kc_any;
  const Eigen::Vector3d bc = bc_any;
  const hh::calib::Samples raw = columns_of(samples);
  double radius = 0;
  if (H0) {
    radius = *H0;
  } else {
    if (raw.cols() == 0) throw hh::InputError("coverage of no samples");
    radius = ((Kc * raw).colwise() + bc).colwise().norm().mean();  // the mean calibrated |h|
  }
  if (!(radius > 0) || !std::isfinite(radius))
    throw hh::InputError("H0=" + std::to_string(radius) + ": must be a finite value > 0");
  return hh::calib::coverage_factor(hh::calib::hull_volume(raw), Kc, radius);
}

// `harness field --json` at one place and time. `time`: a decimal year, or text as --time takes it; None: now.
py::dict field(double lat_deg, double lon_deg, double height_m, const py::object& time, const std::string& model,
               const std::optional<std::string>& model_dir, bool allow_extrapolation) {
  hh::scenarios::ModelTime t;
  if (time.is_none())
    t = hh::scenarios::time_now();
  else if (py::isinstance<py::str>(time))
    t = hh::scenarios::parse_time(time.cast<std::string>());
  else if (py::isinstance<py::float_>(time) || py::isinstance<py::int_>(time) || py::hasattr(time, "__float__"))
    t = hh::scenarios::time_from_decimal_year(py::float_(time).cast<double>());
  else  // pybind11's cast would raise RuntimeError ("Unable to cast") where bad input is a ValueError
    throw hh::InputError("time=" + py::repr(time).cast<std::string>() +
                         ": a decimal year, a UTC date or date-time text, or None for now");
  std::optional<std::filesystem::path> dir;
  if (model_dir) dir = *model_dir;
  const auto m = hh::scenarios::MagneticFieldModel::open(model, dir);
  const auto extrapolation =
      allow_extrapolation ? hh::scenarios::Extrapolation::allow : hh::scenarios::Extrapolation::refuse;
  const hh::scenarios::FieldNed f = m.field_ned_nT(lat_deg, lon_deg, height_m, t.decimal_year, extrapolation);
  py::dict d;
  d["model"] = m.name();
  d["time_decimal_year"] = t.decimal_year;
  d["lat_deg"] = lat_deg;
  d["lon_deg"] = lon_deg;
  d["height_m"] = height_m;
  d["north_nT"] = f.north_nT;
  d["east_nT"] = f.east_nT;
  d["down_nT"] = f.down_nT;
  d["horizontal_nT"] = f.horizontal_nT;
  d["total_nT"] = f.total_nT;
  d["inclination_deg"] = f.inclination_deg;
  d["declination_deg"] = f.declination_deg;
  d["north_nT_per_year"] = f.north_nT_per_year;
  d["east_nT_per_year"] = f.east_nT_per_year;
  d["down_nT_per_year"] = f.down_nT_per_year;
  d["total_nT_per_year"] = f.total_nT_per_year;
  return d;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "The Helmholtz-cage validation harness's libraries (calibration, coverage, magnetic field)";
  m.attr("__version__") = std::string(hh::version_number());
  // Bad input is a ValueError naming the value (the CLI's exit 2); data that do not determine a calibration
  // are CalibrationRefused (exit 3), also a ValueError so that one except clause catches both.
  static py::exception<hh::calib::CalibrationRefused> refused(m, "CalibrationRefused", PyExc_ValueError);
  // NOLINTNEXTLINE(performance-unnecessary-value-param): pybind11's translator type is void (*)(std::exception_ptr)
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const hh::calib::CalibrationRefused& e) {
      refused(e.what());
    } catch (const hh::InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  m.def(
      "calibrate_json",
      [](const RowSamples& samples, const std::string& model, std::optional<double> field_magnitude,
         std::optional<Eigen::VectorXd> field_magnitudes, bool robust, std::optional<double> min_coverage,
         std::optional<double> noise_sigma, std::optional<RowSamples> reference,
         std::optional<Eigen::VectorXd> temperature, std::optional<double> reference_temperature,
         const std::string& source, const std::string& path, const std::vector<std::string>& columns,
         std::optional<std::string> sensor, std::size_t other_sensor_rows, std::size_t flagged_rows) {
        CalibrateRequest r{model_of(model),      field_magnitude, std::move(field_magnitudes), robust,
                           min_coverage,         noise_sigma,     std::move(reference),        std::move(temperature),
                           reference_temperature};
        hh::calib_io::CalibrationInput input;  // no precomputed hash: the file is hashed here, as the CLI's
        input.source = source;
        input.path = path;
        input.raw_columns = columns;
        input.sensor = std::move(sensor);
        input.other_sensor_rows = other_sensor_rows;
        input.flagged_rows = flagged_rows;
        py::gil_scoped_release release;
        return calibrate_json(samples, r, input);
      },
      py::arg("samples"), py::arg("model") = "full", py::arg("field_magnitude") = py::none(),
      py::arg("field_magnitudes") = py::none(), py::arg("robust") = false, py::arg("min_coverage") = py::none(),
      py::arg("noise_sigma") = py::none(), py::arg("reference") = py::none(), py::arg("temperature") = py::none(),
      py::arg("reference_temperature") = py::none(), py::arg("source") = "array", py::arg("path") = "",
      py::arg("columns") = std::vector<std::string>{"x", "y", "z"}, py::arg("sensor") = py::none(),
      py::arg("other_sensor_rows") = 0, py::arg("flagged_rows") = 0,
      "harness calibrate --json of (N, 3) samples, as JSON text");
  m.def("read_samples", &read_samples, py::arg("path"), py::arg("columns") = std::vector<std::string>{},
        py::arg("magnitude_column") = py::none(), py::arg("reference_columns") = std::vector<std::string>{},
        py::arg("temperature_column") = py::none(), py::arg("sensor") = py::none(),
        "a samples CSV read as harness calibrate reads it");
  m.def("coverage", &coverage, py::arg("samples"), py::arg("Kc") = Eigen::MatrixXd::Identity(3, 3).eval(),
        py::arg("bc") = Eigen::VectorXd::Zero(3).eval(), py::arg("H0") = py::none(),
        "coverage factor of Hu et al. 2019: hull volume of Kc·raw + bc over the volume of the sphere of radius H0");
  m.def("field", &field, py::arg("lat"), py::arg("lon"), py::arg("height") = 0.0, py::arg("time") = py::none(),
        py::arg("model") = std::string(hh::scenarios::MagneticFieldModel::default_name),
        py::arg("model_dir") = py::none(), py::arg("allow_extrapolation") = false,
        "harness field --json at one place and time, as a dict");
  m.def(
      "compare_json",
      [](const std::string& run_a, const std::string& run_b, const std::string& model, double fail_p) {
        py::gil_scoped_release release;
        return hh::calib_io::comparison_json(hh::calib_io::compare_runs(run_a, run_b, {model, fail_p})).dump();
      },
      py::arg("run_a"), py::arg("run_b"), py::arg("model") = "vector", py::arg("fail_p") = 0.01,
      "harness compare RUN_A RUN_B --json, as JSON text");
  m.def(
      "runs_json",
      [](const std::vector<std::string>& dirs, bool records) {
        py::gil_scoped_release release;
        const auto runs = hh::calib_io::list_runs(dirs);
        return records ? hh::calib_io::runs_records(runs).dump() : hh::calib_io::runs_json(runs).dump();
      },
      py::arg("dirs"), py::arg("records") = true,
      "harness runs DIR... (records: one per run and sensor, the CSV's rows; else --json), as JSON text");
}
