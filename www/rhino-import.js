// A `.3dm` model → a Paneling project (SPEC sections 1 and 10), given the started rhino3dm
// module: the reference surface from the `surface` layer (meshes joined, NURBS surfaces,
// extrusions and untrimmed brep faces meshed to the chord error the thresholds ask for), the
// layout from `layout` (a mesh, or closed polylines with corners welded within the model's
// absolute tolerance), `sharp` polylines → sharp layout edges, `paths` → importance paths,
// `occluders` meshes; without those layers, the mesh with more faces is the surface and another
// the layout. Every error names the file and the object (its layer, index and id).
import { weld, weldMesh, TriangleGrid, tessellate, norm } from './rhino-mesh.js';

const ROLES = ['surface', 'layout', 'sharp', 'paths', 'occluders'];
/// src/problem.rs MAX_TRIANGLES and MAX_SEGMENTS.
export const MAX_TRIANGLES = 5_000_000;
export const MAX_SEGMENTS = 50_000;
const DEFAULTS = { kink_deg: 1, divergence_mm: 3, deviation_mm: 50 };
/// Metres per unit of the Rhino unit systems we read; mm, cm and m are kept, the others are
/// converted to mm (units below 1 m) or m.
const METRES = {
  Angstroms: 1e-10, Nanometers: 1e-9, Microns: 1e-6, Millimeters: 1e-3, Centimeters: 1e-2, Decimeters: 0.1,
  Meters: 1, Dekameters: 10, Hectometers: 100, Kilometers: 1000, Microinches: 2.54e-8, Mils: 2.54e-5,
  Inches: 0.0254, Feet: 0.3048, Yards: 0.9144, Miles: 1609.344,
};
const KEPT = { Millimeters: 'mm', Centimeters: 'cm', Meters: 'm' };
const MM = { mm: 1, cm: 10, m: 1000 };

const fmt = (x) => Number(x.toPrecision(3)).toString();
const pt = (p) => `(${p.map((x) => fmt(x)).join(', ')})`;

/// The object's name in messages: `layer "layout", object 4 (PolylineCurve, id …)`.
function where(o) {
  return `layer "${o.layer}", object ${o.index} (${o.kind}, id ${o.id})`;
}

function kindOf(rh, g) {
  if (g instanceof rh.Mesh) return 'mesh';
  if (g instanceof rh.Brep) return 'brep';
  if (g instanceof rh.Extrusion) return 'extrusion';
  if (g instanceof rh.Surface) return 'surface';
  if (g instanceof rh.Curve) return 'curve';
  return 'other';
}

/// A mesh's vertices (flat, double precision) and its faces (triangles and quads), or with
/// `triangles`, its triangles flat (quads split along a–c).
function meshData(g, { triangles = false } = {}) {
  const pts = g.vertices().toPoint3dArray();
  const vertices = new Float64Array(pts.length * 3);
  pts.forEach((p, i) => { vertices[3 * i] = p[0]; vertices[3 * i + 1] = p[1]; vertices[3 * i + 2] = p[2]; });
  const faces = [], tris = [];
  const fl = g.faces();
  for (let i = 0; i < fl.count; i++) {
    const [a, b, c, d] = fl.get(i);
    if (!triangles) faces.push(c === d ? [a, b, c] : [a, b, c, d]);
    else if (c === d) tris.push(a, b, c);
    else tris.push(a, b, c, a, c, d);
  }
  return triangles ? { vertices, triangles: tris } : { vertices, faces };
}

/// A curve's polyline points, or null when it is not a polyline.
function polylineOf(g) {
  if (!g.isPolyline()) return null;
  const pl = g.tryGetPolyline();
  const out = [];
  for (let i = 0; i < pl.count; i++) out.push(pl.get(i));
  return out;
}

