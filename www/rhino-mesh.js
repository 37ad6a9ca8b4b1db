// Mesh geometry for the Rhino import (www/rhino.js), free of rhino3dm itself: welding points
// within a tolerance, a uniform grid over triangles for "how far is this point from F", and the
// tessellation of a parametric surface (a NURBS surface or an untrimmed brep face, given as
// pointAt / domain / getSpanVector) fine enough that its chord error, measured against the
// surface's own evaluation, stays under a target. Runs in the page and in Node.

/// Yields to the event loop every ~40 ms, so that meshing a large surface never holds its
/// thread for long (the page runs it in a worker; in Node it keeps timers and signals alive).
export function yielder() {
  let last = Date.now();
  return async () => {
    if (Date.now() - last < 40) return;
    await new Promise((r) => setTimeout(r, 0));
    last = Date.now();
  };
}

/// A number for integer cell coordinates (a hash: different cells may share it, so callers
/// compare the points themselves).
const cellKey = (a, b, c) => (Math.imul(a, 73856093) ^ Math.imul(b, 19349663) ^ Math.imul(c, 83492791)) & 0x3fffffff;

/// Welds points (flat [x,y,z,...] array) closer than `tol`: returns {points (flat, the first
/// point of each group), map (old index → new index)}. A hash table of cells (typed arrays:
/// a million points in well under a second).
export function weld(flat, tol) {
  const n = flat.length / 3;
  // Cells of twice the tolerance: a point's partners are in its own cell or the neighbour on
  // its nearer side, per axis (8 cells).
  const cell = 2 * (tol > 0 ? tol : 1e-12);
  let size = 1;
  while (size < 2 * n) size *= 2;
  const mask = size - 1;
  const head = new Int32Array(size).fill(-1); // slot → last output point hashed there
  const next = new Int32Array(n);              // output point → previous one in its slot
  const out = new Float64Array(3 * n);
  const map = new Int32Array(n);
  const tol2 = tol * tol;
  let m = 0;
  for (let i = 0; i < n; i++) {
    const x = flat[3 * i], y = flat[3 * i + 1], z = flat[3 * i + 2];
    const fx = x / cell, fy = y / cell, fz = z / cell;
    const cx = Math.floor(fx), cy = Math.floor(fy), cz = Math.floor(fz);
    const sx = fx - cx < 0.5 ? -1 : 1, sy = fy - cy < 0.5 ? -1 : 1, sz = fz - cz < 0.5 ? -1 : 1;
    let found = -1;
    for (let d = 0; d < 8 && found < 0; d++) {
      let j = head[cellKey(cx + (d & 1) * sx, cy + ((d >> 1) & 1) * sy, cz + (d >> 2) * sz) & mask];
      for (; j >= 0; j = next[j]) {
        const ex = out[3 * j] - x, ey = out[3 * j + 1] - y, ez = out[3 * j + 2] - z;
        if (ex * ex + ey * ey + ez * ez <= tol2) { found = j; break; }
      }
    }
    if (found < 0) {
      found = m++;
      out[3 * found] = x; out[3 * found + 1] = y; out[3 * found + 2] = z;
      const slot = cellKey(cx, cy, cz) & mask;
      next[found] = head[slot];
      head[slot] = found;
    }
    map[i] = found;
  }
  return { points: out.slice(0, 3 * m), map };
}

/// A mesh {vertices: flat array, triangles: flat array} welded within `tol`; triangles that
/// collapse (two corners welded into one) are dropped.
export function weldMesh(vertices, triangles, tol) {
  const { points, map } = weld(vertices, tol);
  const tris = [];
  for (let t = 0; t < triangles.length; t += 3) {
    const a = map[triangles[t]], b = map[triangles[t + 1]], c = map[triangles[t + 2]];
    if (a !== b && b !== c && a !== c) tris.push(a, b, c);
  }
  return { vertices: points, triangles: tris };
}

const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
export const norm = (a) => Math.hypot(a[0], a[1], a[2]);

/// The closest point to p on triangle (a, b, c) (Ericson, Real-Time Collision Detection 5.1.5).
function closestOnTriangle(p, a, b, c) {
  const ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const bp = sub(p, b), d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) { const v = d1 / (d1 - d3); return [a[0] + v * ab[0], a[1] + v * ab[1], a[2] + v * ab[2]]; }
  const cp = sub(p, c), d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) { const w = d2 / (d2 - d6); return [a[0] + w * ac[0], a[1] + w * ac[1], a[2] + w * ac[2]]; }
  const va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const w = (d4 - d3) / (d4 - d3 + (d5 - d6));
    return [b[0] + w * (c[0] - b[0]), b[1] + w * (c[1] - b[1]), b[2] + w * (c[2] - b[2])];
  }
  const den = 1 / (va + vb + vc), v = vb * den, w = vc * den;
  return [a[0] + ab[0] * v + ac[0] * w, a[1] + ab[1] * v + ac[1] * w, a[2] + ab[2] * v + ac[2] * w];
}

