#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Whole-process timing of `harness calibrate --model full --json` (and with `--robust`) against the bare
`qhull FA` process on the same points (Debian's qhull-bin: it reads the points as text and computes the hull
and its volume, which is the floor for a calibration that reports the coverage), the numpy/scipy script
(numpy_scipy_calibrate.py) and bench_calib's one in-process hull of the same file. Run side by side and
interleaved, 11 repetitions each; prints medians, ratios, peak memory (/usr/bin/time) and the load average
before and after, since the figures mean little on a loaded machine.

Usage: bench/calib/whole_process.py BUILD_DIR [--no-numpy] [N ...]     (default N: 100000 1000000)
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile

import numpy as np

REPS = 11


def make_csv(path, n, qhull_path):
    rng = np.random.default_rng(n)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    soft = np.array([[1.02, 0.008, -0.008], [0.008, 0.97, 0.008], [-0.008, 0.008, 1.01]])
    raw = (soft @ (50 * d).T).T + [2.5, -1.7, 0.9] + rng.normal(scale=0.05, size=d.shape)
    np.savetxt(path, raw, delimiter=",", header="x,y,z", comments="", fmt="%.6f")
    with open(qhull_path, "w") as f:  # qhull's input: dimension, count, then the same points as text
        f.write(f"3\n{n}\n")
        np.savetxt(f, raw, fmt="%.6f")


def timed(cmd, env=None, stdin=None):
    """Wall seconds, peak RSS (MB) and CPU seconds (user + system) of one run."""
    with open(stdin if stdin else os.devnull) as inp:
        out = subprocess.run(["/usr/bin/time", "-f", "%e %M %U %S"] + cmd, capture_output=True, text=True, env=env,
                             check=True, stdin=inp)
    wall, rss_kb, user, system = out.stderr.strip().splitlines()[-1].split()
    timed.cpu = float(user) + float(system)
    return float(wall), int(rss_kb) / 1024, out.stdout


def bare_hull(bench, csv):
    env = dict(os.environ, HARNESS_BENCH_CSV=csv)
    out = subprocess.run([bench, "--benchmark_filter=BM_HullOfFile", "--benchmark_format=json"], capture_output=True,
                         text=True, env=env, check=True).stdout
    return json.loads(out)["benchmarks"][0]["real_time"] / 1e3  # ms -> s


def load():
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def main():
    args = sys.argv[1:]
    build = args.pop(0)
    numpy_too = "--no-numpy" not in args
    sizes = [int(float(a)) for a in args if a != "--no-numpy"] or [100000, 1000000]
    harness, bench = f"{build}/bin/harness", f"{build}/bin/bench_calib"
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "numpy_scipy_calibrate.py")
    print(f"load average before: {load()}")
    print(f"{'N':>8} {'harness s':>10} {'robust s':>9} {'qhull FA s':>10} {'hull s':>7} {'numpy s':>8} "
          f"{'harness/qhull':>13} {'robust/harness':>14} {'numpy/harness':>13} {'harness MB':>10} {'numpy MB':>9}")
    with tempfile.TemporaryDirectory() as tmp:
        for n in sizes:
            csv, pts = f"{tmp}/samples_{n}.csv", f"{tmp}/samples_{n}.qhull"
            make_csv(csv, n, pts)
            h, r, qh, p, q, hm, pm, hc, qc = [], [], [], [], [], [], [], [], []
            for _ in range(REPS):
                t, m, _ = timed([harness, "calibrate", csv, "--model", "full", "--json"])
                h.append(t)
                hm.append(m)
                hc.append(timed.cpu)
                r.append(timed([harness, "calibrate", csv, "--model", "full", "--json", "--robust"])[0])
                qh.append(timed(["qhull", "FA"], stdin=pts)[0])
                qc.append(timed.cpu)
                if numpy_too:
                    t, m, _ = timed(["/usr/bin/python3", script, csv])
                    p.append(t)
                    pm.append(m)
                if os.path.exists(bench):
                    q.append(bare_hull(bench, csv))
            med = lambda v: statistics.median(v) if v else float("nan")
            mh, mr, mqh, mp, mq = med(h), med(r), med(qh), med(p), med(q)
            print(f"{n:>8} {mh:>10.3f} {mr:>9.3f} {mqh:>10.3f} {mq:>7.3f} {mp:>8.3f} {mh / mqh:>13.2f} "
                  f"{mr / mh:>14.2f} {mp / mh:>13.2f} {max(hm):>10.0f} {max(pm or [0]):>9.0f}", flush=True)
            print(f"{'':>8} CPU s (user + system): harness {med(hc):.3f}, qhull FA {med(qc):.3f}", flush=True)
    print(f"load average after: {load()}")


if __name__ == "__main__":
    main()
