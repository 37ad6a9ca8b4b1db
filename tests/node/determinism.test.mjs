// Determinism native = wasm: the worker's wasm build from dist/ (the one the
// page ships, wasm-opt included), loaded in Node with wasm-bindgen's initSync, solves the same
// project with the same seed as the native CLI; the two reports must agree: same structure and
// strings, every number within 1e-9 (in practice bit for bit: src/math.rs). The `seconds`
// timing fields are left out. Needs `npm run build` (dist/) and cargo (builds the CLI if missing).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { smallInput } from '../browser/helpers.mjs';
import { setup } from './wasm-cli.mjs';

const TOL = 1e-9;
const env = setup('paneling-det-');
const native = (...args) => env.native(...args);

/// Solves in wasm: `files` are [name, bytes]; with two, the first is the surface.
function wasmSolve(files, options = {}) {
  const s = new env.wasm.Session();
  try {
    for (const [name, bytes] of files) s.add_file(name, bytes);
    s.load_files(files.length === 2 ? files[0][0] : undefined, undefined);
    const r = s.solve(JSON.stringify(options), () => {});
    return JSON.parse(new TextDecoder().decode(r.report));
  } finally {
    s.free();
  }
}

/// Every difference between two JSON values, numbers within TOL counted apart; `seconds` skipped.
function compare(a, b) {
  const out = { numbers: 0, bitEqual: 0, worst: 0, worstAt: '', problems: [] };
  const walk = (x, y, at) => {
    if (typeof x === 'number' && typeof y === 'number') {
      out.numbers++;
      if (Object.is(x, y)) { out.bitEqual++; return; }
      const d = Math.abs(x - y);
      if (d > out.worst) { out.worst = d; out.worstAt = at; }
      if (!(d <= TOL)) out.problems.push(`${at}: ${x} vs ${y}`);
    } else if (Array.isArray(x) && Array.isArray(y)) {
      if (x.length !== y.length) out.problems.push(`${at}: ${x.length} vs ${y.length} items`);
      for (let i = 0; i < Math.min(x.length, y.length); i++) walk(x[i], y[i], `${at}[${i}]`);
    } else if (x && y && typeof x === 'object' && typeof y === 'object' && !Array.isArray(x) && !Array.isArray(y)) {
      for (const k of new Set([...Object.keys(x), ...Object.keys(y)])) {
        if (k === 'seconds') continue;
        if (!(k in x) || !(k in y)) out.problems.push(`${at}.${k}: only in the ${k in x ? 'native' : 'wasm'} report`);
        else walk(x[k], y[k], `${at}.${k}`);
      }
    } else if (x !== y) out.problems.push(`${at}: ${JSON.stringify(x)} vs ${JSON.stringify(y)}`);
  };
  walk(a, b, '');
  return out;
}

function assertSame(nat, web, what) {
  const c = compare(nat, web);
  console.log(`${what}: ${c.numbers} numbers, ${c.bitEqual} bit-equal, worst difference ${c.worst}${c.worstAt ? ` at ${c.worstAt}` : ''}`);
  assert.ok(c.numbers > 100, `${what}: the reports hold numbers`);
  assert.deepEqual(c.problems.slice(0, 20), [], `${what}: ${c.problems.length} differences beyond ${TOL}`);
}

test('the comparison finds a difference of 1e-8 and ignores `seconds`', () => {
  const a = { x: [1, 2, { y: 0.5, seconds: { total: 1 } }], s: 'a' };
  assert.deepEqual(compare(a, structuredClone(a)).problems, []);
  assert.deepEqual(compare(a, { ...a, x: [1, 2, { y: 0.5, seconds: { total: 9 } }] }).problems, []);
  assert.equal(compare(a, { ...a, x: [1, 2 + 1e-8, a.x[2]] }).problems.length, 1);
  assert.equal(compare(a, { ...a, x: [1, 2 + 1e-10, a.x[2]] }).problems.length, 0);
  assert.equal(compare(a, { ...a, s: 'b' }).problems.length, 1);
  assert.equal(compare(a, { ...a, x: [1, 2] }).problems.length, 1);
});

test('a small cylinder patch (two OBJ files) gives the same report natively and in wasm', () => {
  const { surface, layout } = smallInput(4, 3);
  fs.writeFileSync(path.join(env.dir, 'patch.obj'), surface);
  fs.writeFileSync(path.join(env.dir, 'patch-layout.obj'), layout);
  native('solve', '--surface', 'patch.obj', '--layout', 'patch-layout.obj', '--seed', '7', '--out', 'small.json');
  const nat = JSON.parse(fs.readFileSync(path.join(env.dir, 'small.json'), 'utf8'));
  const web = wasmSolve([['patch.obj', Buffer.from(surface)], ['patch-layout.obj', Buffer.from(layout)]], { seed: 7 });
  assert.equal(nat.panels.length, 12);
  assertSame(nat, web, 'patch');
});

