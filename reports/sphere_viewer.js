// SPDX-License-Identifier: MIT
// The report's sphere viewer (reports/sphere_view.hpp): draws every canvas.sphere3d of the page from its JSON data
// block. Orthographic projection of the cage frame (z up), turned by yaw about z and pitch about the screen's x
// axis. Points are drawn far to near with the far ones fainter, which is all the depth cue a cloud needs.
// Compiled into hh_reports by reports/CMakeLists.txt (sphere_viewer_script.cpp.in), as live/ embeds its page.
(function () {
  'use strict';
  var colours = {raw: '#D55E00', cal: '#0072B2', fit: 'rgba(60,60,60,0.45)', axis: '#777'};
  function project(v, p) {
    var ca = Math.cos(v.yaw), sa = Math.sin(v.yaw), cb = Math.cos(v.pitch), sb = Math.sin(v.pitch);
    var x1 = p[0] * ca - p[1] * sa, y1 = p[0] * sa + p[1] * ca, z1 = p[2];
    return [x1, y1 * cb - z1 * sb, y1 * sb + z1 * cb];  // screen x, depth (away from the viewer), screen up
  }
  function ellipsoidPoint(fit, u, calibrated) {
    var h = [fit.H0 * u[0], fit.H0 * u[1], fit.H0 * u[2]];
    if (calibrated) return h;
    var d = [h[0] - fit.bc[0], h[1] - fit.bc[1], h[2] - fit.bc[2]], k = fit.Kinv;
    return [k[0] * d[0] + k[1] * d[1] + k[2] * d[2], k[3] * d[0] + k[4] * d[1] + k[5] * d[2],
            k[6] * d[0] + k[7] * d[1] + k[8] * d[2]];
  }
  function wireframe(fit, calibrated) {
    var lines = [], i, j, t, f;
    for (i = 1; i < 12; ++i) {  // parallels
      var line = [];
      t = Math.PI * i / 12;
      for (j = 0; j <= 48; ++j) {
        f = 2 * Math.PI * j / 48;
        line.push(ellipsoidPoint(fit, [Math.sin(t) * Math.cos(f), Math.sin(t) * Math.sin(f), Math.cos(t)], calibrated));
      }
      lines.push(line);
    }
    for (j = 0; j < 12; ++j) {  // meridians
      var m = [];
      f = 2 * Math.PI * j / 12;
      for (i = 0; i <= 24; ++i) {
        t = Math.PI * i / 24;
        m.push(ellipsoidPoint(fit, [Math.sin(t) * Math.cos(f), Math.sin(t) * Math.sin(f), Math.cos(t)], calibrated));
      }
      lines.push(m);
    }
    return lines;
  }
  function extent(v) {
    var e = 1, k, i, a, n;
    for (k = 0; k < v.layers.length; ++k) {
      a = v.layers[k].points;
      for (i = 0; i < a.length; ++i) {
        n = Math.sqrt(a[i][0] * a[i][0] + a[i][1] * a[i][1] + a[i][2] * a[i][2]);
        if (n > e) e = n;
      }
    }
    return e;
  }
  function draw(v) {
    var c = v.canvas, g = c.getContext('2d');
    if (!g) return;
    var w = c.width, h = c.height, s = v.zoom * 0.45 * Math.min(w, h) / v.extent, i, k, p, q;
    g.setTransform(1, 0, 0, 1, 0, 0);
    g.clearRect(0, 0, w, h);
    g.fillStyle = '#fff';
    g.fillRect(0, 0, w, h);
    function xy(p) { var r = project(v, p); return [w / 2 + s * r[0], h / 2 - s * r[2], r[1]]; }
    g.lineWidth = 1;
    g.font = (12 * v.dpr) + 'px sans-serif';
    var axes = [[1, 0, 0, 'x'], [0, 1, 0, 'y'], [0, 0, 1, 'z']];
    for (k = 0; k < 3; ++k) {
      var L = v.extent * 1.05, a = xy([-L * axes[k][0], -L * axes[k][1], -L * axes[k][2]]),
          b = xy([L * axes[k][0], L * axes[k][1], L * axes[k][2]]);
      g.strokeStyle = colours.axis;
      g.beginPath(); g.moveTo(a[0], a[1]); g.lineTo(b[0], b[1]); g.stroke();
      g.fillStyle = '#333';
      g.fillText('+' + axes[k][3], b[0] + 3, b[1] - 3);
    }
    if (v.show.fit && v.fit) {
      g.strokeStyle = colours.fit;
      for (k = 0; k < v.wire.length; ++k) {
        var ln = v.wire[k];
        if ((ln.calibrated && !v.show.cal) || (!ln.calibrated && !v.show.raw)) continue;
        g.beginPath();
        for (i = 0; i < ln.points.length; ++i) {
          p = xy(ln.points[i]);
          if (i) g.lineTo(p[0], p[1]); else g.moveTo(p[0], p[1]);
        }
        g.stroke();
      }
    }
    var pts = [];
    for (k = 0; k < v.layers.length; ++k) {
      if (!v.show[v.layers[k].name]) continue;
      for (i = 0; i < v.layers[k].points.length; ++i) {
        q = xy(v.layers[k].points[i]);
        pts.push([q[0], q[1], q[2], v.layers[k].colour]);
      }
    }
    pts.sort(function (l, r) { return r[2] - l[2]; });
    var r = 1.8 * v.dpr, far = v.extent;
    for (i = 0; i < pts.length; ++i) {
      g.globalAlpha = 0.35 + 0.6 * Math.min(1, Math.max(0, (far - pts[i][2]) / (2 * far)));
      g.fillStyle = pts[i][3];
      g.fillRect(pts[i][0] - r, pts[i][1] - r, 2 * r, 2 * r);
    }
    g.globalAlpha = 1;
    c.setAttribute('data-drawn', String(pts.length));
    c.setAttribute('data-view', v.yaw.toFixed(2) + ' ' + v.pitch.toFixed(2) + ' ' + v.zoom.toFixed(2));
  }
  function triples(flat) {
    var out = [];
    for (var i = 0; i + 2 < flat.length; i += 3) out.push([flat[i], flat[i + 1], flat[i + 2]]);
    return out;
  }
  function setup(canvas) {
    var src = document.getElementById(canvas.getAttribute('data-src'));
    if (!src) return;
    var d = JSON.parse(src.textContent);
    var dpr = window.devicePixelRatio || 1, cssW = canvas.width, cssH = canvas.height;
    canvas.style.width = cssW + 'px';  // the height follows the aspect ratio (CSS height: auto, max-width: 100%)
    canvas.width = Math.round(cssW * dpr);
    canvas.height = Math.round(cssH * dpr);
    var v = {canvas: canvas, dpr: dpr, yaw: -0.6, pitch: 0.35, zoom: 1, fit: d.fit,
             show: {raw: true, cal: !!d.fit, fit: !!d.fit},
             layers: [{name: 'raw', colour: colours.raw, points: triples(d.raw)},
                      {name: 'cal', colour: colours.cal, points: triples(d.cal)}],
             wire: []};
    if (d.fit) {
      wireframe(d.fit, false).forEach(function (l) { v.wire.push({calibrated: false, points: l}); });
      wireframe(d.fit, true).forEach(function (l) { v.wire.push({calibrated: true, points: l}); });
    }
    v.extent = extent(v);
    var drag = null;
    canvas.addEventListener('pointerdown', function (e) {
      drag = [e.clientX, e.clientY];
      if (canvas.setPointerCapture) canvas.setPointerCapture(e.pointerId);
    });
    canvas.addEventListener('pointermove', function (e) {
      if (!drag) return;
      v.yaw += (e.clientX - drag[0]) * 0.01;
      v.pitch = Math.max(-1.55, Math.min(1.55, v.pitch + (e.clientY - drag[1]) * 0.01));
      drag = [e.clientX, e.clientY];
      draw(v);
    });
    canvas.addEventListener('pointerup', function () { drag = null; });
    canvas.addEventListener('wheel', function (e) {
      e.preventDefault();
      v.zoom = Math.max(0.3, Math.min(8, v.zoom * (e.deltaY < 0 ? 1.15 : 1 / 1.15)));
      draw(v);
    }, {passive: false});
    canvas.tabIndex = 0;
    canvas.addEventListener('keydown', function (e) {
      var step = {ArrowLeft: [-0.1, 0], ArrowRight: [0.1, 0], ArrowUp: [0, -0.1], ArrowDown: [0, 0.1]}[e.key];
      if (step) { v.yaw += step[0]; v.pitch = Math.max(-1.55, Math.min(1.55, v.pitch + step[1])); }
      else if (e.key === '+' || e.key === '=') v.zoom = Math.min(8, v.zoom * 1.15);
      else if (e.key === '-') v.zoom = Math.max(0.3, v.zoom / 1.15);
      else return;
      e.preventDefault();
      draw(v);
    });
    var box = canvas.parentNode;
    box.querySelectorAll('input[data-layer]').forEach(function (input) {
      input.addEventListener('change', function () { v.show[input.getAttribute('data-layer')] = input.checked; draw(v); });
    });
    var reset = box.querySelector('button[data-action="reset"]');
    if (reset) reset.addEventListener('click', function () { v.yaw = -0.6; v.pitch = 0.35; v.zoom = 1; draw(v); });
    draw(v);
  }
  document.querySelectorAll('canvas.sphere3d').forEach(setup);
})();
