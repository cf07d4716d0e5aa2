#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Monte-Carlo check of the total uncertainties the analysis reports, against the chip's own truth (what a
perfect cage would give): N seeded simulated runs of the validation campaign (one process at a time, niced),
then per sensor

- vector (12 parameters: Kc, bc): RMS over the runs of z = (estimate - truth) / sigma_total, and the mean z with
  its standard error;
- known_magnitude (9 parameters: the 6 of its symmetric Kc and bc, compared in the symmetric gauge: truth
  Kc = (K K^T)^-1/2, bc = -Kc b; estimate and sigma results.json's symmetric_Kc/bc, sigma_total_*_symmetric);
- the hold-out coverage: the share of hold-out readings (every sample of every hold-out set point, vector
  calibration applied to the recorded reading) whose error against the TRUE field (the dwell's mean true field,
  run.sqlite true_fields) is at most the stated accuracy.vector.vector_U95_uT, pooled and per run.

Also `cage` truth (sim_truth: the sensor as the commanded fields see it) with --both.
An [uncertainty] table (--stated FILE, appended to the recorded cage text before `harness report`) makes the
cage's stated uncertainty part of the total.

--reanalyse re-runs `harness report` of BUILD_DIR on every kept run first (a change of the analysis, measured
on the same campaigns without re-running them: the campaigns cost ~10 s each, a report ~1 s).

Usage: bench/runner/budget_monte_carlo.py BUILD_DIR [RUNS] [--keep DIR] [--stated FILE] [--sim-config FILE]
       [--scenario FILE] [--both] [--first-seed N] [--reanalyse]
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
AXES = "xyz"
SYM = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)]


# 3x3 linear algebra in plain Python (lists of rows), so the script needs nothing beyond the standard library.
def mat(a, b):
    return [[sum(a[r][k] * b[k][c] for k in range(3)) for c in range(3)] for r in range(3)]


def matvec(a, v):
    return [sum(a[r][k] * v[k] for k in range(3)) for r in range(3)]


def transpose(a):
    return [[a[c][r] for c in range(3)] for r in range(3)]


def norm(v):
    return math.sqrt(sum(x * x for x in v))


def inv_sqrt_sym(m):
    """M^-1/2 of a symmetric positive 3x3 by Jacobi rotations."""
    a = [row[:] for row in m]
    v = [[float(r == c) for c in range(3)] for r in range(3)]
    for _ in range(100):
        off = max(abs(a[0][1]), abs(a[0][2]), abs(a[1][2]))
        if off < 1e-15 * max(abs(a[i][i]) for i in range(3)):
            break
        for p, q in ((0, 1), (0, 2), (1, 2)):
            if a[p][q] == 0:
                continue
            theta = (a[q][q] - a[p][p]) / (2 * a[p][q])
            t = math.copysign(1, theta) / (abs(theta) + math.sqrt(theta * theta + 1))
            c = 1 / math.sqrt(t * t + 1)
            s = t * c
            J = [[float(r == k) for k in range(3)] for r in range(3)]
            J[p][p] = J[q][q] = c
            J[p][q], J[q][p] = s, -s
            a = mat(transpose(J), mat(a, J))
            v = mat(v, J)
    d = [[(a[r][r] ** -0.5 if r == c else 0.0) for c in range(3)] for r in range(3)]
    return mat(v, mat(d, transpose(v)))


def scored(cal, model):
    Kc, bc = cal["Kc"], cal["bc"]
    if model == "vector":
        return Kc, bc
    R = cal["alignment_rotation"]
    return mat(R, Kc), matvec(R, bc)


