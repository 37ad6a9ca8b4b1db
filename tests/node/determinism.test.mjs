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
