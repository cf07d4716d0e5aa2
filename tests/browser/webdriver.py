# SPDX-License-Identifier: MIT
"""A minimal W3C WebDriver client for headless Chromium through chromedriver, on python3's standard library
only (urllib + json): start chromedriver, open a session, navigate, run scripts, click, read the console."""
import json
import os
import shutil
import socket
import subprocess
import time
import urllib.error
import urllib.request

SKIP = 77  # ctest SKIP_RETURN_CODE


def find_browser():
    """(chromium, chromedriver) paths, or None when either is not installed."""
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver = shutil.which("chromedriver")
    if not chromium or not driver:
        return None
    return chromium, driver


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class WebDriverError(RuntimeError):
    pass


class Browser:
    def __init__(self, chromium, driver, log_dir, extra_args=()):
        self.port = free_port()
        self.log = open(os.path.join(log_dir, "chromedriver.log"), "wb")
        self.proc = subprocess.Popen([driver, f"--port={self.port}"], stdout=self.log, stderr=subprocess.STDOUT)
        self.base = f"http://127.0.0.1:{self.port}"
        deadline = time.monotonic() + 20
        while True:
            try:
                if self._call("GET", "/status")["value"].get("ready"):
                    break
            except (OSError, WebDriverError):
                pass
            if time.monotonic() > deadline:
                self.quit()
                raise WebDriverError("chromedriver did not become ready")
            time.sleep(0.1)
        # Chromium is started here and chromedriver attaches to its DevTools port at 127.0.0.1: chromedriver's own
        # launch connects to "localhost", which a machine without a localhost line in /etc/hosts (a debootstrapped
        # root) cannot resolve ("unable to connect to renderer").
        self.devtools_port = free_port()
        self.browser_log = open(os.path.join(log_dir, "chromium.log"), "wb")
        self.browser = subprocess.Popen(
            [chromium, "--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1400,1000",
             "--remote-debugging-address=127.0.0.1", f"--remote-debugging-port={self.devtools_port}",
             "--user-data-dir=" + os.path.join(log_dir, "chromium-profile"), "--no-first-run",
             *extra_args, "about:blank"],
            stdout=self.browser_log, stderr=subprocess.STDOUT)
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{self.devtools_port}/json/version", timeout=2):
                    break
            except OSError:
                pass
            if time.monotonic() > deadline + 20 or self.browser.poll() is not None:
                self.quit()
                raise WebDriverError("chromium's DevTools port did not open")
            time.sleep(0.1)
        caps = {"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {"debuggerAddress": f"127.0.0.1:{self.devtools_port}"},
            "goog:loggingPrefs": {"browser": "ALL"},
        }}}
        self.session = self._call("POST", "/session", caps)["value"]["sessionId"]

    def _call(self, method, path, body=None):
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(self.base + path, data=data, method=method,
                                     headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(req, timeout=60) as r:
                return json.loads(r.read() or b"{}")
        except urllib.error.HTTPError as e:
            raise WebDriverError(f"{method} {path}: HTTP {e.code}: {e.read()[:500]!r}") from None

    def s(self, method, path, body=None):
        return self._call(method, f"/session/{self.session}{path}", body)["value"]

    def get(self, url):
        self.s("POST", "/url", {"url": url})

    def script(self, source, *args):
        return self.s("POST", "/execute/sync", {"script": source, "args": list(args)})

    def find(self, css):
        """The element's WebDriver reference, or None."""
        found = self.s("POST", "/elements", {"using": "css selector", "value": css})
        return next(iter(found[0].values())) if found else None

    def click(self, css):
        element = self.find(css)
        if element is None:
            raise WebDriverError(f"no element {css}")
        self.s("POST", f"/element/{element}/click", {})

    def wait_for(self, what, predicate, timeout=20, interval=0.1):
        deadline = time.monotonic() + timeout
        while True:
            value = predicate()
            if value:
                return value
            if time.monotonic() > deadline:
                raise AssertionError(f"timed out waiting for {what}")
            time.sleep(interval)

    def console(self):
        """The browser console's entries so far ({level, message}); chromedriver's log endpoint."""
        for path in ("/se/log", "/log"):
            try:
                return self.s("POST", path, {"type": "browser"})
            except WebDriverError:
                continue
        raise WebDriverError("chromedriver offers no browser log")

    def quit(self):
        try:
            if getattr(self, "session", None):
                self._call("DELETE", f"/session/{self.session}")
        except (OSError, WebDriverError):
            pass
        for proc in (getattr(self, "browser", None), self.proc):
            if proc is None:
                continue
            proc.terminate()
            try:
                proc.wait(10)
            except subprocess.TimeoutExpired:
                proc.kill()
        self.log.close()
        if getattr(self, "browser_log", None):
            self.browser_log.close()
