#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The Python module against the CLI, under Debian's python3 (tests/package/CMakeLists.txt runs it with
PYTHONPATH=build/python):

- calibrate agrees with `harness calibrate --json` to 1e-12 on the same file, for several models and options,
  given the file's path or the samples as a numpy array; same keys; the errors are ValueError and
  CalibrationRefused;
- coverage reproduces the calibration's coverage factor; field agrees with `harness field --json`;
- open_run reads a simulated smoke run: each frame has the documented columns (those of run.sqlite) and the
  row counts of the store and of results.json;
- compare and runs return the dicts of `harness compare --json` and `harness runs --json` / the rows of
  `harness runs --csv`, and raise ValueError naming the path or key.

    python_module_test.py HARNESS SOURCE_DIR WORK_DIR
"""
import json
import math
import os
import shutil
import sqlite3
import subprocess
import sys

import numpy as np

import helmholtz_harness as hh

harness, source_dir, work = sys.argv[1], sys.argv[2], sys.argv[3]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []
checks = 0


def check(condition, what):
    global checks
    checks += 1
    if not condition:
        failures.append(what)
        print("FAIL:", what)


def cli_json(*args):
    out = subprocess.run([harness, *args], capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(f"harness {' '.join(args)} exited {out.returncode}: {out.stderr}")
    return json.loads(out.stdout)


def compare(cli, py, where, tolerance=1e-12):
    """Every key of the CLI's JSON in the module's dict with the same value (numbers to `tolerance`, relative to
    max(1, |value|)); created_utc differs by construction."""
    check(set(cli) == set(py), f"{where}: keys differ: {sorted(set(cli) ^ set(py))}")
    for key in cli.keys() & py.keys():
        if key == "created_utc":
            continue
        a, b = cli[key], py[key]
        if isinstance(b, np.ndarray):
            b = b.tolist()
        if isinstance(a, (int, float)) and not isinstance(a, bool) and a is not None:
            ok = b is not None and abs(a - b) <= tolerance * max(1.0, abs(a))
        elif isinstance(a, list) and a and not isinstance(a[0], str):
            aa, bb = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
            ok = aa.shape == bb.shape and bool(np.all(np.abs(aa - bb) <= tolerance * np.maximum(1.0, np.abs(aa))))
        else:
            ok = a == b
        check(ok, f"{where}: {key}: CLI {a!r} vs module {b!r}")


# A rotation dataset whose truth is not the model: full soft iron, hard iron, noise, quantisation, a few spikes.
rng = np.random.default_rng(7)
K = np.array([[1.07, 0.04, -0.02], [0.01, 0.93, 0.05], [-0.03, 0.02, 1.03]])
b = np.array([8.0, -5.5, 2.25])
d = rng.normal(size=(800, 3))
h = 23.4 * d / np.linalg.norm(d, axis=1, keepdims=True)
raw = h @ K.T + b + rng.normal(scale=0.04, size=h.shape)
raw = np.round(raw / 0.015) * 0.015
spiky = raw.copy()
spiky[::97] += rng.uniform(-300, 300, size=spiky[::97].shape)  # gross outliers, for robust=True
magnitude = np.full(len(raw), 23.4)


def write_csv(name, rows):
    path = os.path.join(work, name)
    with open(path, "w") as f:
        f.write("mx,my,mz,B\n")
        for row, m in zip(rows, magnitude):
            f.write(f"{row[0]!r},{row[1]!r},{row[2]!r},{m!r}\n")
    return path


clean_csv, spiky_csv = write_csv("rotation.csv", raw), write_csv("spiky.csv", spiky)
cases = [
    (clean_csv, raw, [], {}),
    (clean_csv, raw, ["--model", "diagonal"], {"model": "diagonal"}),
    (spiky_csv, spiky, ["--model", "auto", "--robust"], {"model": "auto", "robust": True}),
    (spiky_csv, spiky, ["--robust", "--field-magnitude", "23.4", "--noise-sigma", "0.04"],
     {"robust": True, "field_magnitude": 23.4, "noise_sigma": 0.04}),
    (clean_csv, raw, ["--magnitude-column", "B"], {"magnitude_column": "B"}),
]
for csv, samples, cli_args, kwargs in cases:
    where = f"calibrate {os.path.basename(csv)} " + (" ".join(cli_args) or "(defaults)")
    cli = cli_json("calibrate", csv, "--columns", "mx,my,mz", "--json", *cli_args)
    from_file = hh.calibrate(csv, columns=["mx", "my", "mz"], **kwargs)
    compare(cli, from_file, where + " [file]")
    check(isinstance(from_file["Kc"], np.ndarray) and from_file["Kc"].shape == (3, 3), where + ": Kc is a 3x3 array")
    # The same samples as an array (parsed by numpy, not the CLI's reader): the same fit; provenance says so.
    array_kwargs = dict(kwargs)
    if array_kwargs.pop("magnitude_column", None):
        array_kwargs["field_magnitudes"] = magnitude
    from_array = hh.calibrate(np.loadtxt(csv, delimiter=",", skiprows=1, usecols=(0, 1, 2)), **array_kwargs)
    check(from_array["input"] == {"file": "array", "sha256": None, "columns": ["x", "y", "z"]},
          where + f": array provenance {from_array['input']}")
    cli_array = dict(cli, input=from_array["input"])
    compare(cli_array, from_array, where + " [array]")
    if cli["coverage"] is not None and not cli["outliers"]:
        check(abs(hh.coverage(samples, from_file) - cli["coverage"]) <= 1e-12,
              where + f": coverage() {hh.coverage(samples, from_file)} = the fit's {cli['coverage']}")
    if "robust" in kwargs:
        check(len(cli["outliers"]) > 0, where + ": outliers flagged")

# The vector model against reference columns.
vec_csv = os.path.join(work, "vector.csv")
ref = h[:60]
with open(vec_csv, "w") as f:
    f.write("x,y,z,bx,by,bz\n")
    for r, q in zip(ref @ K.T + b + rng.normal(scale=0.04, size=ref.shape), ref):
        f.write(",".join(repr(v) for v in (*r, *q)) + "\n")
cli = cli_json("calibrate", vec_csv, "--model", "vector", "--reference-columns", "bx,by,bz", "--json")
compare(cli, hh.calibrate(vec_csv, model="vector", reference_columns=["bx", "by", "bz"]), "calibrate vector")

# Errors: bad shapes and options are ValueError, undetermined data CalibrationRefused, both naming the value.
for bad, call in [("shape", lambda: hh.calibrate(np.zeros((10, 2)))),
                  ("model", lambda: hh.calibrate(raw, model="ellipse")),
                  ("vector without reference", lambda: hh.calibrate(raw, model="vector")),
                  ("missing file", lambda: hh.calibrate(os.path.join(work, "absent.csv")))]:
    try:
        call()
        check(False, f"{bad}: no error")
    except ValueError as e:
        check(not isinstance(e, hh.CalibrationRefused) and str(e), f"{bad}: ValueError with a message ({e})")
planar = np.column_stack([rng.normal(size=100), rng.normal(size=100), np.zeros(100)])
try:
    hh.calibrate(planar)
    check(False, "planar samples: no error")
except hh.CalibrationRefused as e:
    check(str(e) != "", f"planar samples refused ({e})")

# field() against harness field --json.
cli = cli_json("field", "--lat", "-34.92", "--lon", "-57.95", "--height", "20", "--time", "2025-08-01", "--json")
compare(cli, hh.field(-34.92, -57.95, 20, "2025-08-01"), "field")
check(abs(hh.field(-34.92, -57.95, 20, cli["time_decimal_year"])["total_nT"] - cli["total_nT"]) < 1e-9,
      "field with a decimal year")
try:
    hh.field(95, 0, 0, "2025-08-01")
    check(False, "latitude 95: no error")
except ValueError as e:
    check("95" in str(e), f"latitude 95 refused naming it ({e})")

# open_run on a simulated smoke run.
run_dir = os.path.join(work, "smoke")
subprocess.run([harness, "run", os.path.join(source_dir, "scenarios", "smoke.toml"), "--sim", "--out", run_dir,
                "--quiet"], check=False, capture_output=True)
run = hh.open_run(run_dir)
db = sqlite3.connect(os.path.join(run_dir, "run.sqlite"))
for table, columns in hh.RUN_TABLES.items():
    schema = [row[1] for row in db.execute(f"PRAGMA table_info({table})")]
    frame = getattr(run, table)
    check(list(frame.columns) == schema == columns, f"{table}: columns {list(frame.columns)} vs store {schema}")
    count = db.execute(f"SELECT COUNT(*) FROM {table}").fetchone()[0]
    check(len(frame) == count, f"{table}: {len(frame)} rows vs {count} in the store")
check(len(run.setpoints) == 42 == run.results["run"]["setpoints_committed"], "42 set points, as results.json says")
for sensor, s in run.results["sensors"].items():
    check((run.samples["sensor"] == sensor).sum() == s["n_samples"], f"{sensor}: samples as results.json counts")
check(run.meta["schema_version"] == "1" and run.meta["status"] == "complete", f"run_meta: {run.meta.get('status')}")
check(set(run.truth) == {"cage", "sensor.rm3100", "sensor.mmc5983"}, f"sim_truth keys {sorted(run.truth)}")
check(len(run.true_fields) == 42, "a true field per set point (simulation)")
check(math.isfinite(run.samples["x_uT"].abs().max()), "samples are numbers")
# harness export's samples.csv: one sensor's rows, as the CLI's --sensor reads them; both sensors refused.
export_dir = os.path.join(work, "smoke-csv")
subprocess.run([harness, "export", run_dir, "--csv", export_dir], check=True, capture_output=True)
exported = os.path.join(export_dir, "samples.csv")
reference = ["commanded_x_uT", "commanded_y_uT", "commanded_z_uT"]
cli = cli_json("calibrate", exported, "--sensor", "rm3100", "--model", "vector", "--reference-columns",
               ",".join(reference), "--json")
from_export = hh.calibrate(exported, model="vector", reference_columns=reference, sensor="rm3100")
compare(cli, from_export, "calibrate export samples.csv --sensor rm3100")
check(from_export["input"]["sensor"] == "rm3100" and from_export["input"]["rows_left_out"]["other_sensors"] ==
      run.results["sensors"]["mmc5983"]["n_samples"], f"rows read: {from_export['input']}")
try:
    hh.calibrate(exported, model="vector", reference_columns=reference)
    check(False, "export samples.csv of two sensors: no error")
except ValueError as e:
    check("2 sensors" in str(e), f"two sensors refused ({e})")
try:
    hh.open_run(work)
    check(False, "open_run of a directory without run.sqlite: no error")
except ValueError as e:
    check("run.sqlite" in str(e), f"not a run directory ({e})")

# Issue 24: bad input raised KeyError, RuntimeError or sqlite3.DatabaseError where docs/python.md promises
# ValueError, naming what is wrong.
garbage = os.path.join(work, "garbage-run")
os.makedirs(garbage)
with open(os.path.join(garbage, "run.sqlite"), "wb") as f:
    f.write(b"not a database " * 100)
tableless = os.path.join(work, "tableless-run")
os.makedirs(tableless)
sqlite3.connect(os.path.join(tableless, "run.sqlite")).execute("CREATE TABLE other (a)").connection.commit()
truncated = os.path.join(work, "truncated-run")
os.makedirs(truncated)
with open(os.path.join(run_dir, "run.sqlite"), "rb") as f:
    head = f.read(4096)
with open(os.path.join(truncated, "run.sqlite"), "wb") as f:
    f.write(head)
for bad, call, says in [
        ("coverage with a dict that is no calibration", lambda: hh.coverage(raw, {"bc": [0, 0, 0]}), "Kc"),
        ("field with a list for time", lambda: hh.field(0, 0, 0, [1, 2]), "time=[1, 2]"),
        ("open_run of a file that is not SQLite", lambda: hh.open_run(garbage), "not a readable run store"),
        ("open_run of a store without run_meta", lambda: hh.open_run(tableless), "run_meta"),
        ("open_run of a truncated store", lambda: hh.open_run(truncated), "run.sqlite")]:
    try:
        call()
        check(False, f"{bad}: no error")
    except ValueError as e:
        check(says in str(e), f"{bad}: ValueError naming {says!r} ({e})")
    except Exception as e:  # noqa: BLE001 - the defect: any other type
        check(False, f"{bad}: {type(e).__module__}.{type(e).__name__} instead of ValueError ({e})")

# compare and runs: the dicts of `harness compare --json` and `harness runs --json`/`--csv`, on two simulated
# runs of one chip in one cage (the ideal profile with its cage's truth fixed by [cage] truth_seed).
ideal = open(os.path.join(source_dir, "scenarios", "sim", "ideal.toml"), encoding="utf-8").read()
same_cage = os.path.join(work, "same-cage.toml")
with open(same_cage, "w", encoding="utf-8") as f:
    f.write(ideal.replace("[cage]\n", "[cage]\ntruth_seed = 7\n", 1))
programme = os.path.join(work, "programme")
for name, seed in (("before", "1"), ("after", "2")):
    subprocess.run([harness, "run", os.path.join(source_dir, "scenarios", "smoke.toml"), "--sim", "--sim-config",
                    same_cage, "--seed", seed, "--out", os.path.join(programme, name), "--quiet"], check=True,
                   stdout=subprocess.DEVNULL)
before, after = os.path.join(programme, "before"), os.path.join(programme, "after")
cli = subprocess.run([harness, "compare", before, after, "--json"], capture_output=True, text=True)
check(cli.returncode == 0, f"harness compare of one chip twice: exit 0 ({cli.returncode}: {cli.stderr})")
py_compare = hh.compare(before, after)
check(py_compare == json.loads(cli.stdout), "compare() is the dict of harness compare --json")
check(set(py_compare["sensors"]) == {"rm3100", "mmc5983"}, "compare(): both sensors")
check(all(s["verdict"] == "unchanged" for s in py_compare["sensors"].values()), "compare(): unchanged")
records = hh.runs([programme])
csv_text = subprocess.run([harness, "runs", programme, "--csv"], capture_output=True, text=True, check=True).stdout
header = csv_text.splitlines()[0].split(",")
check(len(records) == 4 and all(list(r) == header for r in records),
      f"runs(): one record per run and sensor with the CSV's columns ({len(records)} records)")
check(records[0]["started_utc"] >= records[-1]["started_utc"], "runs(): newest first")
check(hh.runs(programme, records=False) == json.loads(
    subprocess.run([harness, "runs", programme, "--json"], capture_output=True, text=True, check=True).stdout),
    "runs(records=False) is the dict of harness runs --json")
for bad, call, says in [
        ("compare with a missing run", lambda: hh.compare(before, os.path.join(work, "nowhere")), "nowhere"),
        ("compare with an absent model", lambda: hh.compare(before, after, model="joint"), "joint"),
        ("runs of a missing directory", lambda: hh.runs(os.path.join(work, "nowhere")), "nowhere")]:
    try:
        call()
        check(False, f"{bad}: no error")
    except ValueError as e:
        check(says in str(e), f"{bad}: ValueError naming {says!r} ({e})")

print(f"{checks} checks, {len(failures)} failure(s)")
sys.exit(1 if failures else 0)