test('the page\'s Compare rows (planar quads, strips) match `paneling baseline --method pq|strips`', () => {
  // Runs after the patch test: patch.obj and patch-layout.obj are in `dir`.
  const files = ['patch.obj', 'patch-layout.obj'].map((f) => [f, fs.readFileSync(path.join(env.dir, f))]);
  const s = new env.wasm.Session();
  let rows;
  try {
    for (const [name, bytes] of files) s.add_file(name, bytes);
    s.load_files('patch.obj', undefined);
    rows = JSON.parse(s.compare('{}', JSON.stringify(['pq', 'pq-conical', 'strips']), () => {}));
  } finally {
    s.free();
  }
  const runs = { pq: ['--method', 'pq'], 'pq-conical': ['--method', 'pq', '--conical'], strips: ['--method', 'strips', '--refine', '2'] };
  for (const row of rows) {
    assert.equal(row.error, null, row.method);
    native('baseline', ...runs[row.method], '--surface', 'patch.obj', '--layout', 'patch-layout.obj', '--out', `${row.method}.json`);
    const r = JSON.parse(fs.readFileSync(path.join(env.dir, `${row.method}.json`), 'utf8'));
    const nat = { total_cost: r.total_cost, panels: r.panels.length, molds: r.molds.length, panels_by_type: r.summary.panels_by_type,
      max_divergence_mm: r.summary.max_divergence_mm, max_kink_deg: r.summary.max_kink_deg, max_deviation_mm: r.summary.max_deviation_mm, valid: r.valid };
    const web = Object.fromEntries(Object.keys(nat).map((k) => [k, row[k]]));
    const c = compare(nat, web);
    assert.deepEqual(c.problems, [], row.method);
    assert.ok(c.numbers >= 6, row.method);
  }
});

test('facade: the built-in example is the same project, and solves to the same report', () => {
  native('example', 'facade', '--out', 'facade');
  const projectText = fs.readFileSync(path.join(env.dir, 'facade/project.paneling.json'), 'utf8');
  // The page's example (generated in wasm) is the CLI's example byte for byte.
  const s = new env.wasm.Session();
  try {
    s.load_example('facade');
    assert.equal(s.export('project-json', '{}'), projectText, 'the facade dataset generated in wasm equals the native one');
  } finally {
    s.free();
  }
  native('solve', 'facade/project.paneling.json', '--out', 'facade.json');
  const nat = JSON.parse(fs.readFileSync(path.join(env.dir, 'facade.json'), 'utf8'));
  const web = wasmSolve([['project.paneling.json', Buffer.from(projectText)]]);
  assert.equal(nat.panels.length, 400);
  assert.ok(nat.molds.length > 10, 'several molds of several types');
  assertSame(nat, web, 'facade');
});

test('render geometry: a re-solve takes unchanged panels\' deviations from the last geometry, equal to measuring them again', (t) => {
  const bits = (a) => Buffer.from(a.buffer, a.byteOffset, a.byteLength).toString('base64');
  const s = new env.wasm.Session();
  const fresh = new env.wasm.Session();
  try {
    s.load_example('facade');
    const cold = s.solve('{}', () => {});
    const kink = JSON.parse(new TextDecoder().decode(cold.report)).thresholds.kink_deg;
    const options = JSON.stringify({ kink_deg: kink * 1.5, warm: true });
    const warm = s.solve(options, () => {});
    // The same paneling shown by a session that has drawn nothing yet: every deviation measured.
    fresh.load_example('facade');
    const shown = fresh.show_paneling(warm.paneling, options);
    const [a, b] = [warm.geometry, shown.geometry];
    assert.equal(bits(a.positions), bits(b.positions), 'the same panel meshes');
    assert.equal(a.fields.deviation.length, a.positions.length / 3);
    assert.equal(bits(a.fields.deviation), bits(b.fields.deviation), 'the same deviations, bit for bit');
    // Some of the warm result's panels are the cold one's (the cache has something to give):
    // their vertices match, to f32 rounding of the positions relative to each result's centre.
    const meshes = (g) => {
      const by = new Map();
      for (let t = 0; t < g.triPanel.length; t++) for (let k = 0; k < 3; k++) {
        const i = g.indices[3 * t + k];
        const key = g.triPanel[t];
        if (!by.has(key)) by.set(key, new Set());
        by.get(key).add(i);
      }
      return new Set([...by.values()].map((v) => [...v].sort((x, y) => x - y).map((i) => [0, 1, 2].map((c) => (g.positions[3 * i + c] + g.centre[c]).toFixed(4)).join()).join(';')));
    };
    const before = meshes(cold.geometry);
    const kept = [...meshes(a)].filter((m) => before.has(m)).length;
    assert.ok(kept > 100, `some panels are unchanged by the kink change (${kept})`);
    assert.equal(shown.after.geometry_reused_panels, 0, 'a fresh session measures every panel');
    assert.ok(warm.after.geometry_reused_panels >= kept, `every unchanged panel's deviations re-used (${warm.after.geometry_reused_panels} of ${kept})`);
    t.diagnostic(`facade after a kink change to ${kink * 1.5}°: ${warm.after.geometry_reused_panels} of 400 panels' deviations re-used; render geometry ${(warm.after.geometry * 1000).toFixed(1)} ms, the same paneling drawn afresh ${(shown.after.geometry * 1000).toFixed(1)} ms`);
  } finally {
    s.free();
    fresh.free();
  }
});
