// Rhino files in Node (SPEC section 10): `.3dm` models written here with rhino3dm
// itself (tests/node/rhino-fixtures.mjs) go through `npm run convert` (scripts/convert.mjs, the
// page's www/rhino.js) to projects, are solved by the worker's wasm from dist/ (`npm run build`),
// and the report comes back as a `.3dm` that rhino3dm reads: layers, object counts, user strings,
// units. Bad files: each a message naming the file and the object, exit status 1.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { rhino3dm, projectFrom3dm } from '../../www/rhino.js';
import * as fx from './rhino-fixtures.mjs';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const pkg = path.join(root, 'dist/pkg');
let rh, wasm, dir;

before(async () => {
  rh = await rhino3dm();
  assert.ok(fs.existsSync(path.join(pkg, 'paneling_worker_bg.wasm')), 'dist/pkg missing: run `npm run build` first');
  wasm = await import(path.join(pkg, 'paneling_worker.js'));
  wasm.initSync({ module: fs.readFileSync(path.join(pkg, 'paneling_worker_bg.wasm')) });
  dir = fs.mkdtempSync(path.join(os.tmpdir(), 'paneling-rhino-'));
});
after(() => { if (dir) fs.rmSync(dir, { recursive: true, force: true }); });

const file = (name, bytes) => { const f = path.join(dir, name); fs.writeFileSync(f, bytes); return f; };
const convert = (...args) => spawnSync(process.execPath, [path.join(root, 'scripts/convert.mjs'), ...args], { encoding: 'utf8' });

/// Solves a project file with the worker's wasm (what the page runs): the full report.
function solve(projectFile) {
  const s = new wasm.Session();
  try {
    s.add_file(path.basename(projectFile), fs.readFileSync(projectFile));
    s.load_files(undefined, undefined);
    return JSON.parse(new TextDecoder().decode(s.solve('{}', () => {}).report));
  } finally {
    s.free();
  }
}

/// A `.3dm`'s layers (full paths), objects per layer, and every object's user strings.
function readBack(bytes) {
  const doc = rh.File3dm.fromByteArray(bytes);
  assert.ok(doc, 'the export is a readable .3dm');
  const layers = [];
  for (let i = 0; i < doc.layers().count; i++) layers.push(doc.layers().get(i).fullPath);
  const objects = [];
  for (let i = 0; i < doc.objects().count; i++) {
    const o = doc.objects().get(i);
    const g = o.geometry();
    objects.push({ layer: layers[o.attributes().layerIndex], kind: g.constructor.name, strings: Object.fromEntries(o.attributes().getUserStrings()), color: o.attributes().objectColor, faces: g instanceof rh.Mesh ? g.faces().count : 0 });
  }
  const units = doc.settings().modelUnitSystem.value;
  doc.delete();
  const count = (l) => objects.filter((o) => o.layer === l).length;
  return { layers, objects, units, count };
}