export async function readModel(rh, file, bytes, options = {}) {
  const doc = rh.File3dm.fromByteArray(bytes);
  if (!doc) throw new Error(`${file}: not a Rhino .3dm file, or a damaged or truncated one (rhino3dm cannot read it)`);
  try {
    return await read(rh, doc, file, options);
  } finally {
    doc.delete();
  }
}

async function read(rh, doc, file, options) {
  const t = { ...DEFAULTS };
  for (const k of Object.keys(DEFAULTS)) if (Number(options[k]) > 0) t[k] = Number(options[k]);
  // Units.
  const settings = doc.settings();
  const uv = settings.modelUnitSystem.value;
  const unitName = Object.keys(rh.UnitSystem).find((k) => rh.UnitSystem[k]?.value === uv) ?? `unit system ${uv}`;
  let units = KEPT[unitName], scale = 1;
  if (!units) {
    const m = METRES[unitName];
    if (!m) throw new Error(`${file}: the model's units are ${unitName}: use millimetres, centimetres or metres (Rhino: File › Properties › Units)`);
    units = m < 1 ? 'mm' : 'm';
    scale = m / (MM[units] / 1000);
  }
  const fileMm = MM[units] / scale; // millimetres per file unit
  const tol = Math.max(settings.modelAbsoluteTolerance > 0 ? settings.modelAbsoluteTolerance : 0.001 / fileMm, 1e-12);
  const notes = [];
  if (scale !== 1) notes.push(`converted from ${unitName} to ${units}`);

  // Objects by role.
  const layers = new Map();
  for (let i = 0; i < doc.layers().count; i++) {
    const l = doc.layers().get(i);
    layers.set(l.index, { name: l.name, path: l.fullPath || l.name });
  }
  const objects = [];
  const table = doc.objects();
  for (let i = 0; i < table.count; i++) {
    const fo = table.get(i);
    const g = fo.geometry(), a = fo.attributes();
    const layer = layers.get(a.layerIndex) ?? { name: '', path: `#${a.layerIndex}` };
    objects.push({ index: i, id: a.id, g, kind: g.constructor?.name ?? 'object', type: kindOf(rh, g), layer: layer.path, role: ROLES.find((r) => r === layer.name.toLowerCase()) ?? null });
  }
  try {
    return await fromObjects(rh, file, objects, { t, units, unitName, scale, fileMm, tol, notes, options });
  } finally {
    // rhino3dm's objects live in its wasm heap until deleted.
    for (const o of objects) o.g.delete();
  }
}

