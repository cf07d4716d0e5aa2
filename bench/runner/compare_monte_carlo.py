#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Monte-Carlo check of `harness compare` (docs/compare.md): over N seed pairs, two simulated runs of the same
chip in the same cage (the simulation config's [cage] truth_seed fixes the cage's truth; the chips of the ideal
profile are the same in every seed; the noise follows --seed) and a third run of the chip after a simulated
vibration test ([rm3100.shift] scale_ppm = [SHIFT, 0, 0]). Each pair is compared; per sensor the script prints

- the unchanged pairs' pass rate (verdict "unchanged" at --fail-p) with its binomial standard error, the mean
  and standard deviation of their chi2 (12 dof if the sigma of each difference is honest), and the RMS z;
- the shifted pairs' detection rate for the RM3100 (verdict "changed"), how often Kc_xx is the largest change,
  and the mean and standard deviation of its z;
- the same unchanged pairs compared without the common lines counted once (each run's total sigma whole, as if
  the cage files differed), to show what the correlation buys.

One harness process at a time, niced (the machine is shared). Usage:
  bench/runner/compare_monte_carlo.py BUILD_DIR [PAIRS] [--shift-ppm 200] [--fail-p 0.01] [--first-seed 1]
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..", "..")
SCENARIO = os.path.join(HERE, "compare.toml")
PROFILE = os.path.join(ROOT, "scenarios", "sim", "ideal.toml")


def configs(tmp, shift_ppm):
    text = open(PROFILE, encoding="utf-8").read().replace("[cage]\n", "[cage]\ntruth_seed = 7\n", 1)
    same = os.path.join(tmp, "same.toml")
    shifted = os.path.join(tmp, "shifted.toml")
    open(same, "w", encoding="utf-8").write(text)
    open(shifted, "w", encoding="utf-8").write(
        text.replace("[mmc5983]\n", f"[rm3100.shift]\nscale_ppm = [{shift_ppm}, 0, 0]\n\n[mmc5983]\n", 1))
    return same, shifted


def run(harness, config, seed, out):
    subprocess.run(["nice", harness, "run", SCENARIO, "--sim", "--sim-config", config, "--seed", str(seed),
                    "--out", out, "--quiet"], check=True, stdout=subprocess.DEVNULL)


def compare(harness, a, b, fail_p):
    p = subprocess.run(["nice", harness, "compare", a, b, "--json", "--fail-p", str(fail_p)], capture_output=True,
                       text=True)
    if p.returncode not in (0, 5):
        sys.exit(f"harness compare {a} {b}: exit {p.returncode}: {p.stderr}")
    return json.loads(p.stdout)


def z_without_common(j_a, j_b, sensor, name="Kc_xx"):
    """z of one parameter with each run's total sigma counted whole (no common lines)."""
    ra = json.load(open(os.path.join(j_a, "results.json")))["sensors"][sensor]["calibration"]["vector"]
    rb = json.load(open(os.path.join(j_b, "results.json")))["sensors"][sensor]["calibration"]["vector"]
    r, c = "xyz".index(name[3]), "xyz".index(name[4])
    return (rb["Kc"][r][c] - ra["Kc"][r][c]) / math.hypot(ra["sigma_total_Kc"][r][c], rb["sigma_total_Kc"][r][c])


def chi2_without_common(j_a, j_b, sensor):
    """The unchanged pair's chi2 with each run's total sigma counted whole (no common lines)."""
    ra = json.load(open(os.path.join(j_a, "results.json")))["sensors"][sensor]["calibration"]["vector"]
    rb = json.load(open(os.path.join(j_b, "results.json")))["sensors"][sensor]["calibration"]["vector"]
    chi2 = 0.0
    for r in range(3):
        for c in range(3):
            s2 = ra["sigma_total_Kc"][r][c] ** 2 + rb["sigma_total_Kc"][r][c] ** 2
            chi2 += (rb["Kc"][r][c] - ra["Kc"][r][c]) ** 2 / s2
    for k in range(3):
        chi2 += (rb["bc"][k] - ra["bc"][k]) ** 2 / (ra["sigma_total_bc"][k] ** 2 + rb["sigma_total_bc"][k] ** 2)
    return chi2