/// A uniform grid over a triangle mesh answering "the nearest triangle within `reach`".
export class TriangleGrid {
  constructor(vertices, triangles, reach) {
    this.v = vertices;
    this.t = triangles;
    let lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < vertices.length; i += 3) for (let k = 0; k < 3; k++) {
      lo[k] = Math.min(lo[k], vertices[i + k]); hi[k] = Math.max(hi[k], vertices[i + k]);
    }
    const diag = Math.max(norm(sub(hi, lo)), 1e-9);
    // About 64 cells along the largest side, and no cell smaller than the reach.
    this.cell = Math.max(reach, diag / 64);
    this.lo = lo;
    this.cells = new Map();
    for (let t = 0; t < triangles.length; t += 3) {
      const [a, b] = this.bounds(t);
      const ca = a.map((x, k) => Math.floor((x - lo[k]) / this.cell)), cb = b.map((x, k) => Math.floor((x - lo[k]) / this.cell));
      for (let x = ca[0]; x <= cb[0]; x++) for (let y = ca[1]; y <= cb[1]; y++) for (let z = ca[2]; z <= cb[2]; z++) {
        const k = cellKey(x, y, z);
        const list = this.cells.get(k);
        if (list) list.push(t / 3); else this.cells.set(k, [t / 3]);
      }
    }
  }

  corner(t, j) {
    const i = 3 * this.t[3 * t + j];
    return [this.v[i], this.v[i + 1], this.v[i + 2]];
  }

  bounds(t3) {
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (let j = 0; j < 3; j++) {
      const i = 3 * this.t[t3 + j];
      for (let k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], this.v[i + k]); hi[k] = Math.max(hi[k], this.v[i + k]); }
    }
    return [lo, hi];
  }

  /// The triangle's unit normal (counter-clockwise front side).
  normal(t) {
    const a = this.corner(t, 0), n = cross(sub(this.corner(t, 1), a), sub(this.corner(t, 2), a));
    const l = norm(n) || 1;
    return n.map((x) => x / l);
  }

  /// {distance, triangle} of the nearest triangle within `reach` of p, or null.
  nearest(p, reach) {
    const c0 = p.map((x, k) => Math.floor((x - reach - this.lo[k]) / this.cell));
    const c1 = p.map((x, k) => Math.floor((x + reach - this.lo[k]) / this.cell));
    let best = null;
    const seen = new Set();
    for (let x = c0[0]; x <= c1[0]; x++) for (let y = c0[1]; y <= c1[1]; y++) for (let z = c0[2]; z <= c1[2]; z++) {
      for (const t of this.cells.get(cellKey(x, y, z)) ?? []) {
        if (seen.has(t)) continue;
        seen.add(t);
        const d = norm(sub(p, closestOnTriangle(p, this.corner(t, 0), this.corner(t, 1), this.corner(t, 2))));
        if (d <= reach && (!best || d < best.distance)) best = { distance: d, triangle: t };
      }
    }
    return best;
  }
}

/// Sorted distinct values, with every gap split so that no interval is wider than `maxStep`.
function breakpoints(values, lo, hi) {
  const s = [...new Set([lo, ...values.filter((x) => x > lo && x < hi), hi])].sort((a, b) => a - b);
  // Each span in two at least: a quadratic span (a circular arc of 90°) is far from its chord.
  const out = [];
  for (let i = 0; i + 1 < s.length; i++) out.push(s[i], (s[i] + s[i + 1]) / 2);
  out.push(s[s.length - 1]);
  return out;
}

/// Distance from P(mid) to the midpoint of P(a) and P(b) (flat arrays, indices of points).
function midGap(m, mi, g, ai, bi) {
  return Math.hypot(m[mi] - (g[ai] + g[bi]) / 2, m[mi + 1] - (g[ai + 1] + g[bi + 1]) / 2, m[mi + 2] - (g[ai + 2] + g[bi + 2]) / 2);
}

