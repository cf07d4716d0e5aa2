#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Monte-Carlo check of the MMC5983MA temperature coefficients the analysis reports (results.json
sensors.mmc5983.diagnostics.temperature): N seeded simulated runs; per coefficient (scale α, offset β) and
axis, the fraction of runs whose estimate is within 2σ of the simulation's truth, the RMS of
z = (estimate − truth)/σ, and the spread of the board temperature.

Usage: bench/runner/tempco_monte_carlo.py BUILD_DIR [RUNS] [--scenario FILE] [--sim-profile NAME]
       [--sim-config FILE] [--first-seed N] [--keep DIR] [--reanalyse]
(default scenario: bench/runner/tempco.toml, profile realistic). --keep DIR keeps the runs (DIR/runSEED);
--reanalyse with --keep re-analyses kept runs (`harness report`) instead of running them again.
"""
import argparse
import json
import math
import os
import subprocess
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("runs", type=int, nargs="?", default=30)
    ap.add_argument("--scenario", default=os.path.join(HERE, "tempco.toml"))
    ap.add_argument("--sim-profile", default="realistic")
    ap.add_argument("--sim-config", help="a simulation file instead of the profile")
    ap.add_argument("--first-seed", type=int, default=1)
    ap.add_argument("--keep", help="keep the runs in this directory")
    ap.add_argument("--reanalyse", action="store_true", help="re-analyse the kept runs instead of running them")
    a = ap.parse_args()
    if a.reanalyse and not a.keep:
        ap.error("--reanalyse needs --keep DIR")
    z = {"scale": [], "offset": []}
    within = {"scale": [], "offset": []}
    all_within = {"scale": [], "offset": []}
    spreads, skipped = [], []
    with tempfile.TemporaryDirectory() as tmp:
        where = a.keep or tmp
        os.makedirs(where, exist_ok=True)
        for seed in range(a.first_seed, a.first_seed + a.runs):
            out = f"{where}/run{seed}"
            if a.reanalyse:
                subprocess.run([f"{a.build}/bin/harness", "report", out], capture_output=True)
            else:
                sim = ["--sim-config", a.sim_config] if a.sim_config else ["--sim-profile", a.sim_profile]
                subprocess.run([f"{a.build}/bin/harness", "run", a.scenario, "--sim", *sim, "--seed", str(seed), "--out",
                                out, "--quiet"], capture_output=True)
            t = json.load(open(f"{out}/results.json"))["sensors"]["mmc5983"]["diagnostics"]["temperature"]
            spreads.append(t["spread_C"])
            if not t["estimated"]:
                skipped.append((seed, t["reason"]))
                continue
            truth = t["sim_truth"]
            for name, est, sig, tru in (("scale", t["scale_per_C"], t["scale_sigma_per_C"], truth["scale_per_C"]),
                                        ("offset", t["offset_uT_per_C"], t["offset_sigma_uT_per_C"],
                                         truth["offset_uT_per_C"])):
                if est is None or tru is None:
                    continue
                zs = [(e - u) / s for e, s, u in zip(est, sig, tru)]
                z[name] += zs
                within[name] += [abs(v) <= 2 for v in zs]
                all_within[name].append(all(abs(v) <= 2 for v in zs))
    n = len(spreads)
    mean = sum(spreads) / n
    sd = math.sqrt(sum((s - mean) ** 2 for s in spreads) / max(n - 1, 1))
    print(f"{n} runs (seeds {a.first_seed}..{a.first_seed + n - 1}), {a.sim_config or a.sim_profile}, "
          f"{os.path.basename(a.scenario)}")
    print(f"board temperature spread: mean {mean:.2f} °C, sd {sd:.2f} °C, min {min(spreads):.2f}, max {max(spreads):.2f}")
    for seed, reason in skipped:
        print(f"  seed {seed}: not estimated: {reason}")
    for name in ("scale", "offset"):
        if not z[name]:
            print(f"{name}: no estimates")
            continue
        rms = math.sqrt(sum(v * v for v in z[name]) / len(z[name]))
        frac = sum(within[name]) / len(within[name])
        runs = sum(all_within[name]) / len(all_within[name])
        # Binomial standard error of the fraction.
        se = math.sqrt(frac * (1 - frac) / len(within[name]))
        print(f"{name}: {len(within[name])} (run, axis) estimates: within 2σ of the truth {100 * frac:.1f} % "
              f"(± {100 * se:.1f} %), runs with all three axes within 2σ {100 * runs:.0f} %, RMS z {rms:.2f}")
        # Per axis: the mean z (a bias shows here, with its standard error 1/√runs) and the RMS z.
        for axis in range(3):
            za = z[name][axis::3]
            m = sum(za) / len(za)
            print(f"  axis {'xyz'[axis]}: mean z {m:+.2f} (± {1 / math.sqrt(len(za)):.2f}), "
                  f"RMS z {math.sqrt(sum(v * v for v in za) / len(za)):.2f}")


if __name__ == "__main__":
    main()