def mean_sd(xs):
    m = sum(xs) / len(xs)
    return m, math.sqrt(sum((x - m) ** 2 for x in xs) / max(1, len(xs) - 1))


def rate(k, n):
    p = k / n
    return f"{k}/{n} = {100 * p:.1f} % ± {100 * math.sqrt(max(p * (1 - p), 1 / n) / n):.1f} %"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("pairs", nargs="?", type=int, default=50)
    ap.add_argument("--shift-ppm", type=float, default=200)
    ap.add_argument("--fail-p", type=float, default=0.01)
    ap.add_argument("--first-seed", type=int, default=1)
    a = ap.parse_args()
    harness = os.path.join(a.build, "bin", "harness")
    unchanged = {"rm3100": [], "mmc5983": []}
    shifted = []
    shifted_whole = []
    whole = {"rm3100": [], "mmc5983": []}
    with tempfile.TemporaryDirectory() as tmp:
        same, shift = configs(tmp, a.shift_ppm)
        for i in range(a.pairs):
            seed = a.first_seed + 3 * i
            d = [os.path.join(tmp, f"{i}-{k}") for k in "abc"]
            run(harness, same, seed, d[0])
            run(harness, same, seed + 1, d[1])
            run(harness, shift, seed + 2, d[2])
            u = compare(harness, d[0], d[1], a.fail_p)
            for name in unchanged:
                unchanged[name].append(u["sensors"][name])
                whole[name].append(chi2_without_common(d[0], d[1], name))
            shifted.append(compare(harness, d[0], d[2], a.fail_p)["sensors"]["rm3100"])
            shifted_whole.append(z_without_common(d[0], d[2], "rm3100"))
            for k in d:
                subprocess.run(["rm", "-rf", k], check=True)
    n = a.pairs
    print(f"harness compare over {n} seed pairs, {SCENARIO.split('/')[-1]}, ideal chips, one cage (truth_seed 7), "
          f"--fail-p {a.fail_p}")
    for name, s in unchanged.items():
        passed = sum(1 for x in s if x["verdict"] == "unchanged")
        m, sd = mean_sd([x["chi2"] for x in s])
        zk = [p["z"] for x in s for p in x["parameters"] if p["name"].startswith("Kc")]
        zb = [p["z"] for x in s for p in x["parameters"] if p["name"].startswith("bc")]
        wm, wsd = mean_sd(whole[name])
        print(f"  {name} unchanged: passes {rate(passed, n)}; chi2 (dof {s[0]['dof']}) mean {m:.2f} sd {sd:.2f}; "
              f"RMS z Kc {math.sqrt(sum(z * z for z in zk) / len(zk)):.3f}, bc "
              f"{math.sqrt(sum(z * z for z in zb) / len(zb)):.3f}; without the common lines chi2 mean "
              f"{wm:.3f} sd {wsd:.3f}")
    found = sum(1 for x in shifted if x["verdict"] == "changed")
    largest = sum(1 for x in shifted if x["largest"][0] == "Kc_xx")
    z = [next(p["z"] for p in x["parameters"] if p["name"] == "Kc_xx") for x in shifted]
    zm, zsd = mean_sd(z)
    pm, psd = mean_sd([-1e6 * next(p["difference"] / p["a"] for p in x["parameters"] if p["name"] == "Kc_xx")
                       for x in shifted])
    print(f"  rm3100 shifted {a.shift_ppm:g} ppm (x): found {rate(found, n)}; Kc_xx named largest "
          f"{rate(largest, n)}; z(Kc_xx) mean {zm:.2f} sd {zsd:.2f}; measured shift -dKc_xx/Kc_xx "
          f"{pm:.0f} ± {psd:.0f} ppm (sd); without the common lines z(Kc_xx) mean {mean_sd(shifted_whole)[0]:.3f}")


if __name__ == "__main__":
    main()
