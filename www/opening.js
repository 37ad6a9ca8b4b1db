// The opening frame of a published demo (SPEC section 9): the render geometry and the slim
// report of the frontier point the site opens on, in one binary file (OPENING_FILE) beside
// frontier.json, so that the page draws that point as soon as its renderer is up, while the
// worker checks the frontier and evaluates the point behind it. Written by the page's
// Publish… (publish.js) and by `npm run publish` (scripts/publish.mjs, in Node); read and
// checked by links.js. No DOM here.
//
// Layout, little-endian: the 8 bytes "PNLOPEN1", a u32 header length, the header (UTF-8 JSON)
// padded with spaces to a multiple of 4 bytes, then the header's `arrays` one after another,
// each padded to a multiple of 4 bytes. The header: {format: "paneling-opening", version: 1,
// bytes (the file's length), project_hash (the frontier's), model_hash (FNV-1a, 32 bits, of
// the model file's bytes), presentation (the model's presentation object, for the panel until
// the model is loaded), point: {kink_deg, divergence_mm, total_cost, paneling}, centre,
// radius, arrays: [{name, type, length, min?, max?}], report (the slim report: the report
// without seams and interior points)}. The arrays hold the
// worker's render geometry (src/web/geometry.rs) without the reference surface (the page has
// it from the model's load), compacted: triangles as panel-local indices, the panel of each
// triangle as a per-panel triangle count, seams as polylines, normals as 16-bit integers, the
// heat-map fields and the histogram samples as 16-bit steps between their minimum and maximum.

import { MODEL_FILE } from './site.js';

export const OPENING_FILE = 'opening.bin';
const MAGIC = 'PNLOPEN1';
const FORMAT = 'paneling-opening';

const TYPES = { f32: Float32Array, u32: Uint32Array, u16: Uint16Array, i16: Int16Array, u8: Uint8Array };
const FIELDS = ['divergence', 'kink', 'deviation', 'importance'];
const pad4 = (n) => (n + 3) & ~3;

/// The panel of each triangle as runs, when the triangles come panel by panel (they do from
/// the worker): one triangle count per panel; null otherwise.
function runs(triPanel) {
  let n = 0;
  for (let t = 0; t < triPanel.length; t++) {
    if (t && triPanel[t] < triPanel[t - 1]) return null;
    n = Math.max(n, triPanel[t] + 1);
  }
  const counts = new Uint32Array(n);
  for (const p of triPanel) counts[p]++;
  return counts;
}

/// Seam segments (two xyz points each) joined into polylines where one ends where the next
/// begins with the same sharpness: {points, counts, sharp}.
function polylines(lines, sharp) {
  const pts = [], counts = [], flags = [];
  const n = lines.length / 6;
  for (let s = 0; s < n; s++) {
    const a = s * 6;
    const joins = s > 0 && sharp[s] === sharp[s - 1] && lines[a] === lines[a - 3] && lines[a + 1] === lines[a - 2] && lines[a + 2] === lines[a - 1];
    if (joins) { pts.push(lines[a + 3], lines[a + 4], lines[a + 5]); counts[counts.length - 1]++; continue; }
    for (let k = 0; k < 6; k++) pts.push(lines[a + k]);
    counts.push(2);
    flags.push(sharp[s]);
  }
  return { points: Float32Array.from(pts), counts: Uint32Array.from(counts), sharp: Uint8Array.from(flags) };
}

/// `values` in 16-bit steps between their minimum and maximum, or as they are (f32) when one
/// is not finite.
function quantized(name, values) {
  let min = Infinity, max = -Infinity;
  for (const v of values) { if (!Number.isFinite(v)) return { name, type: 'f32', data: Float32Array.from(values) }; min = Math.min(min, v); max = Math.max(max, v); }
  if (!values.length) { min = 0; max = 0; }
  const span = max - min;
  const q = new Uint16Array(values.length);
  if (span > 0) for (let i = 0; i < values.length; i++) q[i] = Math.round(((values[i] - min) / span) * 65535);
  return { name, type: 'u16', data: q, min, max };
}

