// Module web worker: runs the solver wasm (the worker build, no renderer).
// Protocol (page → worker): {id, type: 'load-example', name} | {id, type: 'load-files', files:
// [{name, bytes}], roles} | {id, type: 'solve', options} | {id, type: 'export', format, options}
// | {id, type: 'compare', options, methods} | {id, type: 'frontier-point', options} (one frontier
// grid point solved cold) | {id, type: 'frontier-merge', options, points, grid} (the monotone
// take-over: evaluation only) | {id, type: 'show-paneling', paneling, options} (a stored
// paneling evaluated at options' thresholds, no solver) | {id, type: 'frontier-check', text,
// options} | {id, type: 'debug-panic', kind: 'panic' | 'abort'}. A 'solve' with `helpers` > 0
// is split over that many other workers (src/web/shards.rs): while it runs, this worker posts
// {id, type: 'shard-context', context: {id, bytes, shares}} and {id, type: 'shard-jobs', token,
// jobs: [bytes]}, and the page answers the latter with {type: 'shard-results', token, results:
// [bytes]} or {type: 'shard-results', token, error}. A helper gets {id, type: 'shard-problem',
// options} | {id, type: 'shard-context', context} (both answered {id, type: 'ok'}) | {id, type:
// 'shard-run', job: bytes} (answered {id, type: 'shard-done', result: bytes}).
// Cancel is the page terminating this worker.
// Worker → page: {type: 'ready'} | {id, type: 'progress', stage, fraction} | {id, type:
// 'loaded', summary, geometry} | {id, type: 'result', report (JSON bytes), reportBlob (the same
// bytes as a Blob when over 1 MiB, for the page's autosave; else null), slim (JSON text of
// the report without seams and interior points), seams, geometry, ms} | {id, type:
// 'exported', data} | {id, type: 'compared', rows} | {id, type: 'frontier-point', point, ms} |
// {id, type: 'frontier', frontier} | {id, type: 'frontier-checked', frontier} | {id, type:
// 'error', message, panic}. A 'result' also carries `paneling` (JSON text of the stored
// paneling, SPEC section 8's form), for the page's known panelings; 'show-paneling' replies
// with a 'result' too.
// Geometry arrays are transferred. `panic: true` means this instance is unusable (a Rust panic,
// or any wasm trap such as running out of memory): the page replaces the worker.
// First message: {type: 'init', module} — the page's compiled WebAssembly.Module (api.js
// compiles it once for all workers), or null: then this worker fetches and compiles the wasm.
import init, { Session, last_panic, debug_panic, run_solve } from './pkg/paneling_worker.js';

let start;
const ready = new Promise((resolve) => { start = resolve; })
  .then((module) => init({ module_or_path: module ?? new URL('./pkg/paneling_worker_bg.wasm', import.meta.url) }));
let session = null;

function buffers(geometry) {
  const list = [];
  const walk = (o) => {
    for (const v of Object.values(o)) {
      if (ArrayBuffer.isView(v)) list.push(v.buffer);
      else if (v && typeof v === 'object') walk(v);
    }
  };
  walk(geometry);
  return list;
}

/// The split solve's requests to the page that wait for an answer, by token.
const waiting = new Map();
let nextToken = 1;

/// The `dispatch(kind, payload)` a split solve calls (see run_solve): "context" posts the fits
/// ahead; "jobs" posts the shards and returns a promise of their results.
function dispatcher(id) {
  return (kind, payload) => {
    if (kind === 'context') {
      self.postMessage({ id, type: 'shard-context', context: payload }, [payload.bytes.buffer]);
      return undefined;
    }
    const token = nextToken++;
    const jobs = [...payload];
    self.postMessage({ id, type: 'shard-jobs', token, jobs }, jobs.map((b) => b.buffer));
    return new Promise((resolve, reject) => waiting.set(token, { resolve, reject }));
  };
}

async function solve(m, post) {
  const progress = (stage, fraction) => post({ type: 'progress', stage, fraction });
  const task = session.solve_task(JSON.stringify(m.options ?? {}));
  const done = await run_solve(task, progress, dispatcher(m.id), m.helpers ?? 0);
  return session.finish_solve(done);
}

