// A paneling → a `.3dm` (SPEC section 10), given the started rhino3dm module, the report
// (section 6) and the solver's panels OBJ (its panel meshes, every vertex on the panel's mold
// surface: the exact panels, not a re-triangulation). Layers: `Paneling::<type>` per mold type
// (the page's type colours, www/colors.js) holding each panel as a mesh, `Paneling::seams` and
// `Paneling::sharp seams` (each seam's curve points as a polyline), `Paneling::molds` (each mold's
// extent, a box in mold coordinates placed in the world by the rigid motion of the mold's first
// panel, so it surrounds that panel). Every panel carries the user strings panel, mold, type,
// cost, max_kink_deg, max_divergence_mm, max_deviation_mm (and segment, area_m2).
import { TYPE_COLORS, TYPE_ORDER, typeColor } from './colors.js';

const UNITS = { mm: 'Millimeters', cm: 'Centimeters', m: 'Meters' };

/// The panels OBJ → Map(panel id → {positions: [[x,y,z]], triangles: [[a,b,c]]}).
export function parsePanelsObj(text) {
  const panels = new Map();
  const all = [];
  let cur = null, mold = null;
  for (const line of text.split('\n')) {
    const c = /^# mold (\d+) (\S+)/.exec(line);
    if (c) mold = { mold: Number(c[1]), type: c[2] };
    else if (line.startsWith('v ')) {
      const [, x, y, z] = line.trim().split(/\s+/);
      all.push([Number(x), Number(y), Number(z)]);
    } else if (line.startsWith('o ')) {
      const m = /^o panel_(\d+)/.exec(line.trim());
      if (!m) throw new Error(`panels OBJ: unexpected object line ${JSON.stringify(line.trim())}`);
      cur = { first: all.length, positions: null, triangles: [], ...mold };
      mold = null;
      panels.set(Number(m[1]), cur);
    } else if (line.startsWith('f ')) {
      if (!cur) throw new Error('panels OBJ: a face before the first `o panel_<id>`');
      cur.triangles.push(line.trim().split(/\s+/).slice(1).map((s) => Number(s.split('/')[0]) - 1 - cur.first));
    }
  }
  const ids = [...panels.keys()];
  ids.forEach((id, k) => {
    const p = panels.get(id);
    const end = k + 1 < ids.length ? panels.get(ids[k + 1]).first : all.length;
    p.positions = all.slice(p.first, end);
  });
  return panels;
}

const rgb = (c) => ({ r: Math.round(c[0] * 255), g: Math.round(c[1] * 255), b: Math.round(c[2] * 255), a: 255 });

/// A mold's extent box corners mapped by rotation R (row-major) and translation t; its faces
/// as quads, leaving out the sides of zero area (a plane mold's extent is flat: one quad).
function boxMesh(rh, lo, hi, R, t) {
  const m = new rh.Mesh();
  m.vertices().useDoublePrecisionVertices = true;
  const world = (p) => [0, 1, 2].map((i) => R[i][0] * p[0] + R[i][1] * p[1] + R[i][2] * p[2] + t[i]);
  const corner = (x, y, z) => world([x ? hi[0] : lo[0], y ? hi[1] : lo[1], z ? hi[2] : lo[2]]);
  const size = [0, 1, 2].map((k) => hi[k] - lo[k]);
  const eps = 1e-12 * Math.max(1, ...size.map(Math.abs));
  for (let axis = 0; axis < 3; axis++) {
    const [u, v] = [0, 1, 2].filter((k) => k !== axis);
    if (size[u] <= eps || size[v] <= eps) continue;
    for (const side of size[axis] <= eps ? [0] : [0, 1]) {
      const q = [[0, 0], [1, 0], [1, 1], [0, 1]].map(([a, b]) => {
        const c = [0, 0, 0];
        c[axis] = side; c[u] = a; c[v] = b;
        return corner(...c);
      });
      const base = m.vertices().count;
      for (const p of q) m.vertices().addPoint3d(p[0], p[1], p[2]);
      // Outward: reverse the min side.
      if (side === 0) m.faces().addQuadFace(base, base + 3, base + 2, base + 1);
      else m.faces().addQuadFace(base, base + 1, base + 2, base + 3);
    }
  }
  m.normals().computeNormals();
  m.compact();
  return m;
}