async function fromObjects(rh, file, objects, { t, units, unitName, scale, fileMm, tol, notes, options }) {
  const on = (role) => objects.filter((o) => o.role === role);
  let surfaceObjs, layoutObjs, taken = null;
  if (objects.some((o) => o.role)) {
    surfaceObjs = on('surface');
    layoutObjs = on('layout');
    if (!surfaceObjs.length) throw new Error(`${file}: the layer "surface" holds no mesh or surface (put the reference surface there)`);
    if (!layoutObjs.length) throw new Error(`${file}: the layer "layout" holds nothing (put the panel layout there: a mesh, or closed polylines)`);
  } else {
    ({ surfaceObjs, layoutObjs, taken } = fallback(file, objects));
  }

  // The reference surface.
  const target = 0.05 * Math.min(t.divergence_mm, t.deviation_mm) / fileMm;
  const surf = await surfaceOf(rh, file, surfaceObjs, { target, tol, targetLabel: `${fmt(target * fileMm)} mm` });
  const dev = t.deviation_mm / fileMm;
  const grid = new TriangleGrid(surf.vertices, surf.triangles, dev);

  // The layout.
  const layout = layoutOf(file, layoutObjs, tol);
  if (layout.faces.length > MAX_SEGMENTS) throw new Error(`${file}: the layout has ${layout.faces.length} faces, over the limit of ${MAX_SEGMENTS} segments`);
  orientAndCheck(file, layout, grid, dev, t.deviation_mm);

  const sharp = sharpEdges(file, on('sharp'), layout, tol);
  const paths = on('paths').map((o) => {
    const p = o.type === 'curve' ? polylineOf(o.g) : null;
    if (!p) throw new Error(`${file}: ${where(o)}: the layer "paths" holds polylines (the walking paths), not a ${o.type === 'curve' ? 'curve that is not a polyline' : o.kind}`);
    return p;
  });
  const occluders = on('occluders').map((o) => {
    if (o.type !== 'mesh') throw new Error(`${file}: ${where(o)}: the layer "occluders" holds meshes, not a ${o.kind}`);
    return meshData(o.g, { triangles: true });
  });

  const triples = (flat) => Array.from({ length: flat.length / 3 }, (_, i) => [flat[3 * i] * scale, flat[3 * i + 1] * scale, flat[3 * i + 2] * scale]);
  const tris = (flat) => Array.from({ length: flat.length / 3 }, (_, i) => [flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]]);
  const project = {
    format: 'paneling-project', version: 1, units,
    surface: { vertices: triples(surf.vertices), triangles: tris(surf.triangles) },
    layout: { vertices: triples(layout.vertices), faces: layout.faces, sharp_edges: sharp },
    thresholds: t,
  };
  for (const k of ['costs', 'types', 'sharp_auto_deg', 'seed']) if (options[k] !== undefined) project[k] = options[k];
  if (paths.length) {
    project.importance = { paths: paths.map((p) => p.map((q) => q.map((x) => x * scale))), occluders: occluders.map((m) => ({ vertices: triples(m.vertices), triangles: tris(m.triangles) })) };
  } else if (occluders.length) {
    notes.push(`the ${occluders.length} occluder mesh(es) are not used: no paths`);
  }

  // What the page says.
  const parts = [`${file} (${units}${scale !== 1 ? `, converted from ${unitName}` : ''})`];
  if (taken) parts.push(taken);
  parts.push(`surface: ${surf.describe}, ${surf.triangles.length / 3} triangles`);
  if (surf.meshed) {
    const e = surf.chordError * fileMm;
    parts.push(`NURBS meshed to a chord error of ${fmt(e)} mm measured at ${surf.samples} points (target ${fmt(target * fileMm)} mm: 5% of min(divergence ${t.divergence_mm} mm, deviation ${t.deviation_mm} mm))`);
  }
  parts.push(`layout: ${layout.describe}, ${layout.faces.length} faces`);
  if (sharp.length) parts.push(`${sharp.length} sharp edges`);
  if (paths.length) parts.push(`${paths.length} importance path(s), ${occluders.length} occluder(s)`);
  const message = [...parts, ...notes.filter((n) => !n.startsWith('converted'))].join('; ');
  return {
    project, message,
    details: { units, unitName, scale, tolerance: tol, chordErrorMm: surf.meshed ? surf.chordError * fileMm : null, targetMm: target * fileMm, samples: surf.samples ?? 0, triangles: surf.triangles.length / 3, meshedObjects: surf.meshed, taken },
  };
}

/// Roles without role layers: the mesh with more faces is the surface, the next one the layout;
/// or surfaces/breps (or one mesh) with closed polylines as the layout.
function fallback(file, objects) {
  const faceCount = (o) => o.g.faces().count;
  const meshes = objects.filter((o) => o.type === 'mesh').sort((a, b) => faceCount(b) - faceCount(a));
  const nurbs = objects.filter((o) => ['surface', 'brep', 'extrusion'].includes(o.type));
  const closed = objects.filter((o) => o.type === 'curve' && o.g.isClosed && o.g.isPolyline());
  const say = (o) => `${o.type} ${o.index} on layer "${o.layer}"${o.type === 'mesh' ? ` (${faceCount(o)} faces)` : ''}`;
  const head = `no layers named surface or layout: took`;
  if (meshes.length >= 2) {
    const rest = meshes.length > 2 ? ` (${meshes.length - 2} smaller mesh(es) not used)` : '';
    return { surfaceObjs: [meshes[0]], layoutObjs: [meshes[1]], taken: `${head} ${say(meshes[0])} as the surface (it has more faces) and ${say(meshes[1])} as the layout${rest}` };
  }
  const srf = meshes.length ? meshes : nurbs;
  if (srf.length && closed.length) {
    return { surfaceObjs: srf, layoutObjs: closed, taken: `${head} ${srf.map(say).join(', ')} as the surface and the ${closed.length} closed polyline(s) as the layout` };
  }
  throw new Error(`${file}: no layers named "surface" and "layout", and not two meshes (or a surface and closed polylines) to take instead: found ${meshes.length} mesh(es), ${nurbs.length} NURBS surface(s) or brep(s), ${closed.length} closed polyline(s). Put the reference surface on a layer named "surface" and the panel layout on one named "layout"`);
}

