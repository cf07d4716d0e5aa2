# SPDX-License-Identifier: MIT
"""The Helmholtz-cage validation harness from Python (docs/python.md).

    import helmholtz_harness as hh
    cal = hh.calibrate(samples)            # (N, 3) µT, or a CSV path; the keys of `harness calibrate --json`
    hh.coverage(samples, cal)              # Hu et al. 2019's coverage factor of the calibrated samples
    hh.field(-34.92, -57.95, 0, "2025-08-01")   # the keys of `harness field --json`
    run = hh.open_run("runs/smoke")        # the run store's tables as pandas DataFrames, results.json parsed
    hh.compare("runs/before", "runs/after")   # the dict of `harness compare --json`
    pd.DataFrame(hh.runs(["runs"]))        # one record per run and sensor, newest first (`harness runs --csv`)

calibrate, coverage and field run the harness's own C++ libraries (the module _core); open_run reads the
documented run.sqlite tables (docs/file-formats.md) with sqlite3 and pandas.
"""
import json
import os
import sqlite3

import numpy as np

from . import _core
from ._core import CalibrationRefused

__version__ = _core.__version__
__all__ = ["calibrate", "coverage", "field", "open_run", "compare", "runs", "Run", "CalibrationRefused", "RUN_TABLES"]

# The keys of the calibration JSON that are vectors or matrices: numpy arrays here, lists in the JSON.
_ARRAY_KEYS = {"Kc", "bc", "sigma_Kc", "sigma_bc", "predicted_sigma_offset_nT", "predicted_sigma_scale_ppm",
               "centre_uT", "semi_axes_uT", "K", "b_uT", "sigma_K", "sigma_b_uT", "mounting_rotation",
               "sigma_rotation_vector_deg", "residual_rms_per_axis_uT", "Kc_per_C", "bc_per_C", "sigma_Kc_per_C",
               "sigma_bc_per_C"}

# The tables of run.sqlite (schema_version 1) and the columns each has, in order (docs/file-formats.md).
RUN_TABLES = {
    "run_meta": ["key", "value"],
    "setpoints": ["setpoint", "step_index", "step_kind", "role", "commanded_x_uT", "commanded_y_uT",
                  "commanded_z_uT", "coils_off", "orbit_t_s", "current_x_A", "current_y_A", "current_z_A",
                  "settle_s", "t_start_s", "t_end_s", "utc"],
    "samples": ["setpoint", "sensor", "t_s", "raw_x", "raw_y", "raw_z", "x_uT", "y_uT", "z_uT", "temperature_C",
                "flags"],
    "readbacks": ["setpoint", "axis", "t_s", "set_current_A", "set_voltage_V", "voltage_V", "current_A", "mode",
                  "protection", "output_on"],
    "events": ["id", "t_s", "utc", "setpoint", "severity", "source", "message"],
    "sim_truth": ["key", "json"],
    "true_fields": ["setpoint", "true_x_uT", "true_y_uT", "true_z_uT"],
}
_SCHEMA_VERSION = "1"


def _model_dir(model_dir):
    """The bundled models beside an installed module (<prefix>/share/helmholtz-harness/magnetic), unless given."""
    if model_dir is not None:
        return os.fspath(model_dir)
    here = os.path.dirname(os.path.abspath(__file__))
    # installed as <prefix>/lib/python3.X/dist-packages/helmholtz_harness
    candidate = os.path.join(here, "..", "..", "..", "..", "share", "helmholtz-harness", "magnetic")
    return os.path.normpath(candidate) if os.path.isdir(candidate) else None


def _with_arrays(result):
    for key in _ARRAY_KEYS & result.keys():
        result[key] = np.asarray(result[key], dtype=float)
    if "outliers" in result:
        result["outliers"] = np.asarray(result["outliers"], dtype=np.int64)
    return result


