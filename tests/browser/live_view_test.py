#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The live view of `harness run --live` in headless Chromium (docs/live-view.md): the page loads without console
errors and updates as set points commit; without the run's token, or under another name that resolves to
127.0.0.1 (DNS rebinding, through Chromium's host resolver rules), it is refused, and that foreign page cannot
pause the run; Pause holds the simulated coils at zero until Resume; Abort ends the run interrupted (exit 130)
with the coils at zero, and the run then resumes to completion. A read-only view has no buttons. Exit 77
(skipped) only when chromium or chromedriver is not installed.

  live_view_test.py --harness build/bin/harness --source . [--case control|read-only]"""
import argparse
import json
import os
import re
import signal
import sqlite3
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import webdriver  # noqa: E402

# Paced by the wall clock (--realtime): about 1 s per set point with the ramps and the bus (2 s on a loaded
# machine), 20 set points, so the test can act mid-run and the resumed rest is short. One sensor: the simulated MMC5983MA misses its data-ready
# deadline in real time on a loaded machine (a hardware failure, exit 4; seen without the live view too).
SCENARIO = """
[campaign]
name = "live-browser"
cage = "{cage}"
sample_rate_Hz = 20
holdout = 0.25
[campaign.defaults]
settle_s = 0.15
dwell_s = 0.15
[campaign.sensors.rm3100]
[[step]]
kind = "sphere_sweep"
directions = 20
magnitude_uT = 20
"""


class Harness:
    """harness run in the background; its stdout collected by a thread, the live view's URL taken from it."""

    def __init__(self, argv):
        self.proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.out, self.err = [], []
        self.url_found = threading.Event()
        self.url = None
        threading.Thread(target=self._pump, args=(self.proc.stdout, self.out, True), daemon=True).start()
        threading.Thread(target=self._pump, args=(self.proc.stderr, self.err, False), daemon=True).start()

    def _pump(self, stream, sink, look):
        for line in stream:
            sink.append(line)
            m = look and re.search(r"live view at (http://\S+)", line)
            if m:
                self.url = m.group(1)
                self.url_found.set()

    def wait_url(self, timeout=30):
        if not self.url_found.wait(timeout):
            raise AssertionError(f"no live view URL; stdout {''.join(self.out)!r} stderr {''.join(self.err)!r}")
        return self.url

    def finish(self, timeout=60):
        code = self.proc.wait(timeout)
        time.sleep(0.1)
        return code, "".join(self.out), "".join(self.err)


def run_status(run_dir):
    with sqlite3.connect(f"file:{run_dir}/run.sqlite?mode=ro", uri=True) as db:
        return db.execute("SELECT value FROM run_meta WHERE key = 'status'").fetchone()[0]


def body(b, key):
    return b.script(f"return document.body.dataset.{key};")


def check_console(b, where):
    errors = [e for e in b.console() if e.get("level") == "SEVERE"]
    assert not errors, f"console errors {where}: {errors}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--harness", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--case", choices=["control", "read-only", "all"], default="all")
    args = ap.parse_args()
    found = webdriver.find_browser()
    if not found:
        print("live_view_test: chromium or chromedriver not installed: skipped")
        return webdriver.SKIP
    chromium, driver = found
    with tempfile.TemporaryDirectory(prefix="hh-live-browser-") as tmp:
        scenario = os.path.join(tmp, "live.toml")
        with open(scenario, "w") as f:
            f.write(SCENARIO.format(cage=os.path.join(os.path.abspath(args.source), "cage/examples/sim.toml")))
        run_dir = os.path.join(tmp, "run")
        # A name of an attacker's page that (after a DNS rebinding) resolves to this machine.
        b = webdriver.Browser(chromium, driver, tmp, ["--host-resolver-rules=MAP evil.example 127.0.0.1"])
        try:
            if args.case in ("control", "all"):
                live_run(b, args.harness, scenario, run_dir)
            if args.case in ("read-only", "all"):
                read_only_view(b, args.harness, scenario, os.path.join(tmp, "ro"))
        finally:
            b.quit()
    print(f"live_view_test: {args.case}: passed")
    return 0


def live_run(b, harness, scenario, run_dir):
    t0 = time.monotonic()
    h = Harness([harness, "run", scenario, "--sim", "--realtime", "--quiet", "--out", run_dir,
                 "--live", "127.0.0.1:0"])
    url = h.wait_url()
    b.get(url)
    # The page fills as set points commit.
    first = int(b.wait_for("the first set points", lambda: int(body(b, "done") or 0) >= 1 and body(b, "done")))
    later = int(b.wait_for("more set points", lambda: int(body(b, "done")) >= first + 1 and body(b, "done")))
    assert later > first
    assert b.script("return document.getElementById('scenario').textContent;") == "live-browser"
    assert re.match(r"\d+ / 20 set points", b.script("return document.getElementById('progress-text').textContent;"))
    assert b.script("return document.getElementById('eta').textContent;") != "–"
    assert b.script("return document.querySelectorAll('#supplies tbody tr').length;") == 3
    modes = b.script("return [...document.querySelectorAll('#supplies tbody tr')].map(r => r.cells[4].textContent);")
    assert all(m in ("CV", "CC") for m in modes), modes
    assert b.find("#plot-rm3100") is not None
    painted = "const c = document.getElementById(arguments[0]); const d = c.getContext('2d')" \
              ".getImageData(0, 0, c.width, c.height).data; let n = 0; for (let i = 3; i < d.length; i += 4) " \
              "if (d[i]) n++; return n;"
    b.wait_for("the sphere drawn", lambda: b.script(painted, "sphere") > 200)
    b.wait_for("the plot drawn", lambda: b.script(painted, "plot-rm3100") > 200)
    check_console(b, "while running")

    # Only with the run's token, only under this server's name.
    token = re.search(r"[?&]token=([0-9a-f]{32})\b", url).group(1)
    port = re.search(r"//127\.0\.0\.1:(\d+)/", url).group(1)
    b.get(f"http://127.0.0.1:{port}/")
    assert "carries this run's token" in b.script("return document.body.textContent;")
    b.get(f"http://evil.example:{port}/?token={token}")
    assert "is not this server" in b.script("return document.body.textContent;")
    # The foreign page posts to the run, token and all (a form or a no-cors fetch can send that much): refused.
    b.s("POST", "/execute/async", {"script": "const done = arguments[2]; fetch(`http://127.0.0.1:${arguments[0]}/"
                                            "api/pause?token=${arguments[1]}`, {method: 'POST', mode: 'no-cors'})"
                                            ".then(() => done(1), () => done(0));", "args": [port, token]})
    time.sleep(0.5)
    with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/state?token={token}", timeout=10) as r:
        state = json.load(r)
    assert state["progress"]["state"] == "running", state["progress"]
    assert "control" not in state, state.get("control")
    # The console shows the three refusals, the foreign page's POST among them: it reached the server, which said
    # no. (The log is read once: later checks see only what comes after.)
    refused = [e["message"] for e in b.console() if e.get("level") == "SEVERE"]
    assert len(refused) == 3 and all("403" in m for m in refused), refused
    assert any("/api/pause?token=" in m for m in refused), refused
    b.get(url)
    b.wait_for("the page again", lambda: int(body(b, "done") or 0) >= later)

    # Pause: the set point finishes, then the coils are held at zero.
    b.click("#pause")
    b.wait_for("paused", lambda: body(b, "status") == "paused")
    held = int(body(b, "done"))
    assert b.script("return document.getElementById('coils').dataset.outputOn;") == "false"
    coils = b.script("return document.getElementById('coils').textContent;")
    assert "0.0000, 0.0000, 0.0000 A" in coils, coils
    time.sleep(1.0)
    assert int(body(b, "done")) == held, "a set point committed while paused"
    b.click("#resume")
    b.wait_for("running again", lambda: int(body(b, "done")) > held)

    # Abort: the safe stop of Ctrl-C.
    b.click("#abort")
    code, out, err = h.finish()
    assert code == 130, (code, out, err)
    assert "interrupted by signal 2" in err, err
    b.wait_for("the final status on the page", lambda: body(b, "status") == "interrupted")
    assert b.script("return document.getElementById('coils').dataset.outputOn;") == "false"
    assert "0.0000, 0.0000, 0.0000 A" in b.script("return document.getElementById('coils').textContent;")
    assert run_status(run_dir) == "interrupted"
    check_console(b, "after Abort")
    print(f"live_view_test: aborted after {body(b, 'done')} set points, {time.monotonic() - t0:.1f} s")

    # Resumable: it completes.
    r = subprocess.run([harness, "run", "--resume", run_dir, "--quiet"], capture_output=True, text=True, timeout=120)
    assert r.returncode in (0, 5), (r.returncode, r.stdout, r.stderr)
    assert run_status(run_dir) == "complete"


def read_only_view(b, harness, scenario, run_dir):
    h = Harness([harness, "run", scenario, "--sim", "--realtime", "--quiet", "--out", run_dir, "--live",
                 "127.0.0.1:0", "--live-read-only"])
    url = h.wait_url()
    b.get(url)
    b.wait_for("the page", lambda: b.find("#progress") is not None)
    for button in ("#pause", "#resume", "#abort"):
        assert b.find(button) is None, button
    b.wait_for("a set point", lambda: int(body(b, "done") or 0) >= 1)
    # The buttons' endpoints are refused too, from the page's own origin and with the token.
    token = re.search(r"[?&]token=([0-9a-f]{32})\b", url).group(1)
    said = b.s("POST", "/execute/async", {"script": "const done = arguments[1]; fetch('api/abort', {method: 'POST', "
                                                   "headers: {'X-Harness-Live': 'control', 'X-Harness-Token': "
                                                   "arguments[0]}}).then(r => r.text().then(t => done([r.status, t])));",
                                          "args": [token]})
    assert said[0] == 403 and "read-only" in said[1], said
    h.proc.send_signal(signal.SIGINT)  # the second screen cannot stop it; Ctrl-C can
    code, out, err = h.finish()
    assert code == 130, (code, out, err)
    b.wait_for("the final status", lambda: body(b, "status") == "interrupted")
    errors = [e for e in b.console() if e.get("level") == "SEVERE" and "api/abort" not in e.get("message", "")]
    assert not errors, f"console errors read-only: {errors}"


if __name__ == "__main__":
    sys.exit(main())
