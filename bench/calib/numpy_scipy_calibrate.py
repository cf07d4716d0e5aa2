#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The numpy + scipy calibration a user would write, for the side-by-side timing in whole_process.py:
np.loadtxt, the full-ellipsoid algebraic least squares, a Levenberg-Marquardt refinement of |Kc·raw + bc| - H0
with scipy.optimize.least_squares (analytic Jacobian), 1-sigma from the Jacobian, scipy.spatial.ConvexHull
coverage. Prints the same headline numbers as `harness calibrate --json`.

Usage: numpy_scipy_calibrate.py FILE.csv
"""
import json
import sys

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial import ConvexHull


def sym(t):
    return np.array([[t[0], t[3], t[4]], [t[3], t[1], t[5]], [t[4], t[5], t[2]]])


def main():
    raw = np.loadtxt(sys.argv[1], delimiter=",", skiprows=1)
    x, y, z = raw.T
    design = np.column_stack([y * y, z * z, x * y, x * z, y * z, x, y, z, np.ones_like(x)])
    p, *_ = np.linalg.lstsq(design, -x * x, rcond=None)
    M = np.array([[1, p[2] / 2, p[3] / 2], [p[2] / 2, p[0], p[4] / 2], [p[3] / 2, p[4] / 2, p[1]]])
    n = p[5:8] / 2
    centre = -np.linalg.solve(M, n)
    S = n @ np.linalg.solve(M, n) - p[8]
    w, V = np.linalg.eigh(M / S)
    H0 = np.mean(1 / np.sqrt(w))
    Kc = H0 * V @ np.diag(np.sqrt(w)) @ V.T
    bc = -Kc @ centre

    def residual(t):
        return np.linalg.norm(raw @ sym(t).T + t[6:], axis=1) - H0

    def jacobian(t):
        h = raw @ sym(t).T + t[6:]
        u = h / np.linalg.norm(h, axis=1)[:, None]
        return np.column_stack([u[:, 0] * x, u[:, 1] * y, u[:, 2] * z, u[:, 0] * y + u[:, 1] * x,
                                u[:, 0] * z + u[:, 2] * x, u[:, 1] * z + u[:, 2] * y, u])

    t0 = np.concatenate([[Kc[0, 0], Kc[1, 1], Kc[2, 2], Kc[0, 1], Kc[0, 2], Kc[1, 2]], bc])
    sol = least_squares(residual, t0, jac=jacobian, method="lm")
    Kc, bc = sym(sol.x), sol.x[6:]
    r = sol.fun
    cov = (r @ r / (len(r) - 9)) * np.linalg.inv(sol.jac.T @ sol.jac)
    calibrated = raw @ Kc.T + bc
    coverage = ConvexHull(calibrated).volume / (4 / 3 * np.pi * H0 ** 3)
    print(json.dumps({"Kc": Kc.tolist(), "bc": bc.tolist(), "H0": H0, "coverage": coverage,
                      "residual_rms_uT": float(np.sqrt(np.mean(r * r))), "sigma": np.sqrt(np.diag(cov)).tolist()}))


if __name__ == "__main__":
    main()