/// The surface objects joined into one welded triangle mesh.
async function surfaceOf(rh, file, objs, { target, tol, targetLabel }) {
  const parts = [];
  let meshed = 0, chordError = 0, samples = 0, meshes = 0, nv = 0, nt = 0;
  const add = (vertices, triangles) => { parts.push([vertices, triangles, nv]); nv += vertices.length / 3; nt += triangles.length / 3; };
  for (const o of objs) {
    if (o.type === 'mesh') {
      const m = meshData(o.g, { triangles: true });
      if (!m.triangles.length) throw new Error(`${file}: ${where(o)}: the mesh has no faces`);
      add(m.vertices, m.triangles);
      meshes++;
    } else if (['surface', 'brep', 'extrusion'].includes(o.type)) {
      const faces = [];
      if (o.type === 'surface') faces.push({ s: o.g, reversed: false, label: '' });
      else {
        const brep = o.type === 'extrusion' ? o.g.toBrep(true) : o.g;
        for (let i = 0; i < brep.faces().count; i++) {
          const f = brep.faces().get(i);
          const alone = f.duplicateFace(false);
          const trimmed = !alone.isSurface;
          alone.delete();
          if (trimmed) {
            throw new Error(`${file}: ${where(o)}: face ${i} is trimmed; only untrimmed surfaces are meshed here (mesh it in Rhino, _Mesh, and put the mesh on the layer instead)`);
          }
          faces.push({ s: f, reversed: f.orientationIsReversed, label: ` face ${i}` });
        }
      }
      for (const f of faces) {
        const left = MAX_TRIANGLES - nt;
        const r = await tessellate(f.s, {
          target, maxTriangles: left, reversed: f.reversed,
          onTooMany: (n) => new Error(`${file}: ${where(o)}${f.label}: meshing it to a chord error of ${targetLabel} needs at least ${n} triangles, over the limit of ${MAX_TRIANGLES} (${left} left for it): raise the divergence threshold or the deviation margin, or mesh it in Rhino and put the mesh on the layer`),
        });
        add(r.vertices, r.triangles);
        chordError = Math.max(chordError, r.chordError);
        samples += r.samples;
        meshed++;
      }
    } else {
      throw new Error(`${file}: ${where(o)}: the surface is made of meshes, NURBS surfaces, extrusions or breps, not a ${o.kind}`);
    }
    if (nt > MAX_TRIANGLES) throw new Error(`${file}: ${where(o)}: the surface has ${nt} triangles so far, over the limit of ${MAX_TRIANGLES}`);
  }
  const V = new Float64Array(3 * nv), T = new Int32Array(3 * nt);
  let at = 0;
  for (const [vertices, triangles, base] of parts) {
    V.set(vertices, 3 * base);
    for (let k = 0; k < triangles.length; k++) T[at++] = triangles[k] + base;
  }
  const w = weldMesh(V, T, tol);
  if (!w.triangles.length) throw new Error(`${file}: the surface (${objs.map(where).join('; ')}) has no triangle of non-zero size`);
  const describe = [meshes && `${meshes} mesh(es) joined`, meshed && `${meshed} NURBS face(s)`].filter(Boolean).join(' and ') + ` on layer "${objs[0].layer}"`;
  return { ...w, meshed, chordError, samples, describe };
}