def calibrate(samples, model="full", field_magnitude=None, robust=False, *, field_magnitudes=None,
              min_coverage=None, noise_sigma=None, reference=None, temperature=None, reference_temperature=None,
              columns=None, magnitude_column=None, reference_columns=None, temperature_column=None, sensor=None):
    """Fit a calibration h = Kc·raw + bc, exactly as `harness calibrate --json` does.

    samples: an (N, 3) array of raw samples in µT, or the path of a samples CSV (read as the CLI reads it:
    columns=, magnitude_column=, reference_columns=, temperature_column=, sensor= as --columns, ...; a CSV
    naming several sensors, as `harness export`'s samples.csv, needs sensor=, and flagged rows are left out).
    model: "diagonal" (Hu et al. 2019), "full", "auto" or "vector" (needs reference=, each row's field, µT).
    field_magnitude: the known |B| (µT); field_magnitudes: one per sample. robust: flag and exclude outliers.
    Returns the dict of the CLI's JSON (docs/calibrate.md), with Kc, bc, the sigmas ... as numpy arrays.
    Raises ValueError for bad input, CalibrationRefused (a ValueError) when the data do not determine a fit.
    """
    source, path, names, rows = "array", "", ["x", "y", "z"], {}
    if isinstance(samples, (str, os.PathLike)):
        path = os.fspath(samples)
        table = _core.read_samples(path, list(columns or []), magnitude_column, list(reference_columns or []),
                                   temperature_column, sensor)
        samples, source, names = table["samples"], table["source"], table["columns"]
        rows = {key: table[key] for key in ("sensor", "other_sensor_rows", "flagged_rows")}
        field_magnitudes = table["field_magnitudes"] if field_magnitudes is None else field_magnitudes
        reference = table["reference"] if reference is None else reference
        temperature = table["temperature"] if temperature is None else temperature
    elif columns or magnitude_column or reference_columns or temperature_column or sensor:
        raise ValueError("columns=, magnitude_column=, reference_columns=, temperature_column=, sensor= are for a "
                         "CSV path")
    samples = _rows3(samples, "samples")
    if reference is not None:
        reference = _rows3(reference, "reference")
    text = _core.calibrate_json(samples, model=model, field_magnitude=field_magnitude,
                                field_magnitudes=None if field_magnitudes is None else np.asarray(field_magnitudes,
                                                                                                  dtype=float),
                                robust=robust, min_coverage=min_coverage, noise_sigma=noise_sigma,
                                reference=reference,
                                temperature=None if temperature is None else np.asarray(temperature, dtype=float),
                                reference_temperature=reference_temperature, source=source, path=path, columns=names,
                                **rows)
    return _with_arrays(json.loads(text))


def _rows3(a, name):
    a = np.asarray(a, dtype=float)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"{name}: expected an (N, 3) array, got shape {a.shape}")
    return np.ascontiguousarray(a)


def coverage(samples, calibration=None, *, Kc=None, bc=None, H0=None):
    """The coverage factor of Hu et al. 2019: volume of the convex hull (Qhull) of the calibrated samples
    Kc·raw + bc over the volume of the sphere of radius H0.

    calibration: a dict from calibrate() (its Kc, bc, H0), or give Kc=, bc=, H0= (defaults: identity, zero, and
    the mean calibrated |h|).
    """
    if calibration is not None:
        try:
            Kc = calibration["Kc"] if Kc is None else Kc
            bc = calibration["bc"] if bc is None else bc
            H0 = calibration.get("H0") if H0 is None else H0
        except (KeyError, TypeError, AttributeError) as e:
            raise ValueError(f"calibration: not a calibration from calibrate() (no {e}); or give Kc=, bc=") from None
    Kc = np.eye(3) if Kc is None else np.asarray(Kc, dtype=float)
    bc = np.zeros(3) if bc is None else np.asarray(bc, dtype=float)
    return _core.coverage(_rows3(samples, "samples"), Kc, bc, H0)


