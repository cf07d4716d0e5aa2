#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""`harness plan` against the campaigns it predicts: the predicted σ of every parameter of the vector model (Kc 9,
bc 3) and of the known-magnitude model in its symmetric gauge (S 6, bc 3), against

- the σ each campaign then reports (results.json sigma_total_*, median over the runs), and
- the RMS over the runs of the estimate's error against the simulator's truth,

over N seeded simulated runs of one scenario (one process at a time, niced). Two cases:

- default: the realistic profile (a cage drawn within the cage file's stated uncertainty, a chip population),
  truth = the chip itself (what a perfect cage would give): the stated cage dominates the σ;
- --noise-only: bench/runner/plan_noise.toml (a perfect cage, the ideal profile's fixed chips) and the cage
  file without its [uncertainty] table, truth = the sensor as the commanded fields see it: the chips' noise
  alone, where the plan's Cramér–Rao bound is the whole σ.

Target (issue 26): the predicted σ within 20 % of both, for every parameter. With N runs the RMS error itself
has a relative standard error of about 1/sqrt(2N) (10 % for 50), printed beside it.

Usage: bench/runner/plan_monte_carlo.py BUILD_DIR [RUNS] [--noise-only] [--keep DIR] [--first-seed N]
       [--scenario FILE]
"""
import argparse
import json
import math
import os
import re
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from budget_monte_carlo import SYM, inv_sqrt_sym, mat, matvec, scored, transpose  # noqa: E402

ROOT = os.path.join(HERE, "..", "..")
SCENARIO = os.path.join(ROOT, "scenarios", "validation.toml")
CAGE = os.path.join(ROOT, "cage", "examples", "sim.toml")
NOISE_SIM = os.path.join(HERE, "plan_noise.toml")
AXES = "xyz"


def parameters(cal, model):
    """{name: (estimate, reported σ)} of one results.json calibration, or of a plan's prediction (estimate None)."""
    out = {}
    if model == "vector":
        K = scored(cal, "vector")[0] if "Kc" in cal else None
        sK = cal.get("sigma_total_Kc", cal.get("predicted_sigma_Kc"))
        sb = cal.get("sigma_total_bc", cal.get("predicted_sigma_bc"))
        for r in range(3):
            for c in range(3):
                out[f"Kc{AXES[r]}{AXES[c]}"] = (K[r][c] if K else None, sK[r][c])
            out[f"bc_{AXES[r]}"] = (cal["bc"][r] if K else None, sb[r])
    else:
        sK = cal.get("sigma_total_Kc_symmetric", cal.get("predicted_sigma_Kc_symmetric"))
        sb = cal.get("sigma_total_bc_symmetric", cal.get("predicted_sigma_bc_symmetric"))
        has = "symmetric_Kc" in cal
        for r, c in SYM:
            out[f"S{AXES[r]}{AXES[c]}"] = (cal["symmetric_Kc"][r][c] if has else None, sK[r][c])
        for r in range(3):
            out[f"bc_{AXES[r]}"] = (cal["symmetric_bc"][r] if has else None, sb[r])
    return out


def truth_parameters(t, model):
    if model == "vector":
        d = {f"Kc{AXES[r]}{AXES[c]}": t["Kc"][r][c] for r in range(3) for c in range(3)}
        d.update({f"bc_{AXES[r]}": t["bc"][r] for r in range(3)})
        return d
    Kt = inv_sqrt_sym(mat(t["K"], transpose(t["K"])))
    bt = [-x for x in matvec(Kt, t["b_uT"])]
    d = {f"S{AXES[r]}{AXES[c]}": Kt[r][c] for r, c in SYM}
    d.update({f"bc_{AXES[r]}": bt[r] for r in range(3)})
    return d


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("runs", type=int, nargs="?", default=50)
    ap.add_argument("--noise-only", action="store_true")
    ap.add_argument("--keep", help="run directories here; existing runs are reused")
    ap.add_argument("--first-seed", type=int, default=1)
    ap.add_argument("--scenario", default=SCENARIO)
    a = ap.parse_args()
    harness = os.path.join(a.build, "bin", "harness")
    tmp = tempfile.TemporaryDirectory()
    base = a.keep or tmp.name
    os.makedirs(base, exist_ok=True)
    extra = []
    if a.noise_only:
        # The cage file without its stated uncertainty: the perfect simulated cage has none.
        text = re.sub(r"\n\[uncertainty\]\n(?:(?!\n\[).)*", "\n", open(CAGE).read(), flags=re.S)
        cage = os.path.join(base, "cage-unstated.toml")
        with open(cage, "w") as f:
            f.write(text)
        extra = ["--cage", cage, "--sim-config", NOISE_SIM]
    plan = json.loads(subprocess.run([harness, "plan", a.scenario, "--json", "--no-leverage"] + extra, check=True,
                                     capture_output=True, text=True).stdout)
    truth_key = "cage" if a.noise_only else "chip"
    reported, errors = {}, {}  # (sensor, model, parameter) -> list over runs
    # The vector model's bc and Kc diagonal as reported without the budget's drift line (measured from the ambient
    # checks' scatter, which the plan cannot state): sqrt(total² - drift²) of the line figures.
    undrifted = {}
    for seed in range(a.first_seed, a.first_seed + a.runs):
        out = f"{base}/run{seed}"
        if not os.path.exists(f"{out}/results.json"):
            subprocess.run(["nice", harness, "run", a.scenario, "--sim", "--seed", str(seed), "--out", out, "--quiet"]
                           + extra, capture_output=True)
        results = json.load(open(f"{out}/results.json"))
        for sensor, o in results["sensors"].items():
            t = o["sim_truth"] if truth_key == "cage" else o["sim_truth"]["chip"]
            for model in ("vector", "known_magnitude"):
                cal = o["calibration"][model]
                if "refused" in cal or cal.get("sigma_total_Kc") is None:
                    continue
                truth = truth_parameters(t, model)
                lines = {l["source"]: l for l in (o.get("budget") or {}).get(model) or []}
                if model == "vector" and "total" in lines:
                    tot, dr = lines["total"], lines.get("drift")
                    for k in range(3):
                        d_off = dr["offset_nT"][k] if dr else 0.0
                        d_sc = dr["scale_ppm"][k] if dr else 0.0
                        undrifted.setdefault((sensor, model, f"bc_{AXES[k]}"), []).append(
                            1e-3 * math.sqrt(max(tot["offset_nT"][k] ** 2 - d_off ** 2, 0.0)))
                        undrifted.setdefault((sensor, model, f"Kc{AXES[k]}{AXES[k]}"), []).append(
                            1e-6 * abs(cal["Kc"][k][k]) * math.sqrt(max(tot["scale_ppm"][k] ** 2 - d_sc ** 2, 0.0)))
                for name, (est, sigma) in parameters(cal, model).items():
                    reported.setdefault((sensor, model, name), []).append(sigma)
                    errors.setdefault((sensor, model, name), []).append(est - truth[name])
        print(f"run {seed} done", file=sys.stderr, flush=True)
    n = a.runs
    print(f"{'sensor':<8} {'model':<16} {'param':<6} {'predicted':>10} {'reported':>10} {'RMS err':>10} "
          f"{'pred/rep':>8} {'no drift':>8} {'pred/RMS':>8}   ({n} runs, seeds {a.first_seed}-{a.first_seed + n - 1}, "
          f"{'noise only' if a.noise_only else 'realistic, stated cage'}; RMS err ±{100 / math.sqrt(2 * n):.0f} %)")
    summary = {}
    for (sensor, model, name), rep in sorted(reported.items()):
        pred = parameters(plan["sensors"][sensor]["calibration"][model], model)[name][1]
        err = errors[(sensor, model, name)]
        rms = math.sqrt(sum(e * e for e in err) / len(err))
        med = statistics.median(rep)
        scale = 1e3 if name.startswith("bc") else 1e6  # nT, ppm
        und = undrifted.get((sensor, model, name))
        und_ratio = pred / statistics.median(und) if und else None
        print(f"{sensor:<8} {model:<16} {name:<6} {pred * scale:>10.2f} {med * scale:>10.2f} {rms * scale:>10.2f} "
              f"{pred / med:>8.3f} {und_ratio if und_ratio else float('nan'):>8.3f} {pred / rms:>8.3f}")
        summary.setdefault((sensor, model), []).append((pred / med, pred / rms, [e / pred for e in err], und_ratio))
    print()
    for (sensor, model), rows in sorted(summary.items()):
        rep = [r[0] for r in rows]
        rms = [r[1] for r in rows]
        pooled = [z for r in rows for z in r[2]]
        pooled_rms = math.sqrt(sum(z * z for z in pooled) / len(pooled))
        within = sum(0.8 <= x <= 1.2 for x in rms)
        und = [r[3] for r in rows if r[3]]
        und_text = f" (without the drift line {min(und):.3f}-{max(und):.3f}, bc and Kc diagonal)" if und else ""
        print(f"{sensor:<8} {model:<16} {len(rows)} parameters: predicted/reported {min(rep):.3f}-{max(rep):.3f}{und_text}; "
              f"predicted/RMS error {min(rms):.2f}-{max(rms):.2f} ({within} of {len(rows)} within 20 %), "
              f"median {statistics.median(rms):.2f}; pooled RMS(error/predicted) {pooled_rms:.3f} "
              f"over {len(pooled)} (±{100 / math.sqrt(2 * len(pooled)):.1f} %)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