/// The layout's corners (welded within `tol`) and faces, each face remembering its object.
function layoutOf(file, objs, tol) {
  const pts = [], faces = [];
  let polylines = 0, meshes = 0;
  for (const o of objs) {
    if (o.type === 'mesh') {
      const m = meshData(o.g);
      const base = pts.length / 3;
      for (const x of m.vertices) pts.push(x);
      m.faces.forEach((f, k) => faces.push({ idx: f.map((i) => i + base), o, what: `face ${k}` }));
      meshes++;
    } else if (o.type === 'curve') {
      const p = polylineOf(o.g);
      if (!p) throw new Error(`${file}: ${where(o)}: a curve that is not a polyline; the layout is a mesh or closed polylines (Rhino: _Convert to polylines)`);
      const closed = o.g.isClosed || norm(p[0].map((x, k) => x - p[p.length - 1][k])) <= tol;
      if (!closed) throw new Error(`${file}: ${where(o)}: the polyline is open (from ${pt(p[0])} to ${pt(p[p.length - 1])}); each layout polyline closes around one panel`);
      const q = p.slice(0, -1);
      const base = pts.length / 3;
      for (const c of q) pts.push(c[0], c[1], c[2]);
      faces.push({ idx: q.map((_, i) => base + i), o, what: 'polyline' });
      polylines++;
    } else {
      throw new Error(`${file}: ${where(o)}: the layout is a mesh or closed polylines, not a ${o.kind}`);
    }
  }
  const { points, map } = weld(pts, tol);
  const out = [];
  const owner = [];
  const edges = new Map();
  for (const f of faces) {
    const idx = [];
    for (const i of f.idx.map((i) => map[i])) if (idx[idx.length - 1] !== i) idx.push(i);
    while (idx.length > 1 && idx[0] === idx[idx.length - 1]) idx.pop();
    const name = `${where(f.o)}${f.what === 'polyline' ? '' : ` ${f.what}`}`;
    if (new Set(idx).size < 3) throw new Error(`${file}: ${name}: a layout face needs three distinct corners (corners closer than the absolute tolerance ${tol} are one)`);
    if (new Set(idx).size !== idx.length) throw new Error(`${file}: ${name}: the polygon passes through one corner twice`);
    // Newell's normal: zero for a zero-area face.
    const n = [0, 0, 0];
    for (let k = 0; k < idx.length; k++) {
      const a = idx[k] * 3, b = idx[(k + 1) % idx.length] * 3;
      n[0] += (points[a + 1] - points[b + 1]) * (points[a + 2] + points[b + 2]);
      n[1] += (points[a + 2] - points[b + 2]) * (points[a] + points[b]);
      n[2] += (points[a] - points[b]) * (points[a + 1] + points[b + 1]);
    }
    if (norm(n) / 2 <= tol * tol) throw new Error(`${file}: ${name}: the face has zero area`);
    for (let k = 0; k < idx.length; k++) {
      const a = idx[k], b = idx[(k + 1) % idx.length];
      const key = a < b ? `${a},${b}` : `${b},${a}`;
      const list = edges.get(key) ?? [];
      list.push(out.length);
      edges.set(key, list);
      if (list.length > 2) {
        throw new Error(`${file}: the layout edge from ${pt(points.slice(a * 3, a * 3 + 3))} to ${pt(points.slice(b * 3, b * 3 + 3))} is shared by more than two faces (${list.map((j) => owner[j] ?? name).join('; ')})`);
      }
    }
    out.push(idx);
    owner.push(name);
    f.normal = n;
  }
  const describe = [polylines && `${polylines} closed polyline(s)`, meshes && `${meshes} mesh(es)`].filter(Boolean).join(' and ') + ` on layer "${objs[0].layer}"`;
  return { vertices: points, faces: out, owner, normals: faces.map((f) => f.normal), edges, describe };
}

