#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Whole-process timing of `harness calibrate --model full --json` (and with `--robust`) against the bare
`qhull FA` process on the same points (Debian's qhull-bin: it reads the points as text and computes the hull
and its volume, which is the floor for a calibration that reports the coverage), the numpy/scipy script
(numpy_scipy_calibrate.py) and bench_calib's one in-process hull of the same file. Run side by side and
interleaved, 11 repetitions each; prints medians, ratios, peak memory (/usr/bin/time) and the load average
before and after. Run as root, it takes the CPU from other sessions' processes (take_the_cpu), which makes the
figures usable on a loaded machine; the load average is printed all the same.

Usage: bench/calib/whole_process.py BUILD_DIR [--no-numpy] [N ...]     (default N: 100000 1000000)
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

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
    """Wall seconds, peak RSS (MB) and CPU seconds (user + system) of one run. The wall time is perf_counter's
    around the child and the CPU time the child's rusage from wait4, both to the microsecond (/usr/bin/time's 10 ms
    is too coarse for 0.1 s processes); the peak RSS is /usr/bin/time's of the command itself (the forked
    interpreter's own pages would count in the child's rusage)."""
    with open(stdin if stdin else os.devnull) as inp, tempfile.TemporaryFile() as out, \
            tempfile.TemporaryFile() as err:
        start = time.perf_counter()
        child = subprocess.Popen(["/usr/bin/time", "-f", "%M"] + cmd, env=env, stdin=inp, stdout=out, stderr=err)
        _, status, usage = os.wait4(child.pid, 0)
        wall = time.perf_counter() - start
        child.returncode = os.waitstatus_to_exitcode(status)
        if child.returncode != 0:
            raise subprocess.CalledProcessError(child.returncode, cmd)
        out.seek(0)
        err.seek(0)
        text, rss_kb = out.read().decode(), int(err.read().decode().strip().splitlines()[-1])
    timed.cpu = usage.ru_utime + usage.ru_stime
    return wall, rss_kb / 1024, text


def bare_hull(bench, csv):
    env = dict(os.environ, HARNESS_BENCH_CSV=csv)
    out = subprocess.run([bench, "--benchmark_filter=BM_HullOfFile", "--benchmark_format=json"], capture_output=True,
                         text=True, env=env, check=True).stdout
    return json.loads(out)["benchmarks"][0]["real_time"] / 1e3  # ms -> s


def take_the_cpu():
    """As root, run this script and its children in their own scheduler autogroup at the highest priority.

    Linux groups a session's processes (CONFIG_SCHED_AUTOGROUP) and shares the CPU equally between groups, so
    `nice` alone does not lift a benchmark above builds started from other sessions: on this shared 2-core VM at
    a load of 12, `nice -n -20` still gave wall times 2-3x the CPU time. A new session is a new autogroup, and
    /proc/self/autogroup takes the group's nice value (sched(7)). Returns what was done, for the printout."""
    if os.geteuid() != 0:
        return "not root: default priority (figures on a loaded machine are then meaningless)"
    try:
        os.setsid()
    except OSError:
        pass  # already a session leader: its own autogroup already
    with open("/proc/self/autogroup", "w") as f:
        f.write("-20")
    os.nice(-20)
    return "own autogroup, nice -20"


def load():
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def main():
    args = sys.argv[1:]
    build = args.pop(0)
    numpy_too = "--no-numpy" not in args
    sizes = [int(float(a)) for a in args if a != "--no-numpy"] or [100000, 1000000]
    harness, bench = f"{build}/bin/harness", f"{build}/bin/bench_calib"
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "numpy_scipy_calibrate.py")
    print(f"priority: {take_the_cpu()}")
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
            print(f"{n:>8} {mh:>10.4f} {mr:>9.4f} {mqh:>10.4f} {mq:>7.4f} {mp:>8.4f} {mh / mqh:>13.2f} "
                  f"{mr / mh:>14.2f} {mp / mh:>13.2f} {max(hm):>10.0f} {max(pm or [0]):>9.0f}", flush=True)
            print(f"{'':>8} CPU s (user + system): harness {med(hc):.4f}, qhull FA {med(qc):.4f}", flush=True)
    print(f"load average after: {load()}")


if __name__ == "__main__":
    main()
