#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Monte-Carlo figures of the joint model (issue 23; docs/figures.md, "The joint model against the truth"):
N seeded simulated runs of scenarios/validation-reference.toml (realistic profile), each analysed by this build,
then from every results.json

- per sensor, z = (estimate - truth) / sigma for each intrinsic parameter of the joint model (3 scale errors,
  3 non-orthogonality angles, 3 offsets; results.json calibration.joint.intrinsic against calibration.joint.
  sim_truth.intrinsic): RMS z, mean z in standard errors, and the RMS error itself (ppm, arcsec, nT);
- the cage: z of the coil constants (ppm) and axis angles (arcsec) of cage.joint against cage.sim_truth;
- the hold-out coverage: scores_true.joint.within_U95 (every hold-out reading against the true field the chip
  saw, within the stated accuracy.joint.vector_U95_uT), pooled over the runs and the share of runs at >= 93 %;
- the MMC5983MA temperature coefficients within 2 sigma of the truth (per axis and coefficient);
- the cage check: the share of runs whose cage.consistency is consistent;
- the noise model per sensor axis (calibration.joint.noise): the per-dwell constant, the drift and the 1/f level (nT), median
  and 10-90 % range over the runs, and the dwell means' chi2 against the white part alone.

Usage: bench/runner/joint_monte_carlo.py BUILD_DIR [RUNS] [--first-seed N] [--keep DIR] [--reanalyse]
       [--scenario FILE] [--sim-config FILE] [--cage FILE] [--jobs J] [--json OUT]
