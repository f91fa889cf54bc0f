// Generates the detail demos' files (run: node web/demos/detail-gen.mjs):
//   figure-a.svg, figure-b.svg  detailed figure outlines for the two keys of gymnast-ab.json
//   vase.json                    a coarse 4×7 quad mesh, key A a disk, key B a vase
//   vase-disk.svg, vase.svg      the circle and the vase silhouette
// The outlines are drawings in world units (y up), written with y flipped and a scale
// transform so the importer's transform and y-flip handling are exercised.
import { readFileSync, writeFileSync } from 'node:fs';

const here = new URL('.', import.meta.url);
const f3 = (v) => (Math.abs(v) < 5e-4 ? '0' : v.toFixed(3).replace(/\.?0+$/, ''));

/** Boundary loop (outer) of a quad mesh: directed edges a→b (interior on the left). */
function boundaryLoop(quads) {
  const count = new Map();
  for (const q of quads)
    for (let i = 0; i < 4; i++) {
      const a = q[i],
        b = q[(i + 1) % 4];
      const k = a < b ? `${a},${b}` : `${b},${a}`;
      count.set(k, (count.get(k) ?? 0) + 1);
    }
  const next = new Map();
  for (const q of quads)
    for (let i = 0; i < 4; i++) {
      const a = q[i],
        b = q[(i + 1) % 4];
      if (count.get(a < b ? `${a},${b}` : `${b},${a}`) === 1) next.set(a, b);
    }
  const start = next.keys().next().value;
  const loop = [start];
  for (let n = next.get(start); n !== start; n = next.get(n)) loop.push(n);
  return loop;
}

const smooth = (u) => {
  const v = Math.min(1, Math.max(0, u));
  return v * v * (3 - 2 * v);
};
const bump = (u, c, w) => Math.exp(-(((u - c) / w) ** 2));
const finger = (u, c, w) => Math.exp(-(((u - c) / w) ** 4));

/**
 * A detailed outline around a key shape: along every boundary edge a → b the point
 * a + u(b − a) + e(u)·n (n the outward normal), e = the edge's feature; at a concave node
 * e tapers to 0 (the outline passes through the node: no edge strip covers the inside of
 * a concave corner), at a convex node e stays ≥ `cmin` and an arc goes around the node.
 * `feature(a, b)` returns u ↦ elevation.
 */
function detailedOutline(pts, loop, feature, cmin = 0.04) {
  const m = loop.length;
  const P = (i) => pts[loop[((i % m) + m) % m]];
  const turn = [];
  for (let i = 0; i < m; i++) {
    const [p0, p1, p2] = [P(i - 1), P(i), P(i + 1)];
    const d1 = [p1[0] - p0[0], p1[1] - p0[1]],
      d2 = [p2[0] - p1[0], p2[1] - p1[1]];
    const s = (d1[0] * d2[1] - d1[1] * d2[0]) / (Math.hypot(...d1) * Math.hypot(...d2));
    turn.push(s > 0.17 ? 1 : s < -0.17 ? -1 : 0);
  }
  const prof = [];
  for (let i = 0; i < m; i++) {
    const f = feature(loop[i], loop[(i + 1) % m]);
    const ta = turn[i],
      tb = turn[(i + 1) % m];
    const fa = f(0),
      fb = f(1);
    prof.push((u) => {
      let e = f(u);
      if (ta < 0) e *= smooth(u / 0.2);
      if (tb < 0) e *= smooth((1 - u) / 0.2);
      if (ta > 0) e += Math.max(0, cmin - fa) * (1 - smooth(u / 0.25));
      if (tb > 0) e += Math.max(0, cmin - fb) * (1 - smooth((1 - u) / 0.25));
      return e;
    });
  }
  const out = [];
  const N = 48;
  const normal = (i) => {
    const a = P(i),
      b = P(i + 1);
    const L = Math.hypot(b[0] - a[0], b[1] - a[1]);
    return [(b[1] - a[1]) / L, -(b[0] - a[0]) / L];
  };
  for (let i = 0; i < m; i++) {
    const a = P(i),
      b = P(i + 1);
    const n = normal(i);
    if (turn[i] > 0) {
      // Arc around the convex node from the previous edge's end point to this edge's start.
      const np = normal(i - 1);
      const r0 = prof[(i - 1 + m) % m](1),
        r1 = prof[i](0);
      const t0 = Math.atan2(np[1], np[0]);
      let t1 = Math.atan2(n[1], n[0]);
      while (t1 > t0) t1 -= 2 * Math.PI;
      const K = 8;
      for (let k = 1; k < K; k++) {
        const t = t0 + ((t1 - t0) * k) / K;
        const r = r0 + ((r1 - r0) * k) / K;
        out.push([a[0] + r * Math.cos(t), a[1] + r * Math.sin(t)]);
      }
    }
    for (let k = 0; k <= N; k++) {
      const u = k / N;
      const e = prof[i](u);
      out.push([a[0] + u * (b[0] - a[0]) + e * n[0], a[1] + u * (b[1] - a[1]) + e * n[1]]);
    }
  }
  return out;
}

