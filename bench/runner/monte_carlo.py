#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Monte-Carlo benchmark of the uncertainties a campaign reports: 50 seeded simulated runs of a sphere sweep
(sweep.toml); for each sensor, the scatter of the vector calibration's offsets (bc) and scales (diagonal of
Kc) about the simulator's truth, over the runs, against the 1-sigma the calibration reports. The truth of each
run is results.json's sim_truth: the sensor seen through the configured cage, with the ambient the fit window
really had (the simulated ambient drifts).

Usage: bench/runner/monte_carlo.py BUILD_DIR [RUNS [SIM_CONFIG]]   one line per quantity, then the worst ratio
"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    build = sys.argv[1]
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 50
    sim_config = ["--sim-config", sys.argv[3]] if len(sys.argv) > 3 else []
    errors = {}  # (sensor, quantity) -> list of (error, reported sigma)
    with tempfile.TemporaryDirectory() as tmp:
        for seed in range(1, runs + 1):
            out = f"{tmp}/run{seed}"
            subprocess.run([f"{build}/bin/harness", "run", f"{HERE}/sweep.toml", "--sim", "--seed", str(seed),
                            "--out", out, "--quiet"] + sim_config, check=True, capture_output=True)
            results = json.load(open(f"{out}/results.json"))
            for sensor, o in results["sensors"].items():
                v = o["calibration"]["vector"]
                Kc_true, bc_true = o["sim_truth"]["Kc"], o["sim_truth"]["bc"]
                for i, axis in enumerate("xyz"):
                    errors.setdefault((sensor, f"bc_{axis}"), []).append(
                        (v["bc"][i] - bc_true[i], v["sigma_bc"][i]))
                    errors.setdefault((sensor, f"Kc_{axis}{axis}"), []).append(
                        (v["Kc"][i][i] - Kc_true[i][i], v["sigma_Kc"][i][i]))
    worst = 0
    print(f"{'sensor':<8} {'quantity':<8} {'scatter':>10} {'mean':>10} {'reported σ':>11} {'ratio':>6}   ({runs} runs)")
    for (sensor, q), pairs in sorted(errors.items()):
        e = np.array([p[0] for p in pairs])
        s = np.array([p[1] for p in pairs])
        scatter = np.sqrt(np.mean(e ** 2))  # about the truth, so a bias counts too (its mean is printed)
        ratio = scatter / np.median(s)
        worst = max(worst, ratio)
        print(f"{sensor:<8} {q:<8} {scatter:>10.3g} {np.mean(e):>10.2g} {np.median(s):>11.3g} {ratio:>6.2f}")
    print(f"worst ratio {worst:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