/// FNV-1a (32 bits) of `bytes`, as 8 hex digits: ties an opening file to the model file it was
/// written with, checked in a few milliseconds on the page's thread.
export function fnv1a32(bytes) {
  let h = 0x811c9dc5;
  for (let i = 0; i < bytes.length; i++) h = Math.imul(h ^ bytes[i], 0x01000193);
  return (h >>> 0).toString(16).padStart(8, '0');
}

/// The opening file's bytes: `point` (the frontier point, with its `paneling` index and
/// `total_cost`), `project_hash` (the frontier's), `model` (the model file's bytes),
/// `presentation` (its presentation object or null), `report` (the slim report, object or JSON
/// text) and `geometry` (the worker's render geometry of that point).
export function encodeOpening({ project_hash, model, presentation = null, point, report, geometry: g }) {
  const slim = typeof report === 'string' ? JSON.parse(report) : report;
  const arrays = [{ name: 'positions', type: 'f32', data: g.positions }];
  const normals = new Int16Array(g.normals.length);
  for (let i = 0; i < normals.length; i++) normals[i] = Math.round(Math.max(-1, Math.min(1, g.normals[i])) * 32767);
  arrays.push({ name: 'normals', type: 'i16', data: normals });
  const counts = runs(g.triPanel);
  arrays.push(counts ? { name: 'panelTriangles', type: 'u32', data: counts } : { name: 'triPanel', type: 'u32', data: g.triPanel });
  // Each panel's triangles index its own vertices: stored from the panel's lowest index.
  const panels = counts ? counts.length : g.triPanel.reduce((m, p) => Math.max(m, p + 1), 0);
  const base = new Uint32Array(panels).fill(0xffffffff);
  for (let t = 0; t < g.triPanel.length; t++) {
    const p = g.triPanel[t];
    for (let k = 0; k < 3; k++) base[p] = Math.min(base[p], g.indices[3 * t + k]);
  }
  let widest = 0;
  const local = new Uint32Array(g.indices.length);
  for (let i = 0; i < local.length; i++) { local[i] = g.indices[i] - base[g.triPanel[(i / 3) | 0]]; widest = Math.max(widest, local[i]); }
  const type = widest < 256 ? 'u8' : widest < 65536 ? 'u16' : 'u32';
  arrays.push({ name: 'panelBase', type: 'u32', data: base }, { name: 'indices', type, data: TYPES[type].from(local) });
  const seams = polylines(g.seamLines, g.seamSharp);
  arrays.push({ name: 'seamPoints', type: 'f32', data: seams.points }, { name: 'seamCounts', type: 'u32', data: seams.counts },
    { name: 'seamSharp', type: 'u8', data: seams.sharp }, { name: 'axisLines', type: 'f32', data: g.axisLines ?? new Float32Array() });
  for (const f of FIELDS) arrays.push(quantized(`field.${f}`, g.fields?.[f] ?? new Float32Array()));
  arrays.push(quantized('sampleDivergence', g.sampleDivergence), quantized('sampleKink', g.sampleKink));

  const list = arrays.map(({ name, type: t, data, min, max }) => ({ name, type: t, length: data.length, ...(min != null ? { min, max } : {}) }));
  const body = arrays.reduce((n, a) => n + pad4(a.data.byteLength), 0);
  const head = (bytes) => new TextEncoder().encode(JSON.stringify({
    format: FORMAT, version: 1, bytes, project_hash, model_hash: fnv1a32(model), presentation, point: { kink_deg: point.kink_deg, divergence_mm: point.divergence_mm, total_cost: point.total_cost, paneling: point.paneling },
    centre: Array.from(g.centre), radius: g.radius, arrays: list, report: slim,
  }));
  // The header names the file's length, which depends on the header's own length.
  let total = 0, header;
  for (;;) {
    header = head(total);
    const t = 12 + pad4(header.length) + body;
    if (t === total) break;
    total = t;
  }
  const out = new Uint8Array(total);
  out.set(new TextEncoder().encode(MAGIC), 0);
  new DataView(out.buffer).setUint32(8, pad4(header.length), true);
  out.fill(0x20, 12, 12 + pad4(header.length));
  out.set(header, 12);
  let at = 12 + pad4(header.length);
  for (const a of arrays) {
    out.set(new Uint8Array(a.data.buffer, a.data.byteOffset, a.data.byteLength), at);
    at += pad4(a.data.byteLength);
  }
  return out;
}