/** Closed Catmull-Rom through the points (every `step`-th) as SVG cubic Béziers, in SVG units (×s, y down). */
function pathData(points, s, step = 2) {
  const p = points.filter((_, i) => i % step === 0).map(([x, y]) => [x * s, -y * s]);
  const n = p.length;
  let d = `M${f3(p[0][0])} ${f3(p[0][1])}`;
  for (let i = 0; i < n; i++) {
    const p0 = p[(i - 1 + n) % n],
      p1 = p[i],
      p2 = p[(i + 1) % n],
      p3 = p[(i + 2) % n];
    const c1 = [p1[0] + (p2[0] - p0[0]) / 6, p1[1] + (p2[1] - p0[1]) / 6];
    const c2 = [p2[0] - (p3[0] - p1[0]) / 6, p2[1] - (p3[1] - p1[1]) / 6];
    d += `C${f3(c1[0])} ${f3(c1[1])} ${f3(c2[0])} ${f3(c2[1])} ${f3(p2[0])} ${f3(p2[1])}`;
  }
  return `${d}Z`;
}

function svgFile(title, d, points, s, extra = '') {
  const xs = points.map((q) => q[0] * s),
    ys = points.map((q) => -q[1] * s);
  const pad = 20;
  const [x0, y0] = [Math.min(...xs) - pad, Math.min(...ys) - pad];
  const [w, h] = [Math.max(...xs) - x0 + pad, Math.max(...ys) - y0 + pad];
  return `<?xml version="1.0" encoding="UTF-8"?>
<!-- ${title}. Generated by web/demos/detail-gen.mjs. Drawn at ${s} px per mesh unit:
     the group's scale maps it back to the mesh's units (the importer applies transforms, flips y). -->
<svg xmlns="http://www.w3.org/2000/svg" viewBox="${f3(x0 / s)} ${f3(y0 / s)} ${f3(w / s)} ${f3(h / s)}" width="${Math.round(w)}" height="${Math.round(h)}">
  <title>${title}</title>
  <g transform="scale(${1 / s})">
    <path fill="#2b3a55" d="${d}"/>${extra}
  </g>
</svg>
`;
}

// ---------------------------------------------------------------- the figure (gymnast-ab)

const gym = JSON.parse(readFileSync(new URL('gymnast-ab.json', here), 'utf8'));
const gloop = boundaryLoop(gym.quads);
const REST = gym.keys[0];
const E = (a, b) => (x, y) => (x === a && y === b) || (x === b && y === a);
// Node ids of gymnast-ab (see its quads): head quad [8,14,20,21]; the left arm 22–31 ends
// at 30–31, the right arm 32–41 at 40–41; the legs end at 52–53 and 64–65; torso 0–19.
const inArm = (n) => (n >= 22 && n <= 31 ? 'L' : n >= 32 && n <= 41 ? 'R' : null);
const mid = (a, b) => [(REST[a][0] + REST[b][0]) / 2, (REST[a][1] + REST[b][1]) / 2];
const ARM = {
  L: { from: [0, 3.5], to: mid(30, 31), top: new Set([22, 24, 26, 28, 30]) },
  R: { from: [3, 3.5], to: mid(40, 41), top: new Set([33, 35, 37, 39, 41]) },
};
/** Distance along the arm from the shoulder (0) to the hand edge (5), rest coordinates. */
function armS(side, r) {
  const { from, to } = ARM[side];
  const d = [to[0] - from[0], to[1] - from[1]];
  return (5 * ((r[0] - from[0]) * d[0] + (r[1] - from[1]) * d[1])) / (d[0] ** 2 + d[1] ** 2);
}
const HEAD = { cx: 1.5, cy: 4.62, r: 0.63, neck: 0.3 };

