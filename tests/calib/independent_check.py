#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Independent checks of `harness calibrate` (run by ctest):

1. model `diagonal` against the equations of Hu et al. 2019 written out again here in numpy (np.linalg.lstsq on the
   uncentred design x² + Ay² + Bz² + Fx + Gy + Hz + I = 0): Kc, bc and H0 to 1e-9 relative;
2. the coverage factor against scipy.spatial.ConvexHull on the calibrated samples: 1e-9 relative.

Usage: independent_check.py PATH/TO/harness
"""
import json
import subprocess
import sys
import tempfile

import numpy as np
from scipy.spatial import ConvexHull

TOL = 1e-9


def hu2019_diagonal(raw):
    x, y, z = raw.T
    design = np.column_stack([y * y, z * z, x, y, z, np.ones_like(x)])
    (A, B, F, G, H, I), *_ = np.linalg.lstsq(design, -x * x, rcond=None)
    centre = np.array([-F / 2, -G / (2 * A), -H / (2 * B)])
    S = F * F / 4 + G * G / (4 * A) + H * H / (4 * B) - I
    radii = np.sqrt([S, S / A, S / B])
    H0 = radii.mean()
    Kc = np.diag(H0 / radii)
    return Kc, -Kc @ centre, H0


def datasets():
    rng = np.random.default_rng(20190101)
    H = 50.0
    d = rng.normal(size=(3000, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    slide_K, slide_b = np.diag([1.1, 1.5, 0.8]), np.array([1.2, -0.9, 1.4])
    yield "Hu et al. 2019 slide", (slide_K @ (H * d).T).T + slide_b + rng.normal(scale=0.05, size=d.shape)
    # a cap of 45 degrees around +z left empty, with soft iron
    keep = d[:, 2] < np.cos(np.radians(45))
    soft = np.array([[1.02, 0.008, -0.008], [0.008, 0.97, 0.008], [-0.008, 0.008, 1.01]])
    yield "missing cap, soft iron", (soft @ (H * d[keep]).T).T + [2.5, -1.7, 0.9] + rng.normal(
        scale=0.05, size=d[keep].shape)


def harness_json(harness, csv, model):
    out = subprocess.run([harness, "calibrate", csv, "--model", model, "--json"], check=True, capture_output=True,
                         text=True).stdout
    return json.loads(out)


def check_close(what, got, want):
    got, want = np.asarray(got, float), np.asarray(want, float)
    rel = np.max(np.abs(got - want) / np.maximum(np.abs(want), 1e-300)[...])
    ok = rel <= TOL
    print(f"  {what:<34} max relative difference {rel:.2e} {'ok' if ok else 'FAIL'}")
    return ok


def main():
    harness = sys.argv[1]
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        for name, raw in datasets():
            csv = f"{tmp}/samples.csv"
            np.savetxt(csv, raw, delimiter=",", header="x,y,z", comments="", fmt="%.17g")
            raw = np.loadtxt(csv, delimiter=",", skiprows=1)  # the very doubles the harness reads
            print(f"{name}: {len(raw)} samples")
            j = harness_json(harness, csv, "diagonal")
            Kc, bc, H0 = hu2019_diagonal(raw)
            ok &= check_close("diagonal Kc (diagonal entries)", np.diag(j["Kc"]), np.diag(Kc))
            off_diagonal = np.abs(np.array(j["Kc"]) - np.diag(np.diag(j["Kc"]))).max()
            print(f"  diagonal off-diagonal entries      {off_diagonal} {'ok' if off_diagonal == 0 else 'FAIL'}")
            ok &= off_diagonal == 0
            ok &= check_close("diagonal bc", j["bc"], bc)
            ok &= check_close("diagonal H0", j["H0"], H0)
            for model in ("diagonal", "full"):
                j = harness_json(harness, csv, model)
                calibrated = raw @ np.array(j["Kc"]).T + np.array(j["bc"])
                coverage = ConvexHull(calibrated).volume / (4 / 3 * np.pi * j["H0"] ** 3)
                ok &= check_close(f"{model} coverage vs scipy ConvexHull", j["coverage"], coverage)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