/// Reads an opening file (an ArrayBuffer, or null when the site lacks it): {header, report,
/// geometry} with the geometry as the worker sends it, less the reference surface. A missing,
/// empty, truncated or malformed file throws a message that names the file and the fault.
export function decodeOpening(buffer, name = OPENING_FILE) {
  if (buffer == null) throw new Error(`${name} is missing from this site`);
  if (!buffer.byteLength) throw new Error(`${name} is empty`);
  const bytes = new Uint8Array(buffer);
  if (bytes.length < 12 || new TextDecoder().decode(bytes.subarray(0, 8)) !== MAGIC) throw new Error(`${name} is not an opening frame (it does not start with ${MAGIC})`);
  const hl = new DataView(bytes.buffer, bytes.byteOffset).getUint32(8, true);
  if (12 + hl > bytes.length) throw new Error(`${name} is truncated (it ends inside its header)`);
  let h;
  try { h = JSON.parse(new TextDecoder().decode(bytes.subarray(12, 12 + hl))); } catch (e) { throw new Error(`${name}: its header is not valid JSON (${e.message})`); }
  if (h?.format !== FORMAT || h.version !== 1) throw new Error(`${name} is not an opening frame (format ${JSON.stringify(h?.format)}, version ${JSON.stringify(h?.version)})`);
  if (bytes.length < h.bytes) throw new Error(`${name} is truncated (${bytes.length} bytes, its header says ${h.bytes})`);
  if (bytes.length > h.bytes) throw new Error(`${name} is ${bytes.length} bytes, its header says ${h.bytes}`);
  if (!Array.isArray(h.arrays) || !h.report || !Array.isArray(h.report.panels)) throw new Error(`${name}: its header lacks the arrays or the report`);
  const a = {};
  let at = 12 + hl;
  for (const d of h.arrays) {
    const T = TYPES[d.type];
    if (!T || !(Number.isInteger(d.length) && d.length >= 0)) throw new Error(`${name}: array ${JSON.stringify(d.name)} has type ${JSON.stringify(d.type)} and length ${JSON.stringify(d.length)}`);
    const n = d.length * T.BYTES_PER_ELEMENT;
    if (at + n > bytes.length) throw new Error(`${name}: array ${d.name} runs past the end of the file`);
    // A copy: the arrays go on to the renderer and the histograms (and may be kept).
    const v = new T(bytes.slice(at, at + n).buffer);
    if (d.type === 'u16' && d.min != null) {
      const out = new Float32Array(v.length), k = (d.max - d.min) / 65535;
      for (let i = 0; i < v.length; i++) out[i] = d.min + v[i] * k;
      a[d.name] = out;
    } else a[d.name] = v;
    at += pad4(n);
  }
  const need = (k) => { if (!a[k]) throw new Error(`${name}: the array ${k} is missing`); return a[k]; };
  const positions = need('positions');
  const nv = positions.length / 3;
  const bad = (what) => { throw new Error(`${name}: ${what}`); };
  if (!Number.isInteger(nv) || need('normals').length !== positions.length) bad(`${positions.length} position and ${a.normals.length} normal coordinates`);
  const normals = new Float32Array(a.normals.length);
  for (let i = 0; i < normals.length; i++) normals[i] = a.normals[i] / 32767;
  const local = need('indices');
  const ntri = local.length / 3;
  if (!Number.isInteger(ntri)) bad(`${local.length} triangle indices, not a multiple of 3`);
  let triPanel = a.triPanel;
  if (!triPanel) {
    const counts = need('panelTriangles');
    triPanel = new Uint32Array(ntri);
    let t = 0;
    counts.forEach((c, p) => { if (t + c > ntri) bad('more triangles counted per panel than stored'); triPanel.fill(p, t, t + c); t += c; });
    if (t !== ntri) bad(`${t} triangles counted per panel, ${ntri} stored`);
  }
  if (triPanel.length !== ntri) bad(`${triPanel.length} triangle panels for ${ntri} triangles`);
  const base = need('panelBase');
  const panels = h.report.panels.length;
  const indices = new Uint32Array(local.length);
  for (let t = 0; t < ntri; t++) {
    const p = triPanel[t];
    if (p >= panels || p >= base.length) bad(`triangle ${t} is on panel ${p}, the report has ${panels}`);
    const b = base[p];
    for (let k = 3 * t; k < 3 * t + 3; k++) {
      const i = b + local[k];
      if (i >= nv) bad(`triangle ${t} uses vertex ${i} of ${nv}`);
      indices[k] = i;
    }
  }
  const pts = need('seamPoints'), counts = need('seamCounts'), sharpRuns = need('seamSharp');
  if (counts.length !== sharpRuns.length) bad(`${counts.length} seam polylines, ${sharpRuns.length} sharpness flags`);
  let segs = 0, np = 0;
  for (const c of counts) { if (c < 2) bad('a seam polyline of fewer than 2 points'); segs += c - 1; np += c; }
  if (np * 3 !== pts.length) bad(`the seam polylines count ${np} points, ${pts.length / 3} stored`);
  const seamLines = new Float32Array(segs * 6), seamSharp = new Uint8Array(segs);
  let s = 0, q = 0;
  for (let k = 0; k < counts.length; k++) {
    for (let i = 0; i < counts[k] - 1; i++, s++) {
      const from = 3 * (q + i);
      for (let j = 0; j < 6; j++) seamLines[6 * s + j] = pts[from + j];
      seamSharp[s] = sharpRuns[k];
    }
    q += counts[k];
  }
  const fields = {};
  for (const f of FIELDS) {
    const v = a[`field.${f}`] ?? new Float32Array();
    if (v.length && v.length !== nv) bad(`the ${f} field has ${v.length} values for ${nv} vertices`);
    fields[f] = v;
  }
  if (!(Array.isArray(h.centre) && h.centre.length === 3 && h.centre.every(Number.isFinite) && h.radius > 0)) bad('its header lacks the centre or the radius');
  const geometry = {
    centre: Float64Array.from(h.centre), radius: h.radius, positions, normals, indices, triPanel, seamLines, seamSharp,
    axisLines: a.axisLines ?? new Float32Array(), fields, sampleDivergence: a.sampleDivergence ?? new Float32Array(), sampleKink: a.sampleKink ?? new Float32Array(),
  };
  return { header: h, report: h.report, geometry };
}