test('a NURBS cylinder: meshed within 5% of the thresholds, solved to one cylinder mold of the true radius, exported and read back', async () => {
  const src = file('tower.3dm', fx.cylinderModel(rh, { R: 5000, H: 3000, k: 3 }));
  const out = path.join(dir, 'tower.paneling.json');
  const r = convert(src, '--out', out);
  assert.equal(r.status, 0, r.stderr);
  assert.match(r.stderr, /tower\.3dm \(mm\); surface: 1 NURBS face\(s\) on layer "surface", \d+ triangles; NURBS meshed to a chord error of [\d.]+ mm measured at \d+ points \(target 0\.15 mm/);
  const project = JSON.parse(fs.readFileSync(out, 'utf8'));
  assert.equal(project.units, 'mm');
  assert.equal(project.layout.faces.length, 9);
  // The chord error, checked here against the exact cylinder: points across every triangle.
  const V = project.surface.vertices;
  let worst = 0;
  for (const [a, b, c] of project.surface.triangles) {
    for (const [x, y, z] of [[1 / 3, 1 / 3, 1 / 3], [0.5, 0.5, 0], [0, 0.5, 0.5], [0.5, 0, 0.5], [0.2, 0.2, 0.6]]) {
      const p = [0, 1].map((k) => x * V[a][k] + y * V[b][k] + z * V[c][k]);
      worst = Math.max(worst, Math.abs(5000 - Math.hypot(p[0], p[1])));
    }
  }
  assert.ok(worst <= 0.15, `chord error ${worst} mm over 5% of 3 mm`);
  assert.ok(worst > 0.05, `the mesh is not needlessly fine (${worst} mm, ${project.surface.triangles.length} triangles)`);
  // Corners within the absolute tolerance (0.01 mm here) are one vertex: 4 × 4 corners.
  assert.equal(project.layout.vertices.length, 16);
  const jittered = await projectFrom3dm('jitter.3dm', fx.cylinderModel(rh, { jitter: 0.004 }));
  assert.equal(jittered.project.layout.vertices.length, 16, 'corners 0.004 mm apart are welded');
  assert.equal((await projectFrom3dm('apart.3dm', fx.cylinderModel(rh, { jitter: 0.05 }))).project.layout.vertices.length, 19, 'corners 0.05 mm apart are not');
  const { details } = await projectFrom3dm('tower.3dm', fs.readFileSync(src));
  assert.ok(details.chordErrorMm >= worst - 1e-9 && details.chordErrorMm <= 0.15, `reported ${details.chordErrorMm}, measured ${worst}`);

  const report = solve(out);
  assert.equal(report.valid, true);
  assert.deepEqual(report.molds.map((m) => m.type), ['cylinder']);
  assert.ok(Math.abs(report.molds[0].params.radius - 5000) < 0.5, `radius ${report.molds[0].params.radius}`);
  const reportFile = file('tower.report.json', JSON.stringify(report));

  // Report → .3dm, the panel meshes from solving again (checked against the report).
  const rhinoOut = path.join(dir, 'tower-panels.3dm');
  const e = convert(reportFile, '--project', out, '--out', rhinoOut);
  assert.equal(e.status, 0, e.stderr);
  assert.match(e.stderr, /panel meshes from the solver \(wasm, dist\/pkg\)/);
  const back = readBack(fs.readFileSync(rhinoOut));
  assert.equal(back.units, rh.UnitSystem.Millimeters.value);
  for (const l of ['Paneling', 'Paneling::cylinder', 'Paneling::seams', 'Paneling::sharp seams', 'Paneling::molds']) assert.ok(back.layers.includes(l), `layer ${l} in ${back.layers}`);
  assert.equal(back.count('Paneling::cylinder'), 9);
  assert.equal(back.count('Paneling::seams'), report.seams.length);
  assert.equal(back.count('Paneling::molds'), 1);
  const panels = back.objects.filter((o) => o.layer === 'Paneling::cylinder');
  for (const o of panels) {
    assert.equal(o.kind, 'Mesh');
    assert.ok(o.faces > 0);
    assert.deepEqual(o.color, { r: 92, g: 179, b: 107, a: 255 }, 'the page\'s cylinder colour');
    const p = report.panels[Number(o.strings.panel)];
    assert.equal(o.strings.mold, String(p.mold));
    assert.equal(o.strings.type, 'cylinder');
    for (const k of ['max_kink_deg', 'max_divergence_mm', 'max_deviation_mm']) assert.equal(Number(o.strings[k]), p[k], k);
    const table = report.cost_table;
    assert.ok(Math.abs(Number(o.strings.cost) - (table.panel_cost.cylinder + table.mold_cost.cylinder / 9)) < 1e-12);
  }
  assert.deepEqual(panels.map((o) => Number(o.strings.panel)).sort((a, b) => a - b), [...Array(9).keys()]);
  const mold = back.objects.find((o) => o.layer === 'Paneling::molds');
  assert.equal(mold.strings.type, 'cylinder');
  assert.equal(mold.strings.panel_count, '9');

  // The same with the solve's own panels OBJ: the same file.
  const objFile = path.join(dir, 'p.obj');
  const s = new wasm.Session();
  s.add_file('tower.paneling.json', fs.readFileSync(out));
  s.load_files(undefined, undefined);
  s.solve('{}', () => {});
  fs.writeFileSync(objFile, s.export('panels-obj', '{}'));
  s.free();
  const withObj = path.join(dir, 'tower-obj.3dm');
  assert.equal(convert(reportFile, '--project', out, '--panels-obj', objFile, '--out', withObj).status, 0);
  const again = readBack(fs.readFileSync(withObj));
  assert.deepEqual(again.objects.map((o) => [o.layer, o.strings, o.faces]), back.objects.map((o) => [o.layer, o.strings, o.faces]));
});

test('breps and extrusions: untrimmed faces meshed (the seam of a closed surface welded), trimmed ones refused naming the face', async () => {
  for (const kind of ['brep', 'extrusion']) {
    const { project, message } = await projectFrom3dm(`${kind}.3dm`, fx.solidModel(rh, { kind }));
    assert.match(message, /1 NURBS face\(s\)/);
    // Closed around: every vertex has a partner across the seam welded away, so the mesh has
    // as many vertices as grid columns × rows.
    const V = project.surface.vertices;
    assert.ok(V.every((v) => Math.abs(Math.hypot(v[0], v[1]) - 5000) < 1e-6));
    const seam = V.filter((v) => Math.abs(v[1]) < 1e-6 && v[0] > 0).length;
    const rows = new Set(V.map((v) => Math.round(v[2] * 1e3))).size;
    assert.equal(seam, rows, `${kind}: one vertex per row on the seam`);
    await assert.rejects(projectFrom3dm(`${kind}-capped.3dm`, fx.solidModel(rh, { kind, capped: true })),
      { message: new RegExp(`^${kind}-capped\\.3dm: layer "surface", object 0 \\(${kind === 'brep' ? 'Brep' : 'Extrusion'}, id [0-9a-f-]+\\): face 1 is trimmed`) });
  }
});

test('a ridge with a sharp layer: the ridge edges are sharp, the export puts them on Paneling::sharp seams', async () => {
  const { project, message } = await projectFrom3dm('ridge.3dm', fx.ridgeModel(rh));
  assert.match(message, /4 sharp edges/);
  assert.equal(project.layout.sharp_edges.length, 4);
  for (const [a, b] of project.layout.sharp_edges) {
    assert.equal(project.layout.vertices[a][0], 0);
    assert.equal(project.layout.vertices[b][0], 0);
  }
  const pf = file('ridge.paneling.json', JSON.stringify(project));
  const report = solve(pf);
  assert.equal(report.valid, true, 'valid: the crease is marked');
  const sharp = report.seams.filter((s) => s.sharp);
  assert.equal(sharp.length, 4);
  assert.ok(sharp.every((s) => s.sharp_source === 'marked'));
  const out = path.join(dir, 'ridge-panels.3dm');
  const r = convert(file('ridge.report.json', JSON.stringify(report)), '--project', pf, '--out', out);
  assert.equal(r.status, 0, r.stderr);
  const back = readBack(fs.readFileSync(out));
  assert.equal(back.count('Paneling::sharp seams'), 4);
  assert.equal(back.count('Paneling::seams'), report.seams.length - 4);
  assert.equal(back.objects.filter((o) => o.strings.panel != null).length, 16);
  // Every mold's extent is there; a flat (plane) mold's extent box is one rectangle.
  const molds = back.objects.filter((o) => o.layer === 'Paneling::molds');
  assert.equal(molds.length, report.molds.length);
  for (const m of molds) {
    assert.equal(m.kind, 'Mesh');
    if (m.strings.type === 'plane') assert.equal(m.faces, 1, 'a plane mold is flat');
  }
  assert.ok(molds.some((m) => m.strings.type === 'plane'), `plane molds among ${molds.map((m) => m.strings.type)}`);
});

test('layer names in any case, centimetres, paths and occluders; no role layers; units converted or refused', async () => {
  const m = await projectFrom3dm('wall.3dm', fx.meshModel(rh));
  assert.equal(m.project.units, 'cm');
  assert.equal(m.project.layout.faces.length, 9);
  assert.equal(m.project.importance.paths.length, 1);
  assert.deepEqual(m.project.importance.paths[0][1], [300, -1500, 0]);
  assert.equal(m.project.importance.occluders.length, 1);
  assert.match(m.message, /layer "Surface".*layer "LAYOUT".*1 importance path/);

  const plain = await projectFrom3dm('plain.3dm', fx.plainMeshesModel(rh));
  assert.match(plain.message, /no layers named surface or layout: took mesh 1 on layer "Default" \(900 faces\) as the surface \(it has more faces\) and mesh 0 on layer "Default" \(9 faces\) as the layout/);
  assert.equal(plain.project.units, 'm');
  assert.equal(plain.project.surface.triangles.length, 1800);
  assert.equal(plain.project.layout.faces.length, 9);

  const inches = await projectFrom3dm('inch.3dm', fx.plainMeshesModel(rh, { units: 'Inches' }));
  assert.equal(inches.project.units, 'mm');
  assert.match(inches.message, /converted from Inches/);
  const xmax = Math.max(...inches.project.surface.vertices.map((v) => v[0]));
  assert.ok(Math.abs(xmax - 4 * 25.4) < 1e-9, `4 in = 101.6 mm, got ${xmax}`);
  await assert.rejects(projectFrom3dm("none.3dm", fx.plainMeshesModel(rh, { units: "None" })), { message: /none\.3dm: the model's units are None: use millimetres, centimetres or metres/ });
});

test('bad files: a clear message naming the file and the object; the CLI exits 1', async () => {
  const bad = [
    ['cut.3dm', fx.cylinderModel(rh).slice(0, 600), {}, /^cut\.3dm: not a Rhino \.3dm file, or a damaged or truncated one/],
    ['text.3dm', new TextEncoder().encode('solid not a rhino file\n'), {}, /^text\.3dm: not a Rhino \.3dm file/],
    ['nothing.3dm', fx.emptyModel(rh), {}, /^nothing\.3dm: no layers named "surface" and "layout", and not two meshes .*found 0 mesh\(es\)/],
    ['curve.3dm', fx.noSurfaceModel(rh), {}, /^curve\.3dm: the layer "layout" holds nothing/],
    ['open.3dm', fx.cylinderModel(rh, { open: true }), {}, /^open\.3dm: layer "layout", object 1 \(PolylineCurve, id [0-9a-f-]+\): the polyline is open/],
    ['circle.3dm', fx.cylinderModel(rh, { circle: true }), {}, /^circle\.3dm: layer "layout", object 10 \(ArcCurve, id [0-9a-f-]+\): a curve that is not a polyline; the layout is a mesh or closed polylines/],
    ['off.3dm', fx.cylinderModel(rh, { offset: 200 }), {}, /^off\.3dm: layer "layout", object 5 \(PolylineCurve, id [0-9a-f-]+\): the corner \(2600, 4500, 2000\) is not on the surface \(farther than the 50 mm deviation margin\)/],
    ['sharp.3dm', fx.ridgeModel(rh, { sharpOff: 300 }), {}, /^sharp\.3dm: layer "sharp", object 2 \(PolylineCurve, id [0-9a-f-]+\): point 2 \(300, 2000, 680\) is not a layout corner/],
    ['fine.3dm', fx.cylinderModel(rh), { divergence_mm: 1e-9 }, /^fine\.3dm: layer "surface", object 0 \(NurbsSurface, id [0-9a-f-]+\): meshing it to a chord error of 5e-11 mm needs at least \d+ triangles, over the limit of 5000000/],
  ];
  for (const [name, bytes, opts, re] of bad) await assert.rejects(projectFrom3dm(name, bytes, opts), { message: re }, name);
  // The CLI: exit 1 with the message, no output file; usage errors exit 2.
  const out = path.join(dir, 'never.json');
  const r = convert(file('off.3dm', fx.cylinderModel(rh, { offset: 200 })), '--out', out);
  assert.equal(r.status, 1);
  assert.match(r.stderr, /^convert: off\.3dm: layer "layout", object 5/);
  assert.ok(!fs.existsSync(out));
  const t = convert(file('fine.3dm', fx.cylinderModel(rh)), '--out', out, '--divergence-mm', '0.000000001');
  assert.equal(t.status, 1);
  assert.match(t.stderr, /over the limit of 5000000/);
  assert.equal(convert('a.3dm').status, 2);
  assert.equal(convert('r.json', '--out', 'x.3dm').status, 2);
  // A report that is not of this project: refused, not written.
  const proj = path.join(dir, 'tower.paneling.json');
  assert.equal(convert(file('t.3dm', fx.cylinderModel(rh)), '--out', proj).status, 0);
  const report = solve(proj);
  report.panels[0].mold = 7;
  const wrong = convert(file('wrong.report.json', JSON.stringify(report)), '--project', proj, '--out', path.join(dir, 'w.3dm'));
  assert.equal(wrong.status, 1);
  assert.match(wrong.stderr, /gives another paneling \(panel 0 is segment 0, mold 0 \(cylinder\) here, segment 0, mold 7 \(cylinder\) in the report\): pass --panels-obj/);
  assert.ok(!fs.existsSync(path.join(dir, 'w.3dm')));
});