The seeds default to 5001 ... (no test uses them). Runs are kept under --keep and reused on a second call;
--reanalyse runs this build's `harness report` on kept runs first.
"""
import argparse
import concurrent.futures
import json
import math
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..", "..")
SCENARIO = os.path.join(ROOT, "scenarios", "validation-reference.toml")
NAMES = ["scale_x", "scale_y", "scale_z", "nonorth_xy", "nonorth_xz", "nonorth_yz", "offset_x", "offset_y",
         "offset_z"]
CAGE_NAMES = ["constant_x", "constant_y", "constant_z", "angle_xy", "angle_xz", "angle_yz"]


def run_one(build, seed, out, args):
    results = os.path.join(out, "results.json")
    if os.path.exists(results) and not args.reanalyse:
        return results
    harness = os.path.join(build, "bin", "harness")
    if os.path.exists(os.path.join(out, "run.sqlite")):
        cmd = [harness, "report", out]
    else:
        cmd = [harness, "run", args.scenario, "--sim", "--seed", str(seed), "--out", out,
               "--quiet"]
        if args.sim_config:
            cmd += ["--sim-config", args.sim_config]
        if args.cage:
            cmd += ["--cage", args.cage]
    # Exit 5 is a run whose verdict is fail: its results count like any other (dropping them would bias the figures).
    done = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    if done.returncode not in (0, 5) or not os.path.exists(results):
        raise subprocess.CalledProcessError(done.returncode, cmd, stderr=done.stderr)
    return results


class Stats:
    def __init__(self, n):
        self.z = [[] for _ in range(n)]
        self.e = [[] for _ in range(n)]

    def add(self, k, err, sigma):
        self.e[k].append(err)
        self.z[k].append(err / sigma)

    def rows(self, names):
        out = []
        for k, name in enumerate(names):
            z = self.z[k]
            if not z:
                continue
            n = len(z)
            rms = math.sqrt(sum(v * v for v in z) / n)
            mean = sum(z) / n
            sd = math.sqrt(sum((v - mean) ** 2 for v in z) / max(1, n - 1))
            se = sd / math.sqrt(n)
            e_rms = math.sqrt(sum(v * v for v in self.e[k]) / n)
            out.append({"name": name, "n": n, "rms_z": rms, "mean_z": mean, "mean_in_se": mean / se if se > 0 else 0,
                        "rms_error": e_rms})
        return out


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("build")
    p.add_argument("runs", type=int, nargs="?", default=100)
    p.add_argument("--first-seed", type=int, default=5001)
    p.add_argument("--keep")
    p.add_argument("--reanalyse", action="store_true")
    p.add_argument("--scenario", default=SCENARIO)
    p.add_argument("--sim-config")
    p.add_argument("--cage")
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--json")
    args = p.parse_args()
    keep = args.keep or tempfile.mkdtemp(prefix="joint-mc-")
    os.makedirs(keep, exist_ok=True)
    seeds = list(range(args.first_seed, args.first_seed + args.runs))
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        futures = {s: pool.submit(run_one, args.build, s, os.path.join(keep, f"seed-{s}"), args) for s in seeds}
        files = {}
        for s, f in futures.items():
            try:
                files[s] = f.result()
            except subprocess.CalledProcessError as e:
                print(f"seed {s}: {e.stderr.decode(errors='replace').strip()}", file=sys.stderr)

    sensors = {}
    cage = Stats(6)
    coverage = {}
    tempco = {"alpha": [0, 0], "beta": [0, 0]}
    consistent = [0, 0]
    refused = 0
    noise = {}
    for s, path in sorted(files.items()):
        r = json.load(open(path))
        c = r["cage"]
        if c.get("consistency"):
            consistent[0] += bool(c["consistency"]["consistent"])
            consistent[1] += 1
        j, t = c.get("joint"), c.get("sim_truth")
        if not j:
            refused += 1
            continue
        for k in range(3):
            cage.add(k, j["coil_constant_error_ppm"][k] - t["coil_constant_error_ppm"][k], j["coil_constant_sigma_ppm"][k])
            cage.add(3 + k, j["orthogonality_error_arcsec"][k] - t["orthogonality_error_arcsec"][k],
                     j["orthogonality_sigma_arcsec"][k])
        for name, sensor in r["sensors"].items():
            cal = sensor["calibration"].get("joint")
            if not cal or "intrinsic" not in cal:
                continue
            st = sensors.setdefault(name, Stats(9))
            est, tru = cal["intrinsic"], cal["sim_truth"]["intrinsic"]
            keys = [("scale_error_ppm", "scale_sigma_ppm"), ("nonorthogonality_arcsec", "nonorthogonality_sigma_arcsec"),
                    ("offset_nT", "offset_sigma_nT")]
            for g, (key, sig) in enumerate(keys):
                for a in range(3):
                    st.add(3 * g + a, est[key][a] - tru[key][a], est[sig][a])
            nz = noise.setdefault(name, {"per_dwell_nT": [[], [], []], "drift_nT": [[], [], []],
                                         "flicker_nT": [[], [], []], "chi2_white_per_dof": [[], [], []]})
            for a, comp in enumerate(cal.get("noise", [])):
                for key in nz:
                    if key in comp:  # flicker_nT: builds before the flicker line have none
                        nz[key][a].append(comp[key])
            sc = sensor["scores_true"].get("joint")
            if sc and sc.get("within_U95") is not None:
                cv = coverage.setdefault(name, {"within": 0.0, "n": 0, "runs_ok": 0, "runs": 0, "min": 1.0})
                cv["within"] += sc["within_U95"] * sc["n"]
                cv["n"] += sc["n"]
                cv["runs"] += 1
                cv["runs_ok"] += sc["within_U95"] >= 0.93
                cv["min"] = min(cv["min"], sc["within_U95"])
            if cal.get("sensitivity_tempco_per_C") and cal["sim_truth"].get("sensitivity_tempco_per_C"):
                for key, truth_key, slot in [("sensitivity_tempco_per_C", "sensitivity_tempco_per_C", "alpha"),
                                             ("offset_tempco_uT_per_C", "offset_tempco_uT_per_C", "beta")]:
                    for a in range(3):
                        v, sg = cal[key]["value"][a], cal[key]["sigma"][a]
                        tempco[slot][0] += abs(v - cal["sim_truth"][truth_key][a]) <= 2 * sg
                        tempco[slot][1] += 1

    out = {"runs": len(files), "joint_refused": refused, "sensors": {}, "cage": cage.rows(CAGE_NAMES),
           "coverage": coverage, "tempco_within_2sigma": tempco, "consistent": consistent, "noise": {}}

    def spread(v):
        v = sorted(v)
        if not v:
            return None
        at = lambda q: v[min(len(v) - 1, int(q * (len(v) - 1) + 0.5))]
        return {"median": at(0.5), "p10": at(0.1), "p90": at(0.9)}

    for name, nz in noise.items():
        out["noise"][name] = {key: [spread(axis) for axis in per] for key, per in nz.items()}
    for name, st in sensors.items():
        out["sensors"][name] = st.rows(NAMES)
    print(f"{len(files)} runs (seeds {seeds[0]}-{seeds[-1]}), joint refused in {refused}; kept in {keep}")
    for name, rows in list(out["sensors"].items()) + [("cage", out["cage"])]:
        print(f"\n{name}: parameter, RMS z, mean z / se, RMS error (ppm | arcsec | nT)")
        for row in rows:
            print(f"  {row['name']:<11} {row['rms_z']:6.3f} {row['mean_in_se']:+6.2f} {row['rms_error']:10.2f}")
    for name, cv in coverage.items():
        print(f"\n{name}: hold-out readings within U95 {100 * cv['within'] / cv['n']:.1f} % of {cv['n']}; runs >= 93 %:"
              f" {cv['runs_ok']} of {cv['runs']}; worst run {100 * cv['min']:.1f} %")
    for slot, (ok, n) in tempco.items():
        if n:
            print(f"tempco {slot}: within 2 sigma in {ok} of {n} ({100 * ok / n:.1f} %)")
    print(f"cage consistent in {consistent[0]} of {consistent[1]} runs")
    for name, nz in out["noise"].items():
        print(f"\n{name} noise model per axis: median [10 %, 90 %] over the runs")
        for key, axes in nz.items():
            text = "  ".join(f"{a['median']:.2f} [{a['p10']:.2f}, {a['p90']:.2f}]" for a in axes if a)
            print(f"  {key:<19} {text}")
    if args.json:
        json.dump(out, open(args.json, "w"), indent=1)


if __name__ == "__main__":
    main()