/// Meshes surface `s` ({pointAt(u, v), domain(dir), getSpanVector(dir)}) on a tensor grid of
/// parameters refined until the chord error is at most `target`: the mesh's point at each edge
/// midpoint, diagonal midpoint and triangle centroid (parameter space) is compared with the
/// surface evaluated there. `maxTriangles` bounds the mesh; over it, `onTooMany(count)` is
/// thrown (the count the last pass needed at least). Returns {vertices, triangles (flat,
/// counter-clockwise about du × dv, flipped with `reversed`), chordError (the largest measured),
/// samples (points measured)}.
export async function tessellate(s, { target, maxTriangles, reversed = false, onTooMany }) {
  const tick = yielder();
  const [u0, u1] = s.domain(0), [v0, v1] = s.domain(1);
  let us = breakpoints(s.getSpanVector(0), u0, u1);
  let vs = breakpoints(s.getSpanVector(1), v0, v1);
  const evalGrid = async (a, b) => {
    const out = new Float64Array(a.length * b.length * 3);
    for (let i = 0; i < a.length; i++) {
      for (let j = 0; j < b.length; j++) out.set(s.pointAt(a[i], b[j]), 3 * (i * b.length + j));
      await tick();
    }
    return out;
  };
  const mids = (a) => a.slice(1).map((x, i) => (a[i] + x) / 2);
  for (let pass = 0; ; pass++) {
    const cells = (us.length - 1) * (vs.length - 1);
    if (2 * cells > maxTriangles) throw onTooMany(2 * cells);
    const um = mids(us), vm = mids(vs), nu = us.length, nv = vs.length;
    const G = await evalGrid(us, vs), MU = await evalGrid(um, vs), MV = await evalGrid(us, vm), C = await evalGrid(um, vm);
    const errU = new Float64Array(nu - 1), errV = new Float64Array(nv - 1);
    let worst = 0;
    for (let i = 0; i + 1 < nu; i++) {
      for (let j = 0; j + 1 < nv; j++) {
        const g = (a, b) => 3 * (a * nv + b);
        // u edges (at v_j and v_j+1), v edges (at u_i, u_i+1), the diagonal (i,j)-(i+1,j+1).
        const eu = Math.max(midGap(MU, 3 * (i * nv + j), G, g(i, j), g(i + 1, j)), midGap(MU, 3 * (i * nv + j + 1), G, g(i, j + 1), g(i + 1, j + 1)));
        const ev = Math.max(midGap(MV, 3 * (i * (nv - 1) + j), G, g(i, j), g(i, j + 1)), midGap(MV, 3 * ((i + 1) * (nv - 1) + j), G, g(i + 1, j), g(i + 1, j + 1)));
        const ed = midGap(C, 3 * (i * (nv - 1) + j), G, g(i, j), g(i + 1, j + 1));
        // The diagonal's error is the u and v bending plus the twist: it refines the
        // direction(s) that bend, or both where only the twist is left.
        const du = eu >= 0.25 * ed, dv = ev >= 0.25 * ed;
        errU[i] = Math.max(errU[i], eu, du || !dv ? ed : 0);
        errV[j] = Math.max(errV[j], ev, dv || !du ? ed : 0);
        worst = Math.max(worst, eu, ev, ed);
      }
    }
    const split = (list, err) => {
      const out = [list[0]];
      let changed = false;
      for (let i = 0; i + 1 < list.length; i++) {
        // Chord error falls with the square of the step: split into k parts to reach 80% of it.
        const k = err[i] > target ? Math.min(4096, Math.ceil(Math.sqrt(err[i] / (0.8 * target)))) : 1;
        if (k > 1) changed = true;
        for (let q = 1; q < k; q++) out.push(list[i] + (list[i + 1] - list[i]) * q / k);
        out.push(list[i + 1]);
      }
      return changed ? out : null;
    };
    const nus = split(us, errU), nvs = split(vs, errV);
    if (nus || nvs) {
      if (pass > 12) throw new Error(`the surface's chord error does not fall below ${target} (${worst} after ${pass} refinements)`);
      us = nus ?? us;
      vs = nvs ?? vs;
      continue;
    }
    // Converged: the triangles, and their centroids measured too.
    const tris = [];
    let chordError = worst, samples = 5 * cells;
    for (let i = 0; i + 1 < nu; i++) {
      for (let j = 0; j + 1 < nv; j++) {
        const a = i * nv + j, b = (i + 1) * nv + j, c = (i + 1) * nv + j + 1, d = i * nv + j + 1;
        if (reversed) tris.push(a, c, b, a, d, c); else tris.push(a, b, c, a, c, d);
        for (const [w, x, y] of [[a, b, c], [a, c, d]]) {
          const cu = (us[Math.floor(w / nv)] + us[Math.floor(x / nv)] + us[Math.floor(y / nv)]) / 3;
          const cv = (vs[w % nv] + vs[x % nv] + vs[y % nv]) / 3;
          const p = s.pointAt(cu, cv);
          const e = Math.hypot(p[0] - (G[3 * w] + G[3 * x] + G[3 * y]) / 3, p[1] - (G[3 * w + 1] + G[3 * x + 1] + G[3 * y + 1]) / 3,
            p[2] - (G[3 * w + 2] + G[3 * x + 2] + G[3 * y + 2]) / 3);
          chordError = Math.max(chordError, e);
          samples++;
        }
      }
      await tick();
    }
    if (chordError > target) {
      // A centroid off by more than the edges: refine everything once more.
      us = split(us, new Float64Array(nu - 1).fill(target * 1.6)) ?? us;
      vs = split(vs, new Float64Array(nv - 1).fill(target * 1.6)) ?? vs;
      continue;
    }
    return { vertices: Array.from(G), triangles: tris, chordError, samples, grid: [nu, nv] };
  }
}
