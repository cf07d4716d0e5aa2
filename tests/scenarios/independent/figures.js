// SPDX-License-Identifier: MIT
// Independent figures for tests/scenarios: field from the npm package geomagnetism@0.2.0 (its own WMM
// implementation), orbit chain written here by other means than the C++ (bisection Kepler, closed-form
// ECI position/velocity, GMST in seconds form, iterative geodetic, explicit NED basis, Rodrigues rotation).
// Not run by CI; it printed the figures hard-coded in test_magnetic_field_model.cpp and test_orbit.cpp:
//   cd /tmp && npm pack geomagnetism@0.2.0 && tar xzf geomagnetism-0.2.0.tgz
//   GEOMAGNETISM=/tmp/package node tests/scenarios/independent/figures.js
// The package (Apache-2.0, not ours) stays outside the repository.
const geomagnetism = require((process.env.GEOMAGNETISM || '/tmp/package') + '/index.js');
const deg = Math.PI / 180;

function field(lat, lon, h_m, date) {
  const p = geomagnetism.model(date).point([lat, lon, h_m / 1000]);
  return p;
}
function show(label, lat, lon, h, date) {
  const p = field(lat, lon, h, date);
  console.log(label, JSON.stringify({lat, lon, h, date: date.toISOString(), x: p.x, y: p.y, z: p.z, h_: p.h, f: p.f, incl: p.incl, decl: p.decl}));
}
show('laplata', -34.92, -57.95, 0, new Date('2025-08-01T00:00:00Z'));
show('sp_500km', -23.5, -46.6, 500000, new Date('2026-03-15T06:00:00Z'));
show('arctic_850km', 78.2, 15.6, 850000, new Date('2029-06-30T00:00:00Z'));
show('pacific_m1km', 10.0, 200.0, -1000, new Date('2025-01-01T00:00:00Z'));
// The weakest and strongest |B| of a day of 500 km orbits (points taken from `harness orbit --csv`).
show('orbit_max', -59.389783, 132.981960, 515807.595, new Date('2025-08-01T01:18:50.000Z'));
show('orbit_min', -22.850535, -56.344542, 503203.208, new Date('2025-08-01T00:53:20.000Z'));

// Orbit.
const GM = 3.986004418e14, Re = 6378137, f = 1 / 298.257223563, J2 = 0.0010826298213133061;
const a = Re + 500e3, e = 0.01, inc = 97.4 * deg, raan0 = 30 * deg, argp0 = 40 * deg, M0 = 10 * deg;
const epoch = Date.UTC(2026, 2, 1, 0, 0, 0);  // 2026-03-01T00:00:00Z
const t = 1234;
const n = Math.sqrt(GM / (a * a * a));
const p = a * (1 - e * e);
const k = n * J2 * (Re / p) ** 2;
const raan = raan0 - 1.5 * k * Math.cos(inc) * t;
const argp = argp0 + 0.75 * k * (5 * Math.cos(inc) ** 2 - 1) * t;
let M = (M0 + n * t) % (2 * Math.PI);
let lo = 0, hi = 2 * Math.PI;  // E - e sin E is increasing: bisection
for (let i = 0; i < 200; i++) { const mid = (lo + hi) / 2; if (mid - e * Math.sin(mid) < M) lo = mid; else hi = mid; }
const E = (lo + hi) / 2;
const nu = 2 * Math.atan2(Math.sqrt(1 + e) * Math.sin(E / 2), Math.sqrt(1 - e) * Math.cos(E / 2));
const r = a * (1 - e * Math.cos(E));
const u = argp + nu;
const cO = Math.cos(raan), sO = Math.sin(raan), ci = Math.cos(inc), si = Math.sin(inc);
const reci = [r * (cO * Math.cos(u) - sO * Math.sin(u) * ci), r * (sO * Math.cos(u) + cO * Math.sin(u) * ci), r * Math.sin(u) * si];
const s = Math.sqrt(GM / p);
const veci = [-s * (cO * (Math.sin(u) + e * Math.sin(argp)) + sO * ci * (Math.cos(u) + e * Math.cos(argp))),
              -s * (sO * (Math.sin(u) + e * Math.sin(argp)) - cO * ci * (Math.cos(u) + e * Math.cos(argp))),
               s * si * (Math.cos(u) + e * Math.cos(argp))];
