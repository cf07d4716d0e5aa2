#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""This project's SGP4 and orbit field against implementations nobody here wrote (ctest `sgp4_against_python`).

1. States: this project's SGP4 (the `sgp4_verify` program over the same cases) against python-sgp4 (Debian
   python3-sgp4, Brandon Rhodes's port of Vallado's code) over Vallado's verification set SGP4-VER.TLE (each
   case's own start, stop and step, visited as Vallado's verification program does) and the CubeSat-class
   element sets of cubesats.tle (from 1 day before to 1 day after the epoch, 20-min steps). Every state within
   1 mm and 1 µm/s (TEME), and the same SGP4 error code at the same time where SGP4 reports one (decay,
   eccentricity, semi-latus rectum).
2. The field along the orbit: `harness orbit --tle-lines L1 L2 --attitude inertial --json` (the product, end to
   end) against the field GeographicLib gives at python-sgp4's positions: those positions taken TEME -> ECEF the
   documented way (IAU 1982 GMST, written here from Vallado's formula with the Julian date kept in two parts),
   to geodetic coordinates by this script's own iteration, the field evaluated there by this project's model
   (the Python module's `field`, GeographicLib with the bundled WMM2025, extrapolated where the cases lie outside
   2025-2030 or above 850 km) and rotated back to TEME here. Each component within 0.01 nT.
3. The three cases Vallado edited by hand (33333, 33334, 33335: error-code checks) carry checksums that do not add
   up: `harness orbit` must refuse them (exit 2, column 69); their checksums are recomputed for the comparison.

  sgp4_against_python.py --harness BUILD/bin/harness --verify BUILD/bin/sgp4_verify
Exit 0: every figure within its bound (printed); 1: a figure beyond it; 77: python3-sgp4 is not installed.
"""
import argparse
import datetime as dt
import json
import math
import os
import subprocess
import sys
import tempfile
from fractions import Fraction

HERE = os.path.dirname(os.path.abspath(__file__))
MAX_POSITION_KM = 1e-6   # 1 mm
MAX_VELOCITY_KM_S = 1e-9  # 1 µm/s
MAX_FIELD_NT = 0.01
CUBESAT_SPAN_MIN = (-1440.0, 1440.0, 20.0)

try:
    import sgp4
    from sgp4.api import Satrec, accelerated
    from sgp4.io import compute_checksum
except ImportError:
    print("sgp4_against_python: python3-sgp4 is not installed (scripts/deps.sh test installs it): skipped")
    sys.exit(77)


def fix_checksum(line):
    return line[:68] + str(compute_checksum(line))


def read_cases(path, span=None):
    """[(name, line1, line2, start, stop, step)] from a verification file (span after column 69 of line 2) or a
    plain TLE file (the given span)."""
    cases, name, line1 = [], "", None
    for raw in open(path, encoding="ascii"):
        line = raw.rstrip("\n")
        if not line.strip() or line.startswith("#"):
            continue
        if line.startswith("1 "):
            line1 = line
        elif line.startswith("2 ") and line1:
            if span is None:
                start, stop, step = (float(x) for x in line[69:].split())
            else:
                start, stop, step = span
            cases.append((name or line1[2:7], line1[:69], line[:69], start, stop, step))
            line1, name = None, ""
        else:
            name = line.strip()
    return cases


def times(start, stop, step):
    """The times Vallado's verification program visits: 0, then start, start + step, ... <= stop (0 once if
    start is 0), then stop when the steps did not land on it."""
    out = [0.0]
    t = start
    while t <= stop:
        if not (t == 0.0 and start == 0.0):
            out.append(t)
        t += step
    if t - stop < step - 1e-6:
        out.append(stop)
    return out


def run_verify(verify, cases):
    with tempfile.NamedTemporaryFile("w", suffix=".tle", delete=False) as f:
        for _, l1, l2, start, stop, step in cases:
            f.write(f"{l1}\n{l2} {start} {stop} {step}\n")
        path = f.name
    try:
        out = subprocess.run([verify, path], capture_output=True, text=True, check=True).stdout
    finally:
        os.unlink(path)
    result = []
    for line in out.splitlines():
        w = line.split()
        if w[0] == "case":
            result.append([])
        elif w[0] == "refused":
            raise SystemExit(f"sgp4_verify refused a case: {line}")
        else:
            result[-1].append((float(w[0]), int(w[1]), [float(x) for x in w[2:8]]))
    return result


# --- TEME -> ECEF -> geodetic, written here (Vallado, Fundamentals of Astrodynamics, eq. 3-45; WGS84) ---------

def gmst_rad(days_since_j2000):
    t = days_since_j2000 / 36525.0
    seconds = -6.2e-6 * t ** 3 + 0.093104 * t ** 2 + (876600.0 * 3600 + 8640184.812866) * t + 67310.54841
    return math.fmod(math.radians(seconds / 240.0), 2 * math.pi) % (2 * math.pi)


def teme_to_ecef(r, theta):
    c, s = math.cos(theta), math.sin(theta)
    return (c * r[0] + s * r[1], -s * r[0] + c * r[1], r[2])


WGS84_A, WGS84_F = 6378137.0, 1 / 298.257223563
WGS84_E2 = WGS84_F * (2 - WGS84_F)


def geodetic(x, y, z):
    """Latitude, longitude (deg) and height (m) by fixed-point iteration on the latitude (to 1e-13 rad)."""
    lon = math.atan2(y, x)
    p = math.hypot(x, y)
    lat = math.atan2(z, p * (1 - WGS84_E2))
    for _ in range(100):
        n = WGS84_A / math.sqrt(1 - WGS84_E2 * math.sin(lat) ** 2)
        h = p / math.cos(lat) - n if abs(lat) < math.radians(80) else z / math.sin(lat) - n * (1 - WGS84_E2)
        new = math.atan2(z, p * (1 - WGS84_E2 * n / (n + h)))
        if abs(new - lat) < 1e-13:
            lat = new
            break
        lat = new
    n = WGS84_A / math.sqrt(1 - WGS84_E2 * math.sin(lat) ** 2)
    h = p / math.cos(lat) - n if abs(lat) < math.radians(80) else z / math.sin(lat) - n * (1 - WGS84_E2)
    return math.degrees(lat), math.degrees(lon), h


def ned_to_teme(b_ned, lat_deg, lon_deg, theta):
    la, lo = math.radians(lat_deg), math.radians(lon_deg)
    north = (-math.sin(la) * math.cos(lo), -math.sin(la) * math.sin(lo), math.cos(la))
    east = (-math.sin(lo), math.cos(lo), 0.0)
    down = (-math.cos(la) * math.cos(lo), -math.cos(la) * math.sin(lo), -math.sin(la))
    b = [b_ned[0] * north[i] + b_ned[1] * east[i] + b_ned[2] * down[i] for i in range(3)]  # ECEF (= PEF)
    c, s = math.cos(theta), math.sin(theta)
    return (c * b[0] - s * b[1], s * b[0] + c * b[1], b[2])


# --- time ---------------------------------------------------------------------------------------------------------

def tle_epoch_ns(line1):
    """The TLE epoch as nanoseconds since 1970 (exact: 1e-8 day = 864000 ns)."""
    yy = int(line1[18:20])
    year = 2000 + yy if yy < 57 else 1900 + yy
    day = int(line1[20:23])
    fraction = int(line1[24:32])
    start = dt.datetime(year, 1, 1, tzinfo=dt.timezone.utc)
    return (int(start.timestamp()) + (day - 1) * 86400) * 10**9 + fraction * 864000


J2000_NS = int(dt.datetime(2000, 1, 1, 12, tzinfo=dt.timezone.utc).timestamp()) * 10**9


def iso(ns):
    seconds, rest = divmod(ns, 10**9)
    t = dt.datetime.fromtimestamp(seconds, dt.timezone.utc)
    return t.strftime("%Y-%m-%dT%H:%M:%S") + f".{rest:09d}Z"


def decimal_year(ns):
    seconds, rest = divmod(ns, 10**9)
    t = dt.datetime.fromtimestamp(seconds, dt.timezone.utc)
    y0 = int(dt.datetime(t.year, 1, 1, tzinfo=dt.timezone.utc).timestamp()) * 10**9
    y1 = int(dt.datetime(t.year + 1, 1, 1, tzinfo=dt.timezone.utc).timestamp()) * 10**9
    return t.year + float(Fraction(ns - y0, y1 - y0))


# --- the comparisons ----------------------------------------------------------------------------------------------

def compare_states(cases, ours):
    worst = {"position_km": 0.0, "velocity_km_s": 0.0, "states": 0, "errors": []}
    failures = []
    for (name, l1, l2, start, stop, step), mine in zip(cases, ours):
        sat = Satrec.twoline2rv(l1, l2)
        expected = []
        for t in times(start, stop, step):
            e, r, v = sat.sgp4_tsince(t)
            expected.append((t, e, r, v))
            if e != 0:
                break
        if len(expected) != len(mine):
            failures.append(f"{name}: {len(mine)} states, python-sgp4 gives {len(expected)}")
            continue
        for (t, e, r, v), (mt, me, x) in zip(expected, mine):
            if abs(t - mt) > 1e-9 or e != me:
                failures.append(f"{name} at {t} min: error {me}, python-sgp4 error {e}")
                continue
            if e != 0:
                worst["errors"].append((name, t, e))
            if e in (0, 6):
                dr = max(abs(a - b) for a, b in zip(r, x[:3]))
                dv = max(abs(a - b) for a, b in zip(v, x[3:]))
                worst["position_km"] = max(worst["position_km"], dr)
                worst["velocity_km_s"] = max(worst["velocity_km_s"], dv)
                worst["states"] += 1
                if dr > MAX_POSITION_KM or dv > MAX_VELOCITY_KM_S:
                    failures.append(f"{name} at {t} min: |dr| {dr * 1e6:.3g} mm, |dv| {dv * 1e9:.3g} µm/s")
    return worst, failures


def field_case(harness, hh, name, l1, l2, start, stop, step):
    """The largest |ΔB| component (nT) and geodetic differences between harness orbit and the chain above over
    the case's span up to its first SGP4 error; None when there are not two good samples."""
    sat = Satrec.twoline2rv(l1, l2)
    good_stop = None
    t = start
    while t <= stop:
        e, _, _ = sat.sgp4_tsince(t)
        if e != 0:
            break
        good_stop = t
        t += step
    if good_stop is None or good_stop <= start:
        return None
    epoch_ns = tle_epoch_ns(l1)
    start_ns = epoch_ns + round(start * 60 * 10**9)
    cmd = [harness, "orbit", "--tle-lines", l1, l2, "--start", iso(start_ns), "--duration-s",
           repr((good_stop - start) * 60), "--step-s", repr(step * 60), "--attitude", "inertial",
           "--allow-extrapolation", "--json"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"{name}: harness orbit exited {done.returncode}: {done.stderr.strip()}")
    samples = json.loads(done.stdout)["samples"]
    worst = {"field_nT": 0.0, "lat_deg": 0.0, "lon_deg": 0.0, "height_m": 0.0, "points": 0}
    for s in samples:
        t_ns = start_ns + round(s["t_s"] * 10**9)
        _, r, _ = sat.sgp4_tsince(start + s["t_s"] / 60.0)
        theta = gmst_rad((t_ns - J2000_NS) / 86400e9)
        x, y, z = (1000.0 * c for c in teme_to_ecef(r, theta))
        lat, lon, h = geodetic(x, y, z)
        f = hh.field(lat, lon, h, decimal_year(t_ns), allow_extrapolation=True)
        b = ned_to_teme((f["north_nT"], f["east_nT"], f["down_nT"]), lat, lon, theta)
        mine = (s["bx_uT"] * 1e3, s["by_uT"] * 1e3, s["bz_uT"] * 1e3)
        worst["field_nT"] = max(worst["field_nT"], max(abs(a - b_) for a, b_ in zip(mine, b)))
        worst["lat_deg"] = max(worst["lat_deg"], abs(s["lat_deg"] - lat))
        dlon = (s["lon_deg"] - lon + 180) % 360 - 180
        worst["lon_deg"] = max(worst["lon_deg"], abs(dlon))
        worst["height_m"] = max(worst["height_m"], abs(s["height_m"] - h))
        worst["points"] += 1
    return worst


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--harness", required=True)
    ap.add_argument("--verify", required=True)
    a = ap.parse_args()
    import helmholtz_harness as hh  # the build's module (PYTHONPATH)

    version = subprocess.run(["dpkg-query", "-W", "-f", "${Version}", "python3-sgp4"], capture_output=True,
                             text=True).stdout or "?"
    print(f"python-sgp4 {version} ({'C++ extension' if accelerated else 'pure Python'}), "
          f"{os.path.relpath(sgp4.__file__)}")
    failures = []

    # The hand-edited cases as shipped: refused for their checksums.
    ver = read_cases(os.path.join(HERE, "SGP4-VER.TLE"))
    for name, l1, l2, *_ in ver:
        if compute_checksum(l1) == int(l1[68]) and compute_checksum(l2) == int(l2[68]):
            continue
        r = subprocess.run([a.harness, "orbit", "--tle-lines", l1, l2, "--duration-s", "60", "--step-s", "60"],
                           capture_output=True, text=True)
        ok = r.returncode == 2 and "column 69: checksum" in r.stderr
        print(f"  {name}: as shipped, its checksum is refused: exit {r.returncode}"
              f"{'' if ok else ' (expected exit 2 naming column 69): ' + r.stderr.strip()}")
        if not ok:
            failures.append(f"{name}: bad checksum not refused")
    ver = [(n, fix_checksum(l1), fix_checksum(l2), *rest) for n, l1, l2, *rest in ver]
    cubesats = read_cases(os.path.join(HERE, "cubesats.tle"), CUBESAT_SPAN_MIN)

    for label, cases in (("SGP4-VER (Vallado et al. 2006)", ver), ("CubeSat-class TLEs (cubesats.tle)", cubesats)):
        ours = run_verify(a.verify, cases)
        worst, bad = compare_states(cases, ours)
        failures += bad
        deep = sum(1 for c in cases if Satrec.twoline2rv(c[1], c[2]).method == "d")
        print(f"{label}: {len(cases)} cases ({deep} deep-space), {worst['states']} states: max |dr| "
              f"{worst['position_km'] * 1e6:.3g} mm, max |dv| {worst['velocity_km_s'] * 1e9:.3g} µm/s "
              f"(bounds 1 mm, 1 µm/s); SGP4 errors, all as python-sgp4's: "
              + (", ".join(f"{n} {e} at {t:g} min" for n, t, e in worst["errors"]) or "none"))
        fw = {"field_nT": 0.0, "lat_deg": 0.0, "lon_deg": 0.0, "height_m": 0.0, "points": 0}
        for case in cases:
            w = field_case(a.harness, hh, *case)
            if w is None:
                continue
            for k in ("field_nT", "lat_deg", "lon_deg", "height_m"):
                fw[k] = max(fw[k], w[k])
            fw["points"] += w["points"]
            if w["field_nT"] > MAX_FIELD_NT:
                failures.append(f"{case[0]}: field differs by {w['field_nT']:.3g} nT")
        print(f"  field along the orbits ({fw['points']} samples of harness orbit): max |dB| component "
              f"{fw['field_nT']:.3g} nT (bound {MAX_FIELD_NT} nT); geodetic: max |dlat| {fw['lat_deg']:.2g} deg, "
              f"|dlon| {fw['lon_deg']:.2g} deg, |dh| {fw['height_m']:.2g} m")
    for f in failures:
        print(f"FAILED: {f}", file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
