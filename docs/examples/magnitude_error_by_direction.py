#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Notebook-style example of docs/python.md: load a run, apply each sensor's vector calibration from
results.json to its raw samples, and look at the |B| error against the direction of the commanded field.

    PYTHONPATH=build/python python3 docs/examples/magnitude_error_by_direction.py runs/smoke [errors.png]

Prints per sensor the RMS |B| error over the sphere-sweep set points and the worst direction; plots the error
against azimuth and elevation when matplotlib is installed (skipped otherwise).
"""
import sys

import numpy as np

import helmholtz_harness as hh

run = hh.open_run(sys.argv[1])
print(run)

# One row per sample with its set point's commanded field: a pandas merge on the set-point number.
sweep = run.setpoints[run.setpoints["step_kind"] == "sphere_sweep"]
samples = run.samples[run.samples["flags"] == 0].merge(sweep, on="setpoint")

errors = {}
for sensor, rows in samples.groupby("sensor"):
    cal = run.results["sensors"][sensor]["calibration"]["vector"]
    Kc, bc = np.array(cal["Kc"]), np.array(cal["bc"])
    raw = rows[["x_uT", "y_uT", "z_uT"]].to_numpy()
    B = rows[["commanded_x_uT", "commanded_y_uT", "commanded_z_uT"]].to_numpy()
    h = raw @ Kc.T + bc
    error_nT = 1e3 * (np.linalg.norm(h, axis=1) - np.linalg.norm(B, axis=1))
    azimuth = np.degrees(np.arctan2(B[:, 1], B[:, 0]))
    elevation = np.degrees(np.arcsin(B[:, 2] / np.linalg.norm(B, axis=1)))
    errors[sensor] = (azimuth, elevation, error_nT)
    worst = np.argmax(np.abs(error_nT))
    print(f"{sensor}: {len(rows)} samples on {rows['setpoint'].nunique()} sweep set points, |B| error RMS "
          f"{np.sqrt(np.mean(error_nT ** 2)):.1f} nT, worst {error_nT[worst]:+.1f} nT at azimuth "
          f"{azimuth[worst]:.0f}°, elevation {elevation[worst]:.0f}°")

if not errors:
    sys.exit("no sphere-sweep samples in this run")

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no plot")
    sys.exit(0)

fig, axes = plt.subplots(1, len(errors), figsize=(5 * len(errors), 4), squeeze=False)
for ax, (sensor, (azimuth, elevation, error_nT)) in zip(axes[0], errors.items()):
    points = ax.scatter(azimuth, elevation, c=error_nT, cmap="coolwarm", s=12)
    ax.set(title=f"{sensor}: |B| error (nT)", xlabel="azimuth (°)", ylabel="elevation (°)")
    fig.colorbar(points, ax=ax)
out = sys.argv[2] if len(sys.argv) > 2 else "magnitude_error.png"
fig.savefig(out, dpi=100, bbox_inches="tight")
print(f"plot: {out}")