def holdout_errors(out, sensor, cal):
    """Errors (µT) of every hold-out reading against the dwell's mean true field."""
    db = sqlite3.connect(f"{out}/run.sqlite")
    truth = {r[0]: list(r[1:]) for r in db.execute("select setpoint, true_x_uT, true_y_uT, true_z_uT from true_fields")}
    rows = db.execute("select s.setpoint, s.x_uT, s.y_uT, s.z_uT from samples s join setpoints p "
                      "on s.setpoint = p.setpoint where p.role = 'holdout' and s.sensor = ? and s.flags = 0",
                      (sensor,)).fetchall()
    db.close()
    Kc, bc = cal["Kc"], cal["bc"]
    out = []
    for r in rows:
        if r[0] in truth:
            h = matvec(Kc, r[1:])
            out.append(norm([h[k] + bc[k] - truth[r[0]][k] for k in range(3)]))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("runs", type=int, nargs="?", default=50)
    ap.add_argument("--keep", help="run directories here; existing runs are reused")
    ap.add_argument("--stated")
    ap.add_argument("--sim-config")
    ap.add_argument("--scenario", default=SCENARIO)
    ap.add_argument("--both", action="store_true", help="also against the sensor as the commanded fields see it")
    ap.add_argument("--first-seed", type=int, default=1, help="seeds FIRST .. FIRST + RUNS - 1")
    ap.add_argument("--reanalyse", action="store_true", help="harness report on kept runs before reading them")
    a = ap.parse_args()
    extra = ["--sim-config", a.sim_config] if a.sim_config else []
    z = {}  # (truth, sensor, model, parameter) -> list of z
    coverage = {}  # sensor -> list of (covered, total) per run
    tmp = tempfile.TemporaryDirectory()
    base = a.keep or tmp.name
    os.makedirs(base, exist_ok=True)
    for seed in range(a.first_seed, a.first_seed + a.runs):
        out = f"{base}/run{seed}"
        if not os.path.exists(f"{out}/results.json"):
            subprocess.run(["nice", f"{a.build}/bin/harness", "run", a.scenario, "--sim", "--seed", str(seed), "--out",
                            out, "--quiet"] + extra, capture_output=True)
            if a.stated:
                db = sqlite3.connect(f"{out}/run.sqlite")
                text = db.execute("select value from run_meta where key = 'cage_text'").fetchone()[0]
                db.execute("update run_meta set value = ? where key = 'cage_text'", (text + "\n" + open(a.stated).read(),))
                db.commit()
                db.close()
                subprocess.run([f"{a.build}/bin/harness", "report", out], check=True, capture_output=True)
        elif a.reanalyse:
            # 5: the report was written and a check failed, which a seed of the realistic profile may do.
            rc = subprocess.run(["nice", f"{a.build}/bin/harness", "report", out], capture_output=True).returncode
            if rc not in (0, 5):
                sys.exit(f"harness report {out}: exit {rc}")
        results = json.load(open(f"{out}/results.json"))
        for sensor, o in results["sensors"].items():
            truths = {"chip": o["sim_truth"]["chip"]}
            if a.both:
                truths["cage"] = o["sim_truth"]
            v = o["calibration"]["vector"]
            if "refused" not in v and v.get("sigma_total_Kc") is not None:
                Kc, bc = scored(v, "vector")
                sK, sb = v["sigma_total_Kc"], v["sigma_total_bc"]
                for name, t in truths.items():
                    for r in range(3):
                        for c in range(3):
                            z.setdefault((name, sensor, "vector", f"Kc{AXES[r]}{AXES[c]}"), []).append(
                                (Kc[r][c] - t["Kc"][r][c]) / sK[r][c])
                        z.setdefault((name, sensor, "vector", f"bc_{AXES[r]}"), []).append((bc[r] - t["bc"][r]) / sb[r])
                U = o["accuracy"]["vector"]["vector_U95_uT"]
                e = holdout_errors(out, sensor, v)
                coverage.setdefault(sensor, []).append((sum(x <= U for x in e), len(e), U))
            k = o["calibration"]["known_magnitude"]
            if "refused" not in k and k.get("sigma_total_Kc_symmetric") is not None:
                Ks, bs = k["symmetric_Kc"], k["symmetric_bc"]
                sK, sb = k["sigma_total_Kc_symmetric"], k["sigma_total_bc_symmetric"]
                for name, t in truths.items():
                    Kt = inv_sqrt_sym(mat(t["K"], transpose(t["K"])))
                    bt = [-x for x in matvec(Kt, t["b_uT"])]
                    for r, c in SYM:
                        z.setdefault((name, sensor, "known_magnitude", f"S{AXES[r]}{AXES[c]}"), []).append(
                            (Ks[r][c] - Kt[r][c]) / sK[r][c])
                    for r in range(3):
                        z.setdefault((name, sensor, "known_magnitude", f"bc_{AXES[r]}"), []).append(
                            (bs[r] - bt[r]) / sb[r])
        print(f"run {seed} done", file=sys.stderr, flush=True)
    print(f"{'truth':<5} {'sensor':<8} {'model':<16} {'param':<6} {'RMS z':>7} {'mean z':>7} {'±se':>5} {'ok':>3}"
          f"   ({a.runs} runs, seeds {a.first_seed}-{a.first_seed + a.runs - 1}"
          f"{', stated ' + a.stated if a.stated else ''})")
    summary = {}
    for key, v in sorted(z.items()):
        n = len(v)
        mean = sum(v) / n
        rms = math.sqrt(sum(x * x for x in v) / n)
        se = math.sqrt(sum((x - mean) ** 2 for x in v) / (n - 1) / n) if n > 1 else 0.0
        ok = 0.8 <= rms <= 1.25 and abs(mean) <= 3 * se
        summary.setdefault(key[:3], []).append((rms, mean, se, ok))
        print(f"{key[0]:<5} {key[1]:<8} {key[2]:<16} {key[3]:<6} {rms:>7.2f} {mean:>7.2f} {se:>5.2f} {'yes' if ok else 'NO':>3}")
    print()
    for key, rows in sorted(summary.items()):
        rms = [r[0] for r in rows]
        means = [r[1] / r[2] if r[2] > 0 else 0 for r in rows]
        print(f"{key[0]:<5} {key[1]:<8} {key[2]:<16} {len(rows)} parameters: RMS z {min(rms):.2f}-{max(rms):.2f}, "
              f"mean/se {min(means):+.1f} to {max(means):+.1f}, {sum(r[3] for r in rows)} of {len(rows)} within targets")
    for sensor, runs in sorted(coverage.items()):
        covered = sum(r[0] for r in runs)
        total = sum(r[1] for r in runs)
        shares = [r[0] / r[1] for r in runs if r[1]]
        Us = [r[2] for r in runs]
        print(f"coverage {sensor:<8}: {covered}/{total} hold-out readings within vector_U95 ({100 * covered / total:.1f} %); "
              f"per run {100 * min(shares):.1f}-{100 * max(shares):.1f} %, median "
              f"{100 * sorted(shares)[len(shares) // 2]:.1f} %; U95 {min(Us):.4f}-{max(Us):.4f} µT")
    return 0


if __name__ == "__main__":
    sys.exit(main())
