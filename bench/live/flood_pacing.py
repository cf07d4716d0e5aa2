#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Whether a flood of the live view's port costs the campaign its pacing (docs/fault-matrix.md, docs/live-view.md).

Runs bench/runner/realtime20.toml (20 set points, 40 s of settle + dwell asked for) in --sim --realtime with
--live 127.0.0.1:0, N times plainly and N times under a flood, interleaved: 200 idle connections that reconnect as
soon as the server drops them, 10 clients sending the page request a byte every 100 ms, and 10 that send it
whole and never read. Per run it takes the campaign time harness run reports (first command to the last dwell's
end) over the 40 s asked for; during a flood it also loads /api/state (with the token) every 2 s and keeps the
slowest answer. Prints each run, then the medians, their spread (min-max) and the ratio flood / plain.

  bench/live/flood_pacing.py [--harness build/bin/harness] [--runs 3]"""
import argparse
import os
import re
import select
import socket
import statistics
import subprocess
import tempfile
import threading
import time
import urllib.request

HERE = os.path.dirname(os.path.abspath(__file__))
SCENARIO = os.path.join(HERE, "..", "runner", "realtime20.toml")


class Flood:
    def __init__(self, port, token, idle=200, slow=10, stalled=10):
        self.port = port
        self.request = f"GET /?token={token} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n".encode()
        self.kinds = ["idle"] * idle + ["slow"] * slow + ["stalled"] * stalled
        self.socks = [None] * len(self.kinds)
        self.sent = [0] * len(self.kinds)
        self.reconnects = 0
        self.stop = False
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def open(self, i):
        s = socket.socket()
        if self.kinds[i] == "stalled":
            s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1024)
        try:
            s.connect(("127.0.0.1", self.port))
        except OSError:
            s.close()
            return None
        s.setblocking(False)
        if self.kinds[i] == "stalled":
            try:
                s.send(self.request)
            except OSError:
                pass
        self.sent[i] = 0
        return s

    def run(self):
        next_drip = time.monotonic()
        while not self.stop:
            for i, s in enumerate(self.socks):
                if s is None:
                    self.socks[i] = self.open(i)
                    self.reconnects += 1
            if time.monotonic() >= next_drip:
                next_drip += 0.1
                for i, s in enumerate(self.socks):
                    if s is not None and self.kinds[i] == "slow" and self.sent[i] < len(self.request):
                        try:
                            self.sent[i] += s.send(self.request[self.sent[i]:self.sent[i] + 1])
                        except OSError:
                            pass
            watched = [s for i, s in enumerate(self.socks) if s is not None and self.kinds[i] != "stalled"]
            readable, _, _ = select.select(watched, [], [], 0.005) if watched else ([], [], [])
            for s in readable:
                try:
                    data = s.recv(4096)
                except BlockingIOError:
                    continue
                except OSError:
                    data = b""
                if not data:  # dropped by the server: open it again
                    i = self.socks.index(s)
                    s.close()
                    self.socks[i] = None

    def close(self):
        self.stop = True
        self.thread.join()
        for s in self.socks:
            if s is not None:
                s.close()


def one_run(harness, out_dir, flood):
    p = subprocess.Popen([harness, "run", SCENARIO, "--sim", "--realtime", "--quiet", "--out", out_dir,
                          "--live", "127.0.0.1:0"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    first = p.stdout.readline()
    m = re.search(r"live view at http://127\.0\.0\.1:(\d+)/\?token=([0-9a-f]+)", first)
    assert m, first
    port, token = int(m.group(1)), m.group(2)
    f = Flood(port, token) if flood else None
    slowest = 0.0
    probes = 0
    while p.poll() is None and f is not None:
        time.sleep(2.0)
        t0 = time.monotonic()
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/state?token={token}", timeout=10) as r:
                r.read()
            slowest = max(slowest, time.monotonic() - t0)
            probes += 1
        except OSError:
            if p.poll() is None:
                slowest = float("inf")
    out, err = p.communicate()
    reconnects = f.reconnects if f else 0
    if f:
        f.close()
    m = re.search(r"\(([0-9.]+) s of campaign time for ([0-9.]+) s of settle \+ dwell asked for\)", out)
    assert p.returncode == 0 and m, (p.returncode, out, err)
    return float(m.group(1)) / float(m.group(2)), slowest, probes, reconnects


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--harness", default="build/bin/harness")
    ap.add_argument("--runs", type=int, default=3)
    a = ap.parse_args()
    plain, flooded = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(a.runs):
            for flood in (False, True):
                pace, slowest, probes, reconnects = one_run(a.harness, os.path.join(tmp, f"run{i}{flood}"), flood)
                (flooded if flood else plain).append(pace)
                extra = (f"; /api/state slowest {slowest * 1000:.0f} ms over {probes} loads, {reconnects} flood "
                         f"connections") if flood else ""
                print(f"run {i + 1} {'flood' if flood else 'plain'}: pace {pace:.4f}{extra}", flush=True)
    mp, mf = statistics.median(plain), statistics.median(flooded)
    print(f"plain: median pace {mp:.4f} (min {min(plain):.4f}, max {max(plain):.4f})")
    print(f"flood: median pace {mf:.4f} (min {min(flooded):.4f}, max {max(flooded):.4f})")
    print(f"ratio flood / plain of the medians: {mf / mp:.4f}")


if __name__ == "__main__":
    main()