async function handle(m) {
  await ready;
  session ??= new Session();
  const post = (msg, transfer = []) => self.postMessage({ id: m.id, ...msg }, transfer);
  switch (m.type) {
    case 'load-example':
    case 'load-files': {
      let summary;
      if (m.type === 'load-example') summary = session.load_example(m.name);
      else {
        for (const f of m.files) session.add_file(f.name, new Uint8Array(f.bytes));
        summary = session.load_files(m.roles?.surface ?? undefined, m.roles?.layout ?? undefined);
      }
      const geometry = session.input_geometry();
      post({ type: 'loaded', summary: JSON.parse(summary), geometry }, buffers(geometry));
      break;
    }
    case 'solve':
    case 'show-paneling': {
      const t0 = performance.now();
      const r = m.type === 'solve'
        ? await solve(m, post)
        : session.show_paneling(typeof m.paneling === 'string' ? m.paneling : JSON.stringify(m.paneling), JSON.stringify(m.options ?? {}));
      // A Blob copy of the report for the page's autosave, made here rather than on its thread.
      const reportBlob = r.report.byteLength > (1 << 20) ? new Blob([r.report]) : null;
      post({ type: 'result', report: r.report, reportBlob, slim: r.slim, seams: r.seams, geometry: r.geometry, after: r.after, paneling: r.paneling, ms: performance.now() - t0 },
        [r.report.buffer, ...buffers(r.geometry)]);
      break;
    }
    case 'frontier-point': {
      const t0 = performance.now();
      const point = session.frontier_point(JSON.stringify(m.options ?? {}), (stage, fraction) => post({ type: 'progress', stage, fraction }));
      post({ type: 'frontier-point', point: JSON.parse(point), ms: performance.now() - t0 });
      break;
    }
    case 'frontier-merge': {
      const f = session.frontier_merge(JSON.stringify(m.options ?? {}), JSON.stringify(m.grid), JSON.stringify(m.points ?? []));
      post({ type: 'frontier', frontier: JSON.parse(f) });
      break;
    }
    case 'frontier-check': {
      const f = session.check_frontier(typeof m.text === 'string' ? m.text : JSON.stringify(m.text), JSON.stringify(m.options ?? {}));
      post({ type: 'frontier-checked', frontier: JSON.parse(f) });
      break;
    }
    case 'compare': {
      const rows = session.compare(JSON.stringify(m.options ?? {}), JSON.stringify(m.methods ?? []), (stage, fraction) =>
        post({ type: 'progress', stage, fraction }));
      post({ type: 'compared', rows: JSON.parse(rows) });
      break;
    }
    case 'export': {
      const data = session.export(m.format, JSON.stringify(m.options ?? {}));
      post({ type: 'exported', data }, ArrayBuffer.isView(data) ? [data.buffer] : []);
      break;
    }
    case 'shard-problem':
      session.shard_problem(JSON.stringify(m.options ?? {}));
      post({ type: 'ok' });
      break;
    case 'shard-context':
      session.shard_context(new Uint8Array(m.context.bytes), new Float64Array(m.context.shares ?? []));
      post({ type: 'ok' });
      break;
    case 'shard-run': {
      const result = session.shard_run(new Uint8Array(m.job));
      post({ type: 'shard-done', result }, [result.buffer]);
      break;
    }
    case 'debug-panic':
      if (m.kind === 'abort') session.debug_abort();
      else debug_panic();
      break;
    default:
      throw new Error(`unknown message ${m.type}`);
  }
}

// Messages are handled one after another (a split solve awaits its helpers in between), except
// the answers to a split solve's requests.
let queue = Promise.resolve();

self.onmessage = (e) => {
  if (e.data?.type === 'init') { start(e.data.module); return; }
  if (e.data?.type === 'shard-results') {
    const w = waiting.get(e.data.token);
    waiting.delete(e.data.token);
    if (e.data.error) w?.reject(new Error(e.data.error));
    else w?.resolve(e.data.results);
    return;
  }
  queue = queue.then(() => handle(e.data)).catch((err) => {
    let panic = null;
    try { panic = last_panic(); } catch { /* the instance may be gone */ }
    // A trap without a panic (abort, out of memory, stack overflow) is a crash too: the
    // instance may hold a Rust object mid-borrow and half-updated state.
    const trap = err instanceof WebAssembly.RuntimeError;
    const message = panic ? `the solver crashed: ${panic}`
      : trap ? `the solver crashed (${err.message}; out of memory?)` : String(err?.message ?? err);
    self.postMessage({ id: e.data.id, type: 'error', message, panic: !!panic || trap });
  });
};

ready.then(() => self.postMessage({ type: 'ready' }),
  (err) => self.postMessage({ type: 'error', message: `cannot start the solver: ${err?.message ?? err}`, panic: true }));
