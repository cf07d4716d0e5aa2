#!/usr/bin/env python3
"""Whole-process timing of `harness calibrate --model full --json` against the numpy/scipy script
(numpy_scipy_calibrate.py) and the bare Qhull hull (bench_calib's hull of the same file), run side by side
and interleaved, 11 repetitions each; prints medians, ratios and peak memory (/usr/bin/time -v).

Usage: bench/calib/whole_process.py BUILD_DIR [N ...]     (default N: 100000 1000000)
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile

import numpy as np

REPS = 11


def make_csv(path, n):
    rng = np.random.default_rng(n)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    soft = np.array([[1.02, 0.008, -0.008], [0.008, 0.97, 0.008], [-0.008, 0.008, 1.01]])
    raw = (soft @ (50 * d).T).T + [2.5, -1.7, 0.9] + rng.normal(scale=0.05, size=d.shape)
    np.savetxt(path, raw, delimiter=",", header="x,y,z", comments="", fmt="%.6f")


def timed(cmd, env=None):
    """Wall seconds and peak RSS (MB) of one run."""
    out = subprocess.run(["/usr/bin/time", "-f", "%e %M"] + cmd, capture_output=True, text=True, env=env, check=True)
    wall, rss_kb = out.stderr.strip().splitlines()[-1].split()
    return float(wall), int(rss_kb) / 1024, out.stdout


def bare_hull(bench, csv):
    env = dict(os.environ, HARNESS_BENCH_CSV=csv)
    out = subprocess.run([bench, "--benchmark_filter=BM_HullOfFile", "--benchmark_format=json"], capture_output=True,
                         text=True, env=env, check=True).stdout
    return json.loads(out)["benchmarks"][0]["real_time"] / 1e3  # ms -> s


def main():
    build = sys.argv[1]
    sizes = [int(float(a)) for a in sys.argv[2:]] or [100000, 1000000]
    harness, bench = f"{build}/bin/harness", f"{build}/bin/bench_calib"
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "numpy_scipy_calibrate.py")
    print(f"{'N':>8} {'harness s':>10} {'numpy s':>9} {'hull s':>8} {'harness/hull':>12} {'numpy/harness':>13} "
          f"{'harness MB':>10} {'numpy MB':>9}")
    with tempfile.TemporaryDirectory() as tmp:
        for n in sizes:
            csv = f"{tmp}/samples_{n}.csv"
            make_csv(csv, n)
            h, p, q, hm, pm = [], [], [], [], []
            for _ in range(REPS):
                t, m, _ = timed([harness, "calibrate", csv, "--model", "full", "--json"])
                h.append(t)
                hm.append(m)
                t, m, _ = timed(["/usr/bin/python3", script, csv])
                p.append(t)
                pm.append(m)
                q.append(bare_hull(bench, csv))
            mh, mp, mq = statistics.median(h), statistics.median(p), statistics.median(q)
            print(f"{n:>8} {mh:>10.3f} {mp:>9.3f} {mq:>8.3f} {mh / mq:>12.2f} {mp / mh:>13.2f} {max(hm):>10.0f} "
                  f"{max(pm):>9.0f}", flush=True)


if __name__ == "__main__":
    main()