function figureFeature(pose) {
  const fingers = pose === 'a' ? [0.34, 0.44, 0.46, 0.38] : [0.4, 0.52, 0.54, 0.42];
  return (a, b) => {
    const rest = (u) => [REST[a][0] + u * (REST[b][0] - REST[a][0]), REST[a][1] + u * (REST[b][1] - REST[a][1])];
    if (E(30, 31)(a, b) || E(40, 41)(a, b)) {
      return (u) => -0.03 + [0, 1, 2, 3].reduce((s, k) => s + fingers[k] * finger(u, 0.5 + (k - 1.5) * 0.2, 0.062), 0);
    }
    const { cx, cy, r, neck } = HEAD;
    if (E(20, 21)(a, b))
      return (u) => {
        const x = rest(u)[0];
        return cy + Math.sqrt(Math.max(0, r * r - (x - cx) ** 2)) - 5;
      };
    if (E(21, 8)(a, b) || E(14, 20)(a, b)) {
      const left = E(21, 8)(a, b);
      return (u) => {
        const y = rest(u)[1];
        const half = Math.max(
          neck + 0.12 * smooth((y - 4.0) / 0.25) * 0,
          y > cy - r ? Math.sqrt(Math.max(0, r * r - (y - cy) ** 2)) : 0,
          neck,
        );
        const hx = left ? cx - half : cx + half;
        return left ? 1 - hx : hx - 2;
      };
    }
    if (E(52, 53)(a, b) || E(64, 65)(a, b)) return () => 0.06;
    if (E(1, 10)(a, b)) return () => -0.2;
    if (E(19, 14)(a, b) || E(8, 9)(a, b)) return () => 0.08;
    const side = inArm(a) && inArm(a) === inArm(b) ? inArm(a) : null;
    if (side) {
      const top = ARM[side].top.has(a) && ARM[side].top.has(b);
      return (u) => {
        const s = armS(side, rest(u));
        let e =
          -0.06 -
          0.1 * smooth(s / 2.5) +
          0.05 * bump(s, 1.3, 0.5) -
          0.05 * bump(s, 2.5, 0.25) +
          0.04 * bump(s, 3.4, 0.5) -
          0.13 * bump(s, 4.45, 0.2) +
          0.04 * bump(s, 4.85, 0.2);
        if (top) e += (pose === 'a' ? 0.3 : 0.36) * bump(s, 4.72, 0.085); // thumb
        return e;
      };
    }
    const [ra, rb] = [REST[a], REST[b]];
    // Outer sides (torso and legs, x = 0 or 3 at rest): waist, hips, thighs, knees, calves, ankles, toes.
    if (ra[0] === rb[0] && (ra[0] === 0 || ra[0] === 3)) {
      return (u) => {
        const y = rest(u)[1];
        if (y >= 0) return -0.34 * bump(y, 1.8, 0.7) + 0.06 * bump(y, 0.1, 0.5);
        const t = -y;
        return (
          0.06 * bump(y, 0.1, 0.5) -
          0.16 * smooth(t / 3.2) -
          0.05 * bump(t, 3, 0.25) +
          0.08 * bump(t, 4.2, 0.5) -
          0.12 * bump(t, 5.45, 0.25) +
          0.48 * bump(t, 5.84, 0.11)
        );
      };
    }
    // Inner sides of the legs (x = 1 or 2 at rest).
    if (ra[0] === rb[0] && (ra[0] === 1 || ra[0] === 2) && ra[1] <= 0 && rb[1] <= 0) {
      return (u) => {
        const t = -rest(u)[1];
        return -0.07 - 0.08 * smooth(t / 3) - 0.04 * bump(t, 3, 0.25) + 0.06 * bump(t, 4.2, 0.5) - 0.12 * bump(t, 5.45, 0.25);
      };
    }
    return () => 0;
  };
}

for (const [k, pose] of [
  [0, 'a'],
  [1, 'b'],
]) {
  const pts = detailedOutline(gym.keys[k], gloop, figureFeature(pose));
  const s = 40;
  writeFileSync(
    new URL(`figure-${pose}.svg`, here),
    svgFile(`Figure, pose ${pose.toUpperCase()} (fits key ${k} of gymnast-ab)`, pathData(pts, s, 2), pts, s),
  );
}

// ---------------------------------------------------------------- circle → vase