/// Every layout corner within the deviation margin of F (else an error naming the object), and
/// each face turned to face F's front side.
function orientAndCheck(file, layout, grid, dev, devMm) {
  const near = [];
  for (let i = 0; i < layout.vertices.length / 3; i++) near.push(grid.nearest(layout.vertices.slice(3 * i, 3 * i + 3), dev));
  layout.faces.forEach((f, k) => {
    let s = 0;
    for (const i of f) {
      if (!near[i]) {
        throw new Error(`${file}: ${layout.owner[k]}: the corner ${pt(layout.vertices.slice(3 * i, 3 * i + 3))} is not on the surface (farther than the ${devMm} mm deviation margin)`);
      }
      const tn = grid.normal(near[i].triangle);
      const n = layout.normals[k];
      s += tn[0] * n[0] + tn[1] * n[1] + tn[2] * n[2];
    }
    if (s < 0) f.reverse();
  });
}

/// Sharp polylines → layout edges [i, j]: each point a layout corner (within `tol`), each
/// segment along layout edges.
function sharpEdges(file, objs, layout, tol) {
  const V = layout.vertices;
  const nbr = new Map();
  for (const key of layout.edges.keys()) {
    const [a, b] = key.split(',').map(Number);
    (nbr.get(a) ?? nbr.set(a, []).get(a)).push(b);
    (nbr.get(b) ?? nbr.set(b, []).get(b)).push(a);
  }
  const P = (i) => [V[3 * i], V[3 * i + 1], V[3 * i + 2]];
  const dist = (a, b) => norm([a[0] - b[0], a[1] - b[1], a[2] - b[2]]);
  const corner = (p) => {
    let best = -1, bd = Infinity;
    for (let i = 0; i < V.length / 3; i++) { const d = dist(p, P(i)); if (d < bd) { bd = d; best = i; } }
    return { i: bd <= tol ? best : -1, d: bd };
  };
  const offSegment = (p, a, b) => {
    const ab = b.map((x, k) => x - a[k]), l2 = ab[0] ** 2 + ab[1] ** 2 + ab[2] ** 2;
    const t = Math.max(0, Math.min(1, ((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1] + (p[2] - a[2]) * ab[2]) / (l2 || 1)));
    return dist(p, a.map((x, k) => x + t * ab[k]));
  };
  const out = new Map();
  for (const o of objs) {
    const p = o.type === 'curve' ? polylineOf(o.g) : null;
    if (!p) throw new Error(`${file}: ${where(o)}: the layer "sharp" holds polylines along layout edges, not a ${o.type === 'curve' ? 'curve that is not a polyline' : o.kind}`);
    const ids = p.map((q, k) => {
      const c = corner(q);
      if (c.i < 0) throw new Error(`${file}: ${where(o)}: point ${k} ${pt(q)} is not a layout corner (the nearest is ${fmt(c.d)} away, over the absolute tolerance ${tol})`);
      return c.i;
    });
    for (let k = 0; k + 1 < ids.length; k++) {
      // Walk from one corner to the next along the layout edges on the segment between them.
      let cur = ids[k];
      const goal = ids[k + 1], A = P(cur), B = P(goal);
      while (cur !== goal) {
        let next = -1, nd = dist(P(cur), B);
        for (const n of nbr.get(cur) ?? []) {
          const d = dist(P(n), B);
          if (d < nd && offSegment(P(n), A, B) <= tol) { nd = d; next = n; }
        }
        if (next < 0) throw new Error(`${file}: ${where(o)}: the segment from ${pt(A)} to ${pt(B)} does not run along layout edges`);
        out.set(cur < next ? `${cur},${next}` : `${next},${cur}`, [cur, next]);
        cur = next;
      }
    }
  }
  return [...out.values()];
}
