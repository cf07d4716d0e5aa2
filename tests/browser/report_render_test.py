#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""report.html of a simulated run, rendered in headless Chromium as a user sees it and as it prints.

Screen (900 px wide): no console message at all (the page logs nothing, so any is an error or an uncaught
exception), every section id present, the 3D viewer's script ran (its canvas says how many points it drew)
and turns and zooms when dragged, wheeled and keyed,
nothing wider than the window, and at 420 px nothing reaching past it outside a box that scrolls (wide
tables and plots scroll inside their wrapper instead of being cut). Print (--print-to-pdf): no page holds
only a heading or less, no page ends on a heading (an orphan), each sensor starts a page, the collapsed scenario
text is printed in full.

usage: report_render_test.py HARNESS SOURCE_DIR WORK_DIR
Exit 77 (ctest SKIP_RETURN_CODE) when no chromium is installed; pdftotext missing is a failure.
"""
import html.parser
import os
import re
import shutil
import struct
import subprocess
import sys

SKIP = 77
WIDTH = 900
NARROW = 420
# Appended to a copy of the page: its width after layout, and every element that reaches past the window
# without a scrolling box (overflow-x auto or scroll) around it, i.e. what a narrow screen would cut.
PROBE = """<script>
(function () {
  var cut = [];
  document.querySelectorAll('body *').forEach(function (e) {
    if (e.getBoundingClientRect().right <= window.innerWidth + 1) return;
    for (var p = e.parentElement; p; p = p.parentElement) {
      var o = getComputedStyle(p).overflowX;
      if (o === 'auto' || o === 'scroll') return;
    }
    if (cut.length < 10) cut.push(e.tagName.toLowerCase() + '.' + (e.getAttribute('class') || '') + '#' + e.id);
  });
  document.body.setAttribute('data-scroll-width', String(document.documentElement.scrollWidth));
  // Drive each 3D view as a user would (drag, wheel, a key) and record whether its view changed.
  document.querySelectorAll('canvas.sphere3d').forEach(function (c) {
    var before = c.getAttribute('data-view');
    var at = {clientX: 100, clientY: 100, pointerId: 1, bubbles: true};
    c.dispatchEvent(new PointerEvent('pointerdown', at));
    c.dispatchEvent(new PointerEvent('pointermove', {clientX: 160, clientY: 130, pointerId: 1, bubbles: true}));
    c.dispatchEvent(new PointerEvent('pointerup', at));
    c.dispatchEvent(new WheelEvent('wheel', {deltaY: -100, bubbles: true, cancelable: true}));
    c.dispatchEvent(new KeyboardEvent('keydown', {key: 'ArrowLeft', bubbles: true, cancelable: true}));
    c.setAttribute('data-view-before', before || '');
  });
  document.body.setAttribute('data-cut', cut.join(' '));
})();
</script></body>"""


def fail(message):
    print("FAIL: " + message, file=sys.stderr)
    sys.exit(1)


def chromium_binary():
    for name in (os.environ.get("CHROMIUM", ""), "chromium", "chromium-browser"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def chromium(binary, profile, *args, timeout=180):
    cmd = [binary, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
           "--user-data-dir=" + profile, "--enable-logging=stderr", "--v=0", *args]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    if done.returncode != 0:
        fail("chromium exited %d: %s\n%s" % (done.returncode, " ".join(cmd), done.stderr[-3000:]))
    return done


class Outline(html.parser.HTMLParser):
    """Element ids, heading texts, and the attributes of the 3D canvases, from the DOM Chromium dumped."""

    def __init__(self):
        super().__init__()
        self.ids, self.headings, self.canvases, self.body = set(), [], [], {}
        self.sensor_headings = []  # the h2 of each section.sensor
        self._heading, self._tag, self._in_sensor = None, None, False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "section":
            self._in_sensor = "sensor" in a.get("class", "").split()
        if tag in ("h1", "h2", "h3", "h4"):
            self._heading, self._tag = "", tag
        if tag == "canvas":
            self.canvases.append(a)
        if tag == "body":
            self.body = a

    def handle_data(self, data):
        if self._heading is not None:
            self._heading += data

    def handle_endtag(self, tag):
        if tag in ("h1", "h2", "h3", "h4") and self._heading is not None:
            text = " ".join(self._heading.split())
            self.headings.append(text)
            if self._tag == "h2" and self._in_sensor:
                self.sensor_headings.append(text)
            self._heading = None


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n":
        fail(path + " is not a PNG")
    return struct.unpack(">II", head[16:24])


def page_lines(pdf, page):
    text = subprocess.run(["pdftotext", "-layout", "-f", str(page), "-l", str(page), pdf, "-"],
                          capture_output=True, text=True, check=True).stdout
    return [" ".join(line.split()) for line in text.splitlines() if line.strip()]


def main():
    if len(sys.argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    harness, source, work = sys.argv[1:]
    binary = chromium_binary()
    if binary is None:
        print("SKIP: no chromium on PATH (Debian package chromium; scripts/deps.sh installs it)")
        return SKIP
    if not shutil.which("pdftotext") or not shutil.which("pdfinfo"):
        fail("pdftotext/pdfinfo not found (Debian package poppler-utils; scripts/deps.sh installs it)")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    run_dir = os.path.join(work, "run")
    scenario = os.path.join(source, "scenarios", "smoke.toml")
    done = subprocess.run([harness, "run", scenario, "--sim", "--seed", "3", "--quiet", "--out", run_dir],
                          capture_output=True, text=True, timeout=600)
    if done.returncode not in (0, 5):  # 5: finished, a check failed; the report is written either way
        fail("harness run exited %d\n%s" % (done.returncode, done.stderr[-3000:]))
    report = os.path.join(run_dir, "report.html")
    with open(report, encoding="utf-8") as f:
        page = f.read()
    sensors = sorted(set(re.findall(r'<section id="sensor-([A-Za-z0-9_-]+)"', page)))
    if not sensors:
        fail("no sensor section in " + report)
    # A copy that also records the page's width after layout: wider than the window means something was cut
    # or pushes the page sideways instead of scrolling in its own wrapper.
    probe = os.path.join(work, "probe.html")
    with open(probe, "w", encoding="utf-8") as f:
        f.write(page.replace("</body>", PROBE))
    profile = os.path.join(work, "profile")

    screen = chromium(binary, profile, "--window-size=%d,1400" % WIDTH, "--virtual-time-budget=5000",
                      "--dump-dom", "file://" + os.path.abspath(probe))
    console = [line for line in screen.stderr.splitlines() if ":CONSOLE" in line or "Uncaught" in line]
    if console:
        fail("console messages on screen:\n" + "\n".join(console))
    outline = Outline()
    outline.feed(screen.stdout)
    wanted = ["verdict", "provenance", "events"]
    for name in sensors:
        wanted += [p + "-" + name for p in ("sensor", "calibrations", "budget", "linearity", "sphere3d",
                                             "direction-error")]
    missing = [i for i in wanted if i not in outline.ids]
    if missing:
        fail("section ids missing from the rendered page: " + ", ".join(missing))
    views = [c for c in outline.canvases if "sphere3d" in c.get("class", "")]
    drawn = [int(c.get("data-drawn", "0")) for c in views]
    still = [c.get("data-view") for c in views
             if not c.get("data-view") or c.get("data-view") == c.get("data-view-before")]
    if still:
        fail("a 3D view did not turn or zoom when dragged, wheeled and keyed: %s" % still)
    if len(drawn) != len(sensors) or min(drawn) <= 0:
        fail("the 3D viewer did not draw every sensor's samples: data-drawn %s" % drawn)
    scroll_width = int(outline.body.get("data-scroll-width", "0"))
    if not 0 < scroll_width <= WIDTH:
        fail("the page is %d px wide in a %d px window: something is cut or pushes it sideways"
             % (scroll_width, WIDTH))

    narrow = chromium(binary, profile, "--window-size=%d,1000" % NARROW, "--virtual-time-budget=5000",
                      "--dump-dom", "file://" + os.path.abspath(probe))
    narrow_outline = Outline()
    narrow_outline.feed(narrow.stdout)
    if narrow_outline.body.get("data-cut", "x"):
        fail("at %d px these reach past the window with no scrolling box around them: %s"
             % (NARROW, narrow_outline.body.get("data-cut")))

    shot = os.path.join(work, "screen.png")
    chromium(binary, profile, "--window-size=%d,1400" % WIDTH, "--hide-scrollbars", "--screenshot=" + shot,
             "file://" + os.path.abspath(report))
    if png_size(shot)[0] != WIDTH:
        fail("screenshot is %d px wide, not %d" % (png_size(shot)[0], WIDTH))

    pdf = os.path.join(work, "report.pdf")
    printed = chromium(binary, profile, "--no-pdf-header-footer", "--virtual-time-budget=5000",
                       "--print-to-pdf=" + pdf, "file://" + os.path.abspath(report))
    console = [line for line in printed.stderr.splitlines() if ":CONSOLE" in line or "Uncaught" in line]
    if console:
        fail("console messages in print:\n" + "\n".join(console))
    info = subprocess.run(["pdfinfo", pdf], capture_output=True, text=True, check=True).stdout
    pages = int(re.search(r"^Pages:\s+(\d+)", info, re.M).group(1))
    headings = {h for h in outline.headings if h}
    problems, first_lines, text = [], [], []
    for n in range(1, pages + 1):
        lines = page_lines(pdf, n)
        text += lines
        if len(lines) <= 1:
            problems.append("page %d holds %s" % (n, "nothing" if not lines else "only %r" % lines[0]))
            continue
        first_lines.append(lines[0])
        if lines[-1] in headings:
            problems.append("page %d ends on the heading %r (orphaned from its content)" % (n, lines[-1]))
    if problems:
        fail("printed report (%d pages):\n  " % pages + "\n  ".join(problems))
    if len(outline.sensor_headings) != len(sensors):
        fail("%d sensor sections but %d sensor headings" % (len(sensors), len(outline.sensor_headings)))
    for heading in outline.sensor_headings:
        if first_lines.count(heading) != 1:
            fail("%r starts %d printed pages, not one (a page break before each sensor)"
                 % (heading, first_lines.count(heading)))
    with open(scenario, encoding="utf-8") as f:
        scenario_lines = [" ".join(line.split()) for line in f if line.strip()]
    joined = " ".join(text)  # a long line wraps in print: compare with the whitespace normalised
    lost = [line for line in scenario_lines if line not in joined]
    if lost:
        fail("the collapsed scenario text is not printed in full; missing e.g. %r" % lost[:3])
    print("report rendered: %d sensors, %d printed pages, page width %d px" % (len(sensors), pages, scroll_width))
    return 0


if __name__ == "__main__":
    sys.exit(main())
