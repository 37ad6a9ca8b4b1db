// `npm run publish` (scripts/publish.mjs) without a browser: usage and input errors exit 2 and
// 1 with a message; on a small project it writes the published site — dist/'s files with the
// marked index.html, the model with its presentation object, the native CLI's frontier — and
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
  const files = unzipSync(new Uint8Array(fs.readFileSync(zip)));
  assert.deepEqual(Object.keys(files).sort(), [...new Set([...list, 'files.json', 'model.paneling.json', 'frontier.json'])].sort());
  assert.equal(new TextDecoder().decode(files['index.html']), index);
});
