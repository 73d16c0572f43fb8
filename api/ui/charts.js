// tireopt dashboard — small SVG charts (no dependencies).
//
// chart(el, spec) draws into the element `el` (replacing its content):
//   spec = {title, xlabel, ylabel, logY, series: [{name, x: [], y: [], kind: "line"|"points",
//           color, dash}]}
// Every series becomes one <g class="series" data-name=… data-points=N> holding a <path>
// (lines) or <circle>s (points), so tests and users can read what is drawn. Non-finite and
// null values are skipped (a line is broken there); with logY only positive values are drawn.
(() => {
"use strict";

const SVG_NS = "http://www.w3.org/2000/svg";
const PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#17becf"];

function svgEl(name, attrs, text) {
  const e = document.createElementNS(SVG_NS, name);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, String(v));
  if (text !== undefined) e.textContent = text;
  return e;
}

// "Nice" tick values covering [lo, hi] (about n of them).
function niceTicks(lo, hi, n) {
  if (!(hi > lo)) { const d = Math.abs(lo) || 1; lo -= 0.5 * d; hi += 0.5 * d; }
  const raw = (hi - lo) / Math.max(1, n);
  const mag = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((s) => s >= raw) || 10 * mag;
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) {
    out.push(Math.abs(v) < 1e-12 * step ? 0 : v);
  }
  return out;
}

function fmtTick(v) {
  const a = Math.abs(v);
  if (a === 0) return "0";
  if (a >= 1e4 || a < 1e-3) return v.toExponential(1);
  return String(Number(v.toPrecision(4)));
}

function finitePairs(s, logY) {
  const pts = [];
  const n = Math.min(s.x.length, s.y.length);
  for (let i = 0; i < n; i++) {
    const x = s.x[i], y = s.y[i];
    const ok = x !== null && y !== null && Number.isFinite(x) && Number.isFinite(y) && (!logY || y > 0);
    pts.push(ok ? [x, y] : null);
  }
  return pts;
}

function chart(el, spec) {
  const W = 520, H = 300, L = 64, R = 12, T = 28, B = 44;
  const logY = !!spec.logY;
  const series = (spec.series || []).map((s, i) => ({
    kind: "line", color: PALETTE[i % PALETTE.length], ...s,
    pts: finitePairs(s, logY),
  }));
  const all = series.flatMap((s) => s.pts.filter(Boolean));
  const svg = svgEl("svg", { viewBox: `0 0 ${W} ${H}`, class: "chart", role: "img",
    "aria-label": spec.title || "chart" });
  svg.appendChild(svgEl("text", { x: W / 2, y: 16, class: "chart-title", "text-anchor": "middle" },
    spec.title || ""));
  let x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (all.length) {
    x0 = Math.min(...all.map((p) => p[0])); x1 = Math.max(...all.map((p) => p[0]));
    const ys = all.map((p) => (logY ? Math.log10(p[1]) : p[1]));
    y0 = Math.min(...ys); y1 = Math.max(...ys);
  }
  if (!(x1 > x0)) { x0 -= 0.5; x1 += 0.5; }
  if (!(y1 > y0)) { const d = Math.abs(y0) * 0.1 || 0.5; y0 -= d; y1 += d; }
  const pad = 0.04 * (y1 - y0); y0 -= pad; y1 += pad;
  const sx = (x) => L + ((x - x0) / (x1 - x0)) * (W - L - R);
  const sy = (y) => T + (1 - ((logY ? Math.log10(y) : y) - y0) / (y1 - y0)) * (H - T - B);
  const axes = svgEl("g", { class: "axes" });
  for (const v of niceTicks(x0, x1, 6)) {
    axes.appendChild(svgEl("line", { x1: sx(v), x2: sx(v), y1: T, y2: H - B, class: "grid" }));
    axes.appendChild(svgEl("text", { x: sx(v), y: H - B + 14, "text-anchor": "middle" }, fmtTick(v)));
  }
  const yt = logY
    ? niceTicks(Math.floor(y0), Math.ceil(y1), Math.min(6, Math.ceil(y1) - Math.floor(y0) + 1))
        .filter((e) => Number.isInteger(e) && e >= y0 - 1e-9 && e <= y1 + 1e-9).map((e) => Math.pow(10, e))
    : niceTicks(y0, y1, 5);
  for (const v of yt) {
    axes.appendChild(svgEl("line", { x1: L, x2: W - R, y1: sy(v), y2: sy(v), class: "grid" }));
    axes.appendChild(svgEl("text", { x: L - 4, y: sy(v) + 4, "text-anchor": "end" }, fmtTick(v)));
  }
  axes.appendChild(svgEl("rect", { x: L, y: T, width: W - L - R, height: H - T - B, class: "frame" }));
  axes.appendChild(svgEl("text", { x: (L + W - R) / 2, y: H - 8, "text-anchor": "middle",
    class: "axis-label" }, spec.xlabel || ""));
  axes.appendChild(svgEl("text", { x: 14, y: (T + H - B) / 2, "text-anchor": "middle",
    class: "axis-label", transform: `rotate(-90 14 ${(T + H - B) / 2})` }, spec.ylabel || ""));
  svg.appendChild(axes);
  series.forEach((s) => {
    const drawn = s.pts.filter(Boolean);
    const g = svgEl("g", { class: "series", "data-name": s.name, "data-points": drawn.length });
    if (s.kind === "points") {
      for (const [x, y] of drawn) {
        g.appendChild(svgEl("circle", { cx: sx(x).toFixed(1), cy: sy(y).toFixed(1), r: 2.2,
          fill: s.color, "fill-opacity": 0.55 }));
      }
    } else {
      let d = "", pen = false;
      for (const p of s.pts) {
        if (!p) { pen = false; continue; }
        d += `${pen ? "L" : "M"}${sx(p[0]).toFixed(1)},${sy(p[1]).toFixed(1)}`;
        pen = true;
      }
      g.appendChild(svgEl("path", { d, fill: "none", stroke: s.color, "stroke-width": 1.6,
        "stroke-dasharray": s.dash || "none" }));
    }
    svg.appendChild(g);
  });
  const legend = svgEl("g", { class: "legend" });
  series.forEach((s, i) => {
    const y = T + 10 + 14 * i;
    const text = s.name.length > 26 ? `${s.name.slice(0, 12)}…${s.name.slice(-13)}` : s.name;
    legend.appendChild(svgEl("line", { x1: W - R - 150, x2: W - R - 132, y1: y, y2: y,
      stroke: s.color, "stroke-width": 2, "stroke-dasharray": s.dash || "none" }));
    legend.appendChild(svgEl("text", { x: W - R - 128, y: y + 4 }, text));
  });
  svg.appendChild(legend);
  el.replaceChildren(svg);
  return svg;
}

window.tireoptCharts = { chart, niceTicks };
})();