const COLS = 4;
const H = [0, 0.35, 1.2, 2.3, 3.4, 4.3, 5.0, 5.7];
const W = [0.85, 0.72, 1.45, 1.75, 1.35, 0.55, 0.5, 0.86];
const quads = [];
for (let j = 0; j + 1 < H.length; j++)
  for (let i = 0; i < COLS; i++) {
    const n = j * (COLS + 1) + i;
    quads.push([n, n + 1, n + COLS + 2, n + COLS + 1]);
  }
const R = 2,
  CY = 2.85;
const disk = [],
  vase = [];
for (let j = 0; j < H.length; j++)
  for (let i = 0; i <= COLS; i++) {
    const X = -1 + (2 * i) / COLS,
      Y = -1 + (2 * j) / (H.length - 1);
    disk.push([+(R * X * Math.sqrt(1 - (Y * Y) / 2)).toFixed(6), +(CY + R * Y * Math.sqrt(1 - (X * X) / 2)).toFixed(6)]);
    vase.push([+(W[j] * X).toFixed(6), H[j]]);
  }
writeFileSync(
  new URL('vase.json', here),
  `${JSON.stringify({
    format: 'actual-morph/problem',
    version: 1,
    quads,
    keys: [disk, vase],
    material: { young: 1, poisson: 0.3 },
    steps: 64,
  })}\n`,
);

// The vase's profile: a smooth curve through the mesh's side nodes plus a rim, a foot
// ring and two ridges on the shoulder.
function vaseHalf(y) {
  // Monotone cubic (Catmull-Rom) through (H, W).
  let j = 0;
  while (j + 2 < H.length && y > H[j + 1]) j++;
  const t = (y - H[j]) / (H[j + 1] - H[j]);
  const w0 = W[Math.max(0, j - 1)],
    w1 = W[j],
    w2 = W[j + 1],
    w3 = W[Math.min(H.length - 1, j + 2)];
  const m1 = (w2 - w0) / 2,
    m2 = (w3 - w1) / 2;
  const t2 = t * t,
    t3 = t2 * t;
  let w = (2 * t3 - 3 * t2 + 1) * w1 + (t3 - 2 * t2 + t) * m1 + (-2 * t3 + 3 * t2) * w2 + (t3 - t2) * m2;
  w += 0.05 * bump(y, 2.95, 0.06) + 0.05 * bump(y, 3.15, 0.06); // ridges
  w += 0.06 * bump(y, 5.55, 0.07); // rim bead
  w -= 0.05 * bump(y, 0.18, 0.07); // foot groove
  return w;
}
const prof = [];
const top = H[H.length - 1];
const NY = 160;
for (let k = 0; k <= NY; k++) {
  const y = (k / NY) * top;
  prof.push([vaseHalf(y), y]);
}
const right = prof;
const topArc = [];
for (let k = 1; k < 12; k++) {
  const x = W[W.length - 1] * (1 - (2 * k) / 12);
  topArc.push([x, top - 0.05 * Math.sin((Math.PI * k) / 12)]);
}
const left = prof
  .slice()
  .reverse()
  .map(([x, y]) => [-x, y]);
const bottom = [];
for (let k = 1; k < 12; k++) {
  const x = -W[0] + (2 * W[0] * k) / 12;
  bottom.push([x, 0.03 * Math.sin((Math.PI * k) / 12)]);
}
const vasePts = [...right, ...topArc, ...left, ...bottom];
{
  const s = 50;
  writeFileSync(new URL('vase.svg', here), svgFile('Vase silhouette (fits key B of vase.json)', pathData(vasePts, s, 1), vasePts, s));
  const circ = Array.from({ length: 8 }, (_, k) => [R * Math.cos(k), CY + R * Math.sin(k)]);
  const svg = `<?xml version="1.0" encoding="UTF-8"?>
<!-- A circle (fits key A of vase.json). Generated by web/demos/detail-gen.mjs. -->
<svg xmlns="http://www.w3.org/2000/svg" viewBox="-2.4 -5.3 4.8 4.8" width="240" height="240">
  <title>Circle</title>
  <g transform="translate(0 ${f3(-CY)})"><circle cx="0" cy="0" r="${R}" fill="#2b3a55"/></g>
</svg>
`;
  void circ;
  writeFileSync(new URL('vase-disk.svg', here), svg);
}
console.log('wrote figure-a.svg figure-b.svg vase.json vase.svg vase-disk.svg');
