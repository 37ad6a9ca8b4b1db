// `npm run publish` (scripts/publish.mjs) without a browser: usage and input errors exit 2 and
// 1 with a message; on a small project it writes the published site — dist/'s files with the
// marked index.html, the model with its presentation object, the native CLI's frontier, the
// opening frame of the point the site opens on (decoded and checked against the frontier) — and
// --zip the same files in one zip. Needs `npm run build` (dist/) and cargo (builds the CLI,
// dev profile, when it is not up to date).
import test from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { spawnSync, execFileSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { unzipSync } from 'fflate';
import { smallInput } from '../browser/helpers.mjs';
import { decodeOpening, checkOpening } from '../../www/opening.js';
import { pickPoint } from '../../www/site.js';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const cli = path.join(root, 'target/debug/paneling');
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'paneling-publish-cli-'));
test.after(() => fs.rmSync(tmp, { recursive: true, force: true }));

const publish = (...args) => spawnSync(process.execPath, [path.join(root, 'scripts/publish.mjs'), ...args, '--cli', cli], { encoding: 'utf8' });

/// A project JSON from the small cylinder patch's two OBJ texts.
function projectOf({ surface, layout }) {
  const parse = (text) => {
    const v = [], f = [];
    for (const line of text.split('\n')) {
      const [k, ...r] = line.trim().split(/\s+/);
      if (k === 'v') v.push(r.map(Number));
      if (k === 'f') f.push(r.map((x) => Number(x) - 1));
    }
    return { v, f };
  };
  const s = parse(surface), l = parse(layout);
  return { format: 'paneling-project', version: 1, units: 'm', surface: { vertices: s.v, triangles: s.f },
    layout: { vertices: l.v, faces: l.f, sharp_edges: [] }, thresholds: { kink_deg: 1, divergence_mm: 3, deviation_mm: 50 }, seed: 7 };
}

test('usage and input errors', () => {
  let r = publish();
  assert.equal(r.status, 2);
  assert.match(r.stderr, /no PROJECT\.json given/);
  r = publish('x.json', '--out', tmp, '--kink-deg', '1,zero');
  assert.equal(r.status, 2);
  assert.match(r.stderr, /--kink-deg must be positive numbers/);
  r = publish(path.join(tmp, 'missing.json'), '--out', path.join(tmp, 'o'));
  assert.equal(r.status, 1);
  assert.match(r.stderr, /missing\.json: cannot read it/);
  fs.writeFileSync(path.join(tmp, 'bad.json'), '{"format": "paneling-project", "surface": [');
  r = publish(path.join(tmp, 'bad.json'), '--out', path.join(tmp, 'o'));
  assert.equal(r.status, 1);
  assert.match(r.stderr, /bad\.json: not valid JSON/);
});