export function writeModel(rh, report, panelsObj) {
  if (report?.format !== 'paneling-report') throw new Error('3dm export: not a paneling report (format must be "paneling-report")');
  const meshes = parsePanelsObj(panelsObj);
  const doc = new rh.File3dm();
  try {
    const unit = UNITS[report.units ?? 'm'];
    if (!unit) throw new Error(`3dm export: unknown units ${JSON.stringify(report.units)}`);
    doc.settings().modelUnitSystem = rh.UnitSystem[unit];
    const layer = (name, color, parentId) => {
      const l = new rh.Layer();
      l.name = name;
      l.color = rgb(color);
      if (parentId) l.parentLayerId = parentId;
      const i = doc.layers().add(l);
      return { index: i, id: doc.layers().get(i).id };
    };
    const root = layer('Paneling', [0.2, 0.2, 0.2]);
    const types = TYPE_ORDER.filter((t) => report.panels.some((p) => p.type === t));
    for (const p of report.panels) if (!types.includes(p.type)) types.push(p.type);
    const byType = Object.fromEntries(types.map((t) => [t, layer(t, TYPE_COLORS[t] ?? typeColor(t), root.id).index]));
    const seams = layer('seams', [0.1, 0.1, 0.1], root.id).index;
    const sharp = layer('sharp seams', [0.85, 0.15, 0.12], root.id).index;
    const molds = layer('molds', [0.6, 0.6, 0.6], root.id).index;
    const table = report.cost_table ?? { mold_cost: {}, panel_cost: {} };

    for (const p of report.panels) {
      const pm = meshes.get(p.id);
      if (!pm || !pm.triangles.length) throw new Error(`3dm export: the panels OBJ has no mesh for panel ${p.id}`);
      if (pm.type != null && (pm.type !== p.type || pm.mold !== p.mold)) {
        throw new Error(`3dm export: the panel meshes are of another paneling (panel ${p.id}: mold ${pm.mold} ${pm.type} there, mold ${p.mold} ${p.type} in the report)`);
      }
      const m = new rh.Mesh();
      m.vertices().useDoublePrecisionVertices = true;
      for (const v of pm.positions) m.vertices().addPoint3d(v[0], v[1], v[2]);
      for (const [a, b, c] of pm.triangles) m.faces().addTriFace(a, b, c);
      m.normals().computeNormals();
      m.compact();
      const a = new rh.ObjectAttributes();
      a.layerIndex = byType[p.type];
      a.name = `panel ${p.id}`;
      a.colorSource = rh.ObjectColorSource.ColorFromObject;
      a.objectColor = rgb(typeColor(p.type));
      const reuse = Math.max(1, report.molds[p.mold]?.panel_count ?? 1);
      const cost = (table.panel_cost?.[p.type] ?? 0) + (table.mold_cost?.[p.type] ?? 0) / reuse;
      const strings = {
        panel: p.id, mold: p.mold, type: p.type, cost, max_kink_deg: p.max_kink_deg,
        max_divergence_mm: p.max_divergence_mm, max_deviation_mm: p.max_deviation_mm, segment: p.segment, area_m2: p.area_m2,
      };
      for (const [k, v] of Object.entries(strings)) a.setUserString(k, String(v));
      doc.objects().add(m, a);
      m.delete(); a.delete();
    }

    (report.seams ?? []).forEach((s, k) => {
      if (!s.curve_points?.length) return;
      const a = new rh.ObjectAttributes();
      a.layerIndex = s.sharp ? sharp : seams;
      a.name = `seam ${k}`;
      a.setUserString('seam', String(k));
      a.setUserString('panels', s.panels.join(','));
      a.setUserString('vertices', s.vertices.join(','));
      a.setUserString('sharp', String(!!s.sharp));
      if (s.sharp_source) a.setUserString('sharp_source', s.sharp_source);
      const c = new rh.PolylineCurve(s.curve_points);
      doc.objects().add(c, a);
      c.delete(); a.delete();
    });

    for (const mold of report.molds) {
      const first = report.panels.find((p) => p.mold === mold.id);
      if (!first || !mold.extent_min || !mold.extent_max) continue;
      const m = boxMesh(rh, mold.extent_min, mold.extent_max, first.rotation, first.translation);
      const a = new rh.ObjectAttributes();
      a.layerIndex = molds;
      a.name = `mold ${mold.id}`;
      const strings = {
        mold: mold.id, type: mold.type, params: JSON.stringify(mold.params ?? {}), panel_count: mold.panel_count,
        extent_min: mold.extent_min.join(','), extent_max: mold.extent_max.join(','), placed_by_panel: first.id,
      };
      for (const [k, v] of Object.entries(strings)) a.setUserString(k, String(v));
      if (m.faces().count) doc.objects().add(m, a);
      else doc.objects().add(new rh.PolylineCurve([0, 1].map((i) => {
        const p = i ? mold.extent_max : mold.extent_min;
        return [0, 1, 2].map((r) => first.rotation[r][0] * p[0] + first.rotation[r][1] * p[1] + first.rotation[r][2] * p[2] + first.translation[r]);
      })), a);
      m.delete(); a.delete();
    }
    doc.strings().set('paneling', JSON.stringify({ total_cost: report.total_cost, valid: report.valid, panels: report.panels.length, molds: report.molds.length }));
    return doc.toByteArray();
  } finally {
    doc.delete();
  }
}
