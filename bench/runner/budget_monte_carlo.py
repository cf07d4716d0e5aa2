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
import tomllib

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


def inv3(a):
    det = (a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
           + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]))
    return [[(a[(c + 1) % 3][(r + 1) % 3] * a[(c + 2) % 3][(r + 2) % 3]
              - a[(c + 1) % 3][(r + 2) % 3] * a[(c + 2) % 3][(r + 1) % 3]) / det for c in range(3)] for r in range(3)]


def cage_seen_bc(cage, sensor_truth, chip_bc):
    """The vector fit's bc that the drawn cage alone implies (no noise, drift, supply offsets, nonlinearity):
    the commanded field is M·B_true + c with M = C_cfg·(C_true·G)^-1, c = A_cfg - M·A_true, so bc = M·bc_chip + c.
    None when the truth lacks the keys."""
    try:
        C = sensor_truth["coil_matrix_at_sensor_uT_per_A"]
        G = cage["supply_gain"]
        M = mat(cage["configured_coil_matrix_uT_per_A"], inv3([[C[r][c] * G[c] for c in range(3)] for r in range(3)]))
        MA = matvec(M, cage["ambient_base_uT"])
        Mb = matvec(M, chip_bc)
        return [Mb[k] + cage["configured_ambient_uT"][k] - MA[k] for k in range(3)]
    except (KeyError, TypeError):
        return None


def stated_matrix_sigma(u, C):
    """The stated 1-sigma per coil-matrix element (uT/A) of a cage [uncertainty] table, or None."""
    if "matrix_sigma_uT_per_A" in u:
        return u["matrix_sigma_uT_per_A"]
    r = u.get("matrix_relative_sigma")
    if r is None or C is None:
        return None
    r = r if isinstance(r, list) else [r] * 3
    return [[r[c] * norm([C[k][c] for k in range(3)]) for c in range(3)] for _ in range(3)]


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
    ambient = []  # per run: the drawn ambient error over its stated σ, per axis (the cage draw both sensors share)
    bc_error = {}  # (model, sensor) -> per run: bc - chip truth bc (µT, 3), to compare the sensors run by run
    bc_beyond_cage = {}  # sensor -> per run: vector bc - the bc the drawn cage alone implies (µT, 3)
    matrix_draw = []  # per run: (C_true - C_configured) / stated sigma, row-major (the draw itself)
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
        db = sqlite3.connect(f"{out}/run.sqlite")
        row = db.execute("select json from sim_truth where key = 'cage'").fetchone()
        text = db.execute("select value from run_meta where key = 'cage_text'").fetchone()
        sensor_truths = dict(db.execute("select key, json from sim_truth where key like 'sensor.%'").fetchall())
        db.close()
        cage = json.loads(row[0]) if row else {}
        stated = tomllib.loads(text[0]).get("uncertainty", {}) if text else {}
        sigma = stated.get("ambient_sigma_uT")
        if "ambient_error_uT" in cage and sigma:
            sigma = sigma if isinstance(sigma, list) else [sigma] * 3
            ambient.append([e / s for e, s in zip(cage["ambient_error_uT"], sigma)])
        s_C = stated_matrix_sigma(stated, cage.get("configured_coil_matrix_uT_per_A"))
        if s_C and "coil_matrix_uT_per_A" in cage:
            Ct, Cc = cage["coil_matrix_uT_per_A"], cage["configured_coil_matrix_uT_per_A"]
            matrix_draw.append([(Ct[r][c] - Cc[r][c]) / s_C[r][c] for r in range(3) for c in range(3)])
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
                bc_error.setdefault(("vector", sensor), []).append([bc[r] - truths["chip"]["bc"][r] for r in range(3)])
                seen = cage_seen_bc(cage, json.loads(sensor_truths.get(f"sensor.{sensor}", "{}")), truths["chip"]["bc"])
                if seen:
                    bc_beyond_cage.setdefault(sensor, []).append([bc[r] - seen[r] for r in range(3)])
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
                    if name == "chip":
                        bc_error.setdefault(("known_magnitude", sensor), []).append([bs[r] - bt[r] for r in range(3)])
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
    # Both sensors see one cage draw per run: the ambient's draw moves every bc alike. Its mean over the runs,
    # and the difference of the two sensors' bc errors run by run (the shared cage cancels), tell a sampling
    # fluctuation of the cage draw from a bias of one sensor.
    if ambient:
        n = len(ambient)
        mean = [sum(r[k] for r in ambient) / n for k in range(3)]
        print(f"cage draw: ambient error / stated sigma, mean over {n} runs (x, y, z): "
              + ", ".join(f"{m:+.2f}" for m in mean) + f" (standard error {1 / math.sqrt(n):.2f})")
    if matrix_draw:
        n = len(matrix_draw)
        rms = [math.sqrt(sum(r[k] ** 2 for r in matrix_draw) / n) for k in range(9)]
        print(f"cage draw: RMS over {n} runs of (C_true - C_configured) / stated sigma, row-major: "
              + " ".join(f"{x:.2f}" for x in rms) + f" (1 expected, standard error {1 / math.sqrt(2 * n):.2f})")
    sensors = sorted({k[1] for k in bc_error})
    for model in ("vector", "known_magnitude"):
        if len(sensors) == 2 and all((model, s) in bc_error for s in sensors):
            a, b = bc_error[(model, sensors[0])], bc_error[(model, sensors[1])]
            n = min(len(a), len(b))
            parts = []
            for k in range(3):
                d = [1e3 * (a[i][k] - b[i][k]) for i in range(n)]
                m = sum(d) / n
                se = math.sqrt(sum((x - m) ** 2 for x in d) / (n - 1) / n) if n > 1 else 0.0
                parts.append(f"{AXES[k]} {m:+.1f} ± {se:.1f}")
            print(f"bc error {sensors[0]} - {sensors[1]}, {model}, mean ± standard error over {n} runs (nT): "
                  + ", ".join(parts))
    for sensor, runs in sorted(bc_beyond_cage.items()):
        n = len(runs)
        parts = []
        for k in range(3):
            d = [1e3 * r[k] for r in runs]
            m = sum(d) / n
            sd = math.sqrt(sum((x - m) ** 2 for x in d) / (n - 1)) if n > 1 else 0.0
            parts.append(f"{AXES[k]} {m:+.1f} ± {sd / math.sqrt(n):.1f} (sd {sd:.1f})")
        print(f"vector bc {sensor} beyond the drawn cage's own effect, mean ± standard error over {n} runs (nT): "
              + ", ".join(parts))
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