/// Whether an opening file `o` shows frontier point `point` of frontier `f` on the model file
/// `model` (its bytes); throws a message naming the mismatch (a file written with another model
/// file or another frontier, or one older than the frontier).
export function checkOpening(o, f, point, model, name = OPENING_FILE) {
  const h = o.header;
  const mh = fnv1a32(model);
  if (h.model_hash !== mh) throw new Error(`${name} is of another model (written with a model file of hash ${h.model_hash}, this site's ${MODEL_FILE} has ${mh})`);
  if (h.project_hash !== f.project_hash) throw new Error(`${name} is of another frontier (project hash ${h.project_hash}, frontier.json's is ${f.project_hash})`);
  const p = h.point ?? {};
  if (p.kink_deg !== point.kink_deg || p.divergence_mm !== point.divergence_mm) {
    throw new Error(`${name} shows the point kink ≤ ${p.kink_deg}°, divergence ≤ ${p.divergence_mm} mm; the site opens on kink ≤ ${point.kink_deg}°, divergence ≤ ${point.divergence_mm} mm`);
  }
  if (p.total_cost !== point.total_cost || p.paneling !== point.paneling || o.report.total_cost !== point.total_cost) {
    throw new Error(`${name} is older than frontier.json (its point costs ${o.report.total_cost}, frontier.json's ${point.total_cost})`);
  }
}

/// Geometry `g` (an opening file's) with the reference surface of `input` (the model's load
/// reply geometry), moved to `g`'s centre when the two centres differ.
export function withSurface(g, input) {
  if (!input) return { ...g, surfacePositions: new Float32Array(), surfaceNormals: new Float32Array(), surfaceIndices: new Uint32Array() };
  const d = [0, 1, 2].map((k) => input.centre[k] - g.centre[k]);
  let pos = input.surfacePositions;
  if (d.some((x) => x !== 0)) {
    pos = new Float32Array(pos.length);
    for (let i = 0; i < pos.length; i++) pos[i] = input.surfacePositions[i] + d[i % 3];
  }
  return { ...g, surfacePositions: pos, surfaceNormals: input.surfaceNormals, surfaceIndices: input.surfaceIndices };
}