// GMST, IAU 1982, seconds form (Vallado eq. 3-47), UT1 = UTC.
const jd = 2440587.5 + (epoch / 1000 + t) / 86400;
const T = (jd - 2451545.0) / 36525;
let gs = 67310.54841 + (876600 * 3600 + 8640184.812866) * T + 0.093104 * T * T - 6.2e-6 * T * T * T;
gs = ((gs % 86400) + 86400) % 86400;
const th = gs / 240 * deg;
const recef = [Math.cos(th) * reci[0] + Math.sin(th) * reci[1], -Math.sin(th) * reci[0] + Math.cos(th) * reci[1], reci[2]];
// Geodetic by fixed-point iteration on latitude.
const e2 = f * (2 - f);
const pxy = Math.hypot(recef[0], recef[1]);
let lat = Math.atan2(recef[2], pxy * (1 - e2)), h = 0;
for (let i = 0; i < 100; i++) {
  const N = Re / Math.sqrt(1 - e2 * Math.sin(lat) ** 2);
  h = pxy / Math.cos(lat) - N;
  lat = Math.atan2(recef[2], pxy * (1 - e2 * N / (N + h)));
}
const lon = Math.atan2(recef[1], recef[0]);
const latd = lat / deg, lond = lon / deg;
const date = new Date(epoch + t * 1000);
const fp = field(latd, lond, h, date);
const B = [fp.x, fp.y, fp.z].map(v => v / 1000);  // NED, uT
const sl = Math.sin(lat), cl = Math.cos(lat), sL = Math.sin(lon), cL = Math.cos(lon);
const Nv = [-sl * cL, -sl * sL, cl], Ev = [-sL, cL, 0], Dv = [-cl * cL, -cl * sL, -sl];
const becef = [0, 1, 2].map(i => B[0] * Nv[i] + B[1] * Ev[i] + B[2] * Dv[i]);
const beci = [Math.cos(th) * becef[0] - Math.sin(th) * becef[1], Math.sin(th) * becef[0] + Math.cos(th) * becef[1], becef[2]];
const dot = (x, y) => x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
const cross = (x, y) => [x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]];
const unit = x => { const l = Math.hypot(...x); return x.map(v => v / l); };
const zb = unit(reci.map(v => -v));
const yb = unit(cross(reci, veci).map(v => -v));
const xb = cross(yb, zb);
const bnadir = [dot(xb, beci), dot(yb, beci), dot(zb, beci)];
// Tumble: q0 = rotation of 90 deg about x (body->ECI), rate [1, 2, -3] deg/s; R(t) = R0 * Rodrigues(axis, |w| t).
function rodrigues(ax, ang) {
  const [x, y, z] = ax, c = Math.cos(ang), s1 = Math.sin(ang), C = 1 - c;
  return [[c + x * x * C, x * y * C - z * s1, x * z * C + y * s1], [y * x * C + z * s1, c + y * y * C, y * z * C - x * s1], [z * x * C - y * s1, z * y * C + x * s1, c + z * z * C]];
}
const mul = (A, Bm) => A.map((row, i) => [0, 1, 2].map(j => row[0] * Bm[0][j] + row[1] * Bm[1][j] + row[2] * Bm[2][j]));
const R0 = rodrigues([1, 0, 0], 90 * deg);
const w = [1, 2, -3].map(v => v * deg);
const Rt = mul(R0, rodrigues(unit(w), Math.hypot(...w) * t));
const btumble = [0, 1, 2].map(j => Rt[0][j] * beci[0] + Rt[1][j] * beci[1] + Rt[2][j] * beci[2]);  // R^T b
console.log('orbit', JSON.stringify({date: date.toISOString(), gmst_deg: th / deg, reci, veci, latd, lond, h, ned_uT: B, beci, bnadir, btumble}, null, 1));