def field(lat, lon, height=0.0, time=None, model="wmm2025", model_dir=None, allow_extrapolation=False):
    """The geomagnetic field at a place and time, the keys of `harness field --json` (nT, degrees).

    lat, lon: geodetic degrees; height: metres above the WGS84 ellipsoid; time: a decimal year (2025.5), a UTC
    date "2025-08-01" or date-time "2025-08-01T12:00:00Z", or None for now. model: a GeographicLib model name.
    """
    return _core.field(float(lat), float(lon), float(height), time, model, _model_dir(model_dir),
                       allow_extrapolation)


class Run:
    """A run directory: its run.sqlite tables as pandas DataFrames and its results.json, parsed.

    Attributes: directory, meta (run_meta as a dict), one DataFrame per table (setpoints, samples, readbacks,
    events, true_fields, sim_truth; run_meta too), truth (sim_truth's JSON parsed, by key), results (the parsed
    results.json, or None when the run has none yet), tables (name -> DataFrame).
    """

    def __init__(self, directory, tables, results):
        self.directory = directory
        self.tables = tables
        for name, frame in tables.items():
            setattr(self, name, frame)
        self.meta = dict(zip(tables["run_meta"]["key"], tables["run_meta"]["value"]))
        self.truth = {k: json.loads(v) for k, v in zip(tables["sim_truth"]["key"], tables["sim_truth"]["json"])}
        self.results = results

    def __repr__(self):
        counts = ", ".join(f"{name} {len(frame)}" for name, frame in self.tables.items())
        return f"Run({self.directory!r}: {counts})"


def compare(run_a, run_b, model="vector", fail_p=0.01):
    """Two runs' calibrations compared, exactly as `harness compare RUN_A RUN_B --json` (docs/compare.md): a dict
    {"sensors": {NAME: {"model", "verdict", "chi2", "dof", "chi2_p", "largest", "parameters": [...]}}, ...}.
    A sensor's verdict is "changed" when its chi2 p-value is below fail_p. Raises ValueError naming the path or
    key for a missing run, results.json or model, or no sensor in both."""
    return json.loads(_core.compare_json(os.fspath(run_a), os.fspath(run_b), model, float(fail_p)))


def runs(dirs=".", records=True):
    """The runs under the directories, newest first, as `harness runs`: with records=True a list of flat dicts,
    one per run and sensor (the columns of `harness runs --csv`; pandas.DataFrame(hh.runs(...)) makes a table),
    else the dict of `harness runs --json`. Raises ValueError naming a directory that does not exist."""
    if isinstance(dirs, (str, os.PathLike)):
        dirs = [dirs]
    return json.loads(_core.runs_json([os.fspath(d) for d in dirs], bool(records)))


def open_run(directory):
    """Open a run directory (harness run --out DIR) read-only. Raises ValueError when DIR holds no run store or
    one of another schema version."""
    import pandas as pd  # only open_run needs pandas

    directory = os.fspath(directory)
    store = os.path.join(directory, "run.sqlite")
    if not os.path.isfile(store):
        raise ValueError(f"{directory}: no run.sqlite (not a run directory)")
    try:
        db = sqlite3.connect(f"file:{store}?mode=ro", uri=True)
        try:
            row = db.execute("SELECT value FROM run_meta WHERE key = 'schema_version'").fetchone()
            if row is None or row[0] != _SCHEMA_VERSION:
                raise ValueError(f"{store}: run store schema_version {row[0] if row else 'missing'}, this module "
                                 f"reads {_SCHEMA_VERSION}")
            tables = {name: pd.read_sql_query(f"SELECT {', '.join(cols)} FROM {name} ORDER BY rowid", db)
                      for name, cols in RUN_TABLES.items()}
        finally:
            db.close()
    except (sqlite3.DatabaseError, pd.errors.DatabaseError) as e:
        # Not SQLite, truncated, damaged, or a store without the tables: the file is not a run store.
        raise ValueError(f"{store}: not a readable run store ({e})") from None
    results = None
    results_file = os.path.join(directory, "results.json")
    if os.path.isfile(results_file):
        with open(results_file, encoding="utf-8") as f:
            results = json.load(f)
    return Run(directory, tables, results)
