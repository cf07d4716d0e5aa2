#!/usr/bin/env python3
"""Monte-Carlo check of the total uncertainties (sigma_total_Kc, sigma_total_bc) the analysis reports: N seeded
simulated runs of the validation campaign; per sensor, model (vector, known_magnitude) and parameter, the RMS
over the runs of z = (estimate - truth) / sigma_total, and its mean with its standard error. The estimate is
the calibration as it is scored (R·Kc, R·bc; R = identity for vector).

Two truths: `chip` (results.json sim_truth.chip: the chip against the true field, what a perfect cage gives)
and `cage` (sim_truth: the sensor as the commanded fields see it). An [uncertainty] table (--stated FILE,
appended to the recorded cage text before `harness report`) makes the cage's stated uncertainty part of the
total; it is honest against the chip truth only when the simulated cage's errors are drawn from that same
statement.

Usage: bench/runner/budget_monte_carlo.py BUILD_DIR [RUNS] [--stated FILE] [--sim-config FILE]
"""
import argparse
import json
import math
import os
import sqlite3
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SCENARIO = os.path.join(HERE, "..", "..", "scenarios", "validation.toml")


def scored(cal, model):
    Kc, bc = cal["Kc"], cal["bc"]
    if model == "vector":
        return Kc, bc
    R = cal["alignment_rotation"]
    RKc = [[sum(R[r][k] * Kc[k][c] for k in range(3)) for c in range(3)] for r in range(3)]
    Rbc = [sum(R[r][k] * bc[k] for k in range(3)) for r in range(3)]
    return RKc, Rbc


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("runs", type=int, nargs="?", default=50)
    ap.add_argument("--stated")
    ap.add_argument("--sim-config")
    a = ap.parse_args()
    extra = ["--sim-config", a.sim_config] if a.sim_config else []
    z = {}  # (truth, sensor, model, parameter) -> list of z
    with tempfile.TemporaryDirectory() as tmp:
        for seed in range(1, a.runs + 1):
            out = f"{tmp}/run{seed}"
            subprocess.run([f"{a.build}/bin/harness", "run", SCENARIO, "--sim", "--seed", str(seed), "--out", out,
                            "--quiet"] + extra, capture_output=True)
            if a.stated:
                db = sqlite3.connect(f"{out}/run.sqlite")
                text = db.execute("select value from run_meta where key = 'cage_text'").fetchone()[0]
                db.execute("update run_meta set value = ? where key = 'cage_text'",
                           (text + "\n" + open(a.stated).read(),))
                db.commit()
                db.close()
                subprocess.run([f"{a.build}/bin/harness", "report", out], check=True, capture_output=True)
            results = json.load(open(f"{out}/results.json"))
            for sensor, o in results["sensors"].items():
                truths = {"cage": o["sim_truth"], "chip": o["sim_truth"]["chip"]}
                for model in ("vector", "known_magnitude"):
                    cal = o["calibration"][model]
                    if "refused" in cal or cal.get("sigma_total_Kc") is None:
                        continue
                    Kc, bc = scored(cal, model)
                    sK, sb = cal["sigma_total_Kc"], cal["sigma_total_bc"]
                    for name, t in truths.items():
                        for r in range(3):
                            for c in range(3):
                                z.setdefault((name, sensor, model, f"Kc{'xyz'[r]}{'xyz'[c]}"), []).append(
                                    (Kc[r][c] - t["Kc"][r][c]) / sK[r][c])
                            z.setdefault((name, sensor, model, f"bc_{'xyz'[r]}"), []).append(
                                (bc[r] - t["bc"][r]) / sb[r])
    print(f"{'truth':<5} {'sensor':<8} {'model':<16} {'param':<6} {'RMS z':>7} {'mean z':>7} {'±se':>5}"
          f"   ({a.runs} runs{', stated ' + a.stated if a.stated else ''})")
    for key, v in sorted(z.items()):
        n = len(v)
        mean = sum(v) / n
        rms = math.sqrt(sum(x * x for x in v) / n)
        se = math.sqrt(sum((x - mean) ** 2 for x in v) / (n - 1) / n) if n > 1 else 0.0
        print(f"{key[0]:<5} {key[1]:<8} {key[2]:<16} {key[3]:<6} {rms:>7.2f} {mean:>7.2f} {se:>5.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