test('a small project publishes: the page, the model with its presentation, the native frontier, the zip', () => {
  execFileSync('cargo', ['build', '--quiet', '--bin', 'paneling'], { cwd: root, stdio: ['ignore', 'inherit', 'inherit'] });
  const project = path.join(tmp, 'patch.paneling.json');
  fs.writeFileSync(project, JSON.stringify(projectOf(smallInput())));
  const out = path.join(tmp, 'site');
  const zip = path.join(tmp, 'site.zip');
  const r = publish(project, '--out', out, '--title', 'Patch <b>1</b>', '--currency', '€', '--cost-factor', '850', '--kink-deg', '1,4', '--zip', zip);
  assert.equal(r.status, 0, r.stderr);
  const list = JSON.parse(fs.readFileSync(path.join(root, 'dist/files.json'), 'utf8'));
  for (const f of list) assert.ok(fs.existsSync(path.join(out, f)), `${f} copied`);
  const index = fs.readFileSync(path.join(out, 'index.html'), 'utf8');
  assert.match(index, /<meta name="paneling-site" content="published">/);
  assert.match(index, /<title>Patch &#60;b&#62;1&#60;\/b&#62; · Paneling<\/title>/);
  assert.match(index, /Content-Security-Policy/);
  const model = JSON.parse(fs.readFileSync(path.join(out, 'model.paneling.json'), 'utf8'));
  assert.deepEqual(model.presentation, { title: 'Patch <b>1</b>', currency: '€', cost_factor: 850 });
  const frontier = JSON.parse(fs.readFileSync(path.join(out, 'frontier.json'), 'utf8'));
  assert.equal(frontier.format, 'paneling-frontier');
  assert.deepEqual(frontier.thresholds.kink_deg, [1, 4]);
  assert.equal(frontier.points.length, 2);
  assert.ok(frontier.panelings.length >= 1);
  // The opening frame: the point at the model's thresholds (kink 1°), its geometry whole.
  const o = decodeOpening(new Uint8Array(fs.readFileSync(path.join(out, 'opening.bin'))).buffer);
  const pt = pickPoint(frontier.points, model.thresholds);
  assert.equal(pt.kink_deg, 1);
  const modelBytes = new Uint8Array(fs.readFileSync(path.join(out, 'model.paneling.json')));
  checkOpening(o, frontier, pt, modelBytes);
  assert.equal(o.report.panels.length, frontier.panelings[pt.paneling].panels.length);
  assert.equal(o.report.total_cost, pt.total_cost);
  const g = o.geometry;
  assert.ok(g.indices.length > 0 && g.indices.length === 3 * g.triPanel.length);
  assert.ok(Math.max(...g.indices) < g.positions.length / 3);
  assert.equal(new Set(g.triPanel).size, o.report.panels.length, 'every panel has triangles');
  assert.ok(g.seamLines.length > 0 && g.seamLines.length === 6 * g.seamSharp.length);
  assert.equal(g.fields.divergence.length, g.positions.length / 3);
  assert.throws(() => checkOpening(o, frontier, frontier.points.find((p) => p !== pt), modelBytes), /opening\.bin shows the point kink ≤ 1°/);
  assert.throws(() => checkOpening(o, frontier, pt, new TextEncoder().encode('{}')), /opening\.bin is of another model/);
  assert.throws(() => checkOpening(o, { ...frontier, project_hash: '0123456789abcdef' }, pt, modelBytes), /opening\.bin is of another frontier/);
  const files = unzipSync(new Uint8Array(fs.readFileSync(zip)));
  assert.deepEqual(Object.keys(files).sort(), [...new Set([...list, 'files.json', 'model.paneling.json', 'frontier.json', 'opening.bin'])].sort());
  assert.equal(new TextDecoder().decode(files['index.html']), index);
});

test('the opening frame keeps the worker\'s render geometry; a cut or foreign file is refused with its name', async () => {
  const pkg = path.join(root, 'dist/pkg');
  const wasm = await import(path.join(pkg, 'paneling_worker.js'));
  wasm.initSync({ module: fs.readFileSync(path.join(pkg, 'paneling_worker_bg.wasm')) });
  const s = new wasm.Session();
  const { surface, layout } = smallInput();
  s.add_file('patch.obj', new TextEncoder().encode(surface));
  s.add_file('patch-layout.obj', new TextEncoder().encode(layout));
  s.load_files('patch.obj', undefined);
  const r = s.solve('{}', () => {});
  s.free();
  const { encodeOpening } = await import('../../www/opening.js');
  const point = { kink_deg: 1, divergence_mm: 3, total_cost: JSON.parse(r.slim).total_cost, paneling: 0 };
  const bytes = encodeOpening({ project_hash: '0123456789abcdef', model: new Uint8Array(3), point, report: r.slim, geometry: r.geometry });
  const o = decodeOpening(bytes.buffer);
  const g = r.geometry, d = o.geometry;
  const worst = (a, b) => { assert.equal(a.length, b.length); let m = 0; for (let i = 0; i < a.length; i++) m = Math.max(m, Math.abs(a[i] - b[i])); return m; };
  for (const k of ['positions', 'indices', 'triPanel', 'seamLines', 'seamSharp', 'axisLines']) assert.equal(worst(d[k], g[k]), 0, k);
  assert.ok(worst(d.normals, g.normals) <= 1 / 32767, 'normals');
  for (const [k, v] of Object.entries(g.fields)) assert.ok(worst(d.fields[k], v) <= 1e-4 * Math.max(1, ...v), `field ${k}`);
  assert.ok(worst(d.sampleDivergence, g.sampleDivergence) <= 1e-4 * Math.max(1, ...g.sampleDivergence));
  assert.deepEqual(Array.from(d.centre), Array.from(g.centre));
  assert.deepEqual(o.report, JSON.parse(r.slim));
  assert.throws(() => decodeOpening(null), /opening\.bin is missing/);
  assert.throws(() => decodeOpening(new ArrayBuffer(0)), /opening\.bin is empty/);
  assert.throws(() => decodeOpening(bytes.slice(0, bytes.length - 100).buffer), /opening\.bin is truncated/);
  assert.throws(() => decodeOpening(bytes.slice(0, 40).buffer), /opening\.bin is truncated \(it ends inside its header\)/);
  assert.throws(() => decodeOpening(new TextEncoder().encode('{"format": "paneling-frontier"}').buffer), /opening\.bin is not an opening frame/);
});
