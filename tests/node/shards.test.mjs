// One solve split over workers gives the report of a one-worker solve and of the native CLI
// with 1 and 2 threads. The worker build from dist/ is loaded in Node; a solving Session and
// 1 or 3 helper Sessions stand in for the page's workers (in the page, www/worker.js and its
// ports do what `dispatch` does here: the helpers get the solve's options, the fits ahead of the
// jobs that need them, and their chunks, and their results come back a while later). Reports are compared as JSON
// with `seconds` left out, bit for bit. Needs `npm run build` (dist/) and cargo.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { smallInput } from '../browser/helpers.mjs';
import { setup } from './wasm-cli.mjs';

const env = setup('paneling-shards-');
const native = (...args) => env.native(...args);

/// The report's JSON text without its `seconds` (the only part that may differ).
const canonical = (report) => JSON.stringify(report, (k, v) => (k === 'seconds' ? undefined : v));

/// `workers` Sessions with `load(session)` applied; returns {solve(options) → report, stats}.
/// The helpers answer the solving Session's messages a turn of the event loop later each, as
/// the page's ports do (src/web/schedule.rs: 'context', 'job', 'revoke' → 'started', 'done').
function pool(workers, load) {
  const [main, ...helpers] = Array.from({ length: workers }, () => { const s = new env.wasm.Session(); load(s); return s; });
  const stats = { jobs: 0, contexts: 0, revoked: 0 };
  let arrivals = [];
  let wake = null;
  let token = 1;
  const arrive = (a) => { arrivals.push(a); wake?.(); };
  const queues = helpers.map(() => ({ chain: Promise.resolve(), revoked: new Set() }));
  const tick = () => new Promise((r) => setImmediate(r));
  const dispatch = {
    helpers: () => helpers.length,
    token: () => token++,
    send(i, m) {
      const q = queues[i];
      if (m.type === 'revoke') { q.revoked.add(`${m.token}:${m.chunk}`); stats.revoked++; return 1; }
      if (m.type === 'context') stats.contexts++;
      else stats.jobs++;
      q.chain = q.chain.then(tick).then(() => {
        if (m.type === 'context') { helpers[i].shard_context(new Uint8Array(m.bytes), new Float64Array(m.shares)); return; }
        if (q.revoked.delete(`${m.token}:${m.chunk}`)) return;
        arrive({ helper: i, type: 'started', token: m.token, chunk: m.chunk });
        arrive({ helper: i, type: 'done', token: m.token, chunk: m.chunk, bytes: helpers[i].shard_run(new Uint8Array(m.bytes)) });
      });
      return 1;
    },
    take: () => { const a = arrivals; arrivals = []; return a; },
    next: () => (arrivals.length ? Promise.resolve() : new Promise((r) => { wake = () => { wake = null; r(); }; })),
    nextWithin: (ms) => (arrivals.length ? Promise.resolve() : new Promise((r) => {
      const t = setTimeout(() => { wake = null; r(); }, ms);
      wake = () => { clearTimeout(t); wake = null; r(); };
    })),
    pause: tick,
    stats: () => {},
  };
  return {
    stats,
    async solve(options = {}) {
      for (const h of helpers) h.shard_problem(JSON.stringify(options));
      const task = main.solve_task(JSON.stringify(options));
      const done = await env.wasm.run_solve(task, () => {}, dispatch, 'key');
      await Promise.all(queues.map((q) => q.chain));
      return JSON.parse(new TextDecoder().decode(main.finish_solve(done).report));
    },
    free() { for (const s of [main, ...helpers]) s.free(); },
  };
}

async function solveOn(workers, load, runs) {
  const p = pool(workers, load);
  try {
    const out = [];
    for (const o of runs) out.push(canonical(await p.solve(o)));
    return { reports: out, stats: p.stats };
  } finally {
    p.free();
  }
}

test('a small patch: 1, 2 and 4 workers and the CLI with 1 and 2 threads give one report', async () => {
  const { surface, layout } = smallInput(6, 4);
  fs.writeFileSync(path.join(env.dir, 'patch.obj'), surface);
  fs.writeFileSync(path.join(env.dir, 'patch-layout.obj'), layout);
  const load = (s) => { s.add_file('patch.obj', Buffer.from(surface)); s.add_file('patch-layout.obj', Buffer.from(layout)); s.load_files('patch.obj', undefined); };
  const nat = [1, 2].map((t) => {
    native('--threads', String(t), 'solve', '--surface', 'patch.obj', '--layout', 'patch-layout.obj', '--seed', '7', '--out', `patch-${t}.json`);
    return canonical(JSON.parse(fs.readFileSync(path.join(env.dir, `patch-${t}.json`), 'utf8')));
  });
  assert.equal(nat[0], nat[1], 'the CLI with 1 and 2 threads');
  for (const workers of [1, 2, 4]) {
    const { reports, stats } = await solveOn(workers, load, [{ seed: 7 }]);
    assert.equal(reports[0], nat[0], `${workers} worker(s) against the CLI`);
    if (workers > 1) assert.ok(stats.jobs >= workers - 1, `the solve was split (${JSON.stringify(stats)})`);
  }
});

test('facade, cold and warm (kink 1° → 1.5°): 1, 2 and 4 workers and the CLI give one report', async () => {
  native('example', 'facade', '--out', 'facade');
  const nat = [1, 2].map((t) => {
    native('--threads', String(t), 'solve', 'facade/project.paneling.json', '--out', `facade-${t}.json`);
    return canonical(JSON.parse(fs.readFileSync(path.join(env.dir, `facade-${t}.json`), 'utf8')));
  });
  assert.equal(nat[0], nat[1], 'the CLI with 1 and 2 threads');
  const load = (s) => s.load_example('facade');
  const runs = [{}, { kink_deg: 1.5, warm: true }];
  const one = await solveOn(1, load, runs);
  assert.equal(one.reports[0], nat[0], 'one worker against the CLI');
  for (const workers of [2, 4]) {
    const { reports, stats } = await solveOn(workers, load, runs);
    assert.equal(reports[0], nat[0], `${workers} workers, cold, against the CLI`);
    assert.equal(reports[1], one.reports[1], `${workers} workers, warm re-solve, against one worker`);
    assert.ok(stats.contexts >= 2 && stats.jobs >= 3 * (workers - 1), `fits, coverage and refits went to the helpers (${JSON.stringify(stats)})`);
  }
});
