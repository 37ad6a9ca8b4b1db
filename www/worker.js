// Module web worker: runs the solver wasm (the worker build, no renderer).
// Protocol (page → worker): {id, type: 'load-example', name} | {id, type: 'load-files', files:
// [{name, bytes}], roles} | {id, type: 'solve', options} | {id, type: 'export', format, options}
// | {id, type: 'compare', options, methods} | {id, type: 'frontier-point', options} (one frontier
// grid point solved cold) | {id, type: 'frontier-merge', options, points, grid} (the monotone
// take-over: evaluation only) | {id, type: 'show-paneling', paneling, options} (a stored
// paneling evaluated at options' thresholds, no solver) | {id, type: 'frontier-check', text,
// options} | {id, type: 'debug-panic', kind: 'panic' | 'abort'}. A 'solve' with `helpers` > 0
// is split over that many other workers (src/web/schedule.rs), each reached through a
// MessagePort the page hands over beforehand and whenever a helper is respawned:
// {type: 'shard-ports', ports: [{index, port}]}. On a port the solving worker posts {type:
// 'context', id, bytes, shares} (the solve's fits), {type: 'job', token, chunk, key, bytes} and
// {type: 'revoke', token, chunk} (skip it, it runs elsewhere); the helper answers {token, chunk,
// type: 'started' | 'done' (with bytes) | 'declined' (with why)}. A helper gets its port as
// {type: 'shard-port', port} and {id, type: 'shard-problem', options, key} from the page
// (answered {id, type: 'ok'}), and tells the page {type: 'shard-busy', running} around each
// chunk; the solving worker posts {id, type: 'shard-stats', sent, reclaimed, here} after each job.
// Cancel is the page terminating this worker.
// Worker → page: {type: 'ready'} | {id, type: 'progress', stage, fraction} | {id, type:
// 'loaded', summary, geometry} | {id, type: 'result', report (JSON bytes), reportBlob (the same
// bytes as a Blob when over 1 MiB, for the page's autosave; else null), slim (JSON text of
// the report without seams and interior points), seams, geometry, ms, split (a solve's
// {map_s, stages}: the seconds its map stages took, over every worker, in all and per stage)} | {id, type:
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

// ---------------------------------------------------------------- the solving worker's side

/// Helper i's port and its number (counting every port adopted), and what arrived on the
/// ports since the solve last looked.
const ports = [];
let portGen = 0;
let arrivals = [];
let wake = null;
let nextToken = 1;
/// One turn of the event loop (a message to itself: timers are clamped when nested).
const tick = new MessageChannel();
const ticks = [];
tick.port1.onmessage = () => ticks.shift()?.();
const turn = () => new Promise((resolve) => { ticks.push(resolve); tick.port2.postMessage(0); });

function adoptPorts(list) {
  for (const { index, port } of list) {
    ports[index]?.port.close();
    const gen = ++portGen;
    ports[index] = { port, gen };
    port.onmessage = (e) => { arrivals.push({ helper: index, ...e.data }); wake?.(); };
    arrivals.push({ helper: index, type: 'port', gen });
  }
  wake?.();
}

/// Resolves at the next arrival on the ports (at once if one is waiting), or after `ms` when
/// that is not null.
function arrival(ms) {
  if (arrivals.length) return Promise.resolve();
  return new Promise((resolve) => {
    const t = ms == null ? null : setTimeout(() => { wake = null; resolve(); }, ms);
    wake = () => { clearTimeout(t); wake = null; resolve(); };
  });
}

/// The `dispatch` a split solve schedules its chunks with (src/web/schedule.rs).
function dispatcher(helpers, post) {
  return {
    helpers: () => helpers,
    token: () => nextToken++,
    send: (i, msg) => {
      const p = ports[i];
      if (!p) return -1;
      p.port.postMessage(msg, msg.bytes ? [msg.bytes.buffer] : []);
      return p.gen;
    },
    take: () => { const a = arrivals; arrivals = []; return a; },
    next: () => arrival(null),
    // The same, or after `ms` at most (a helper's chunk that may be starting, left to it a while).
    nextWithin: (ms) => arrival(ms),
    pause: turn,
    stats: (sent, reclaimed, here) => post({ type: 'shard-stats', sent, reclaimed, here }),
  };
}

async function solve(m, post) {
  const progress = (stage, fraction) => post({ type: 'progress', stage, fraction });
  const task = session.solve_task(JSON.stringify(m.options ?? {}));
  const done = await run_solve(task, progress, dispatcher(m.helpers ?? 0, post), m.key ?? '');
  return session.finish_solve(done);
}

// ---------------------------------------------------------------- a helper's side

/// The port to the solving worker this helper serves, the key of the problem it holds, and
/// the chunks it was told to skip.
let helperPort = null;
let problemKey = null;
const revoked = new Set();

function adoptHelperPort(port) {
  helperPort?.close();
  helperPort = port;
  revoked.clear();
  port.onmessage = (e) => {
    const m = e.data;
    if (m.type === 'revoke') { revoked.add(`${m.token}:${m.chunk}`); return; }
    queue = queue.then(() => onPort(port, m)).catch((err) => crashed(err, undefined));
  };
}

async function onPort(port, m) {
  await ready;
  session ??= new Session();
  // A chunk of a solving worker this helper no longer serves.
  if (port !== helperPort) return;
  if (m.type === 'context') {
    try { session.shard_context(new Uint8Array(m.bytes), new Float64Array(m.shares ?? [])); } catch (e) { console.warn('a solver helper could not take the fits:', e?.message ?? e); }
    return;
  }
  if (m.type !== 'job') return;
  // A turn of the event loop first: a revoke posted since comes in.
  await turn();
  if (revoked.delete(`${m.token}:${m.chunk}`) || port !== helperPort) return;
  const reply = (msg, transfer = []) => port.postMessage({ token: m.token, chunk: m.chunk, ...msg }, transfer);
  if (m.key !== problemKey) { reply({ type: 'declined', why: 'not-ready: this helper holds another problem' }); return; }
  reply({ type: 'started' });
  self.postMessage({ type: 'shard-busy', running: 1 });
  try {
    const bytes = session.shard_run(new Uint8Array(m.bytes));
    reply({ type: 'done', bytes }, [bytes.buffer]);
  } catch (e) {
    reply({ type: 'declined', why: String(e?.message ?? e) });
    if (e instanceof WebAssembly.RuntimeError) throw e;
  } finally {
    self.postMessage({ type: 'shard-busy', running: 0 });
  }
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
      // The surface for the page's view; not for a worker loading behind the page (a helper,
      // a sweep's worker, a respawn), which only solves.
      const geometry = m.geometry === false ? null : session.input_geometry();
      post({ type: 'loaded', summary: JSON.parse(summary), geometry }, geometry ? buffers(geometry) : []);
      // The problem, while the page starts (the first solve takes it over; its errors show there).
      try { session.prepare(); } catch { /* shown by the solve */ }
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
      post({ type: 'result', report: r.report, reportBlob, slim: r.slim, seams: r.seams, geometry: r.geometry, after: r.after, split: r.split ?? null, paneling: r.paneling, ms: performance.now() - t0 },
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
      problemKey = null;
      session.shard_problem(JSON.stringify(m.options ?? {}));
      problemKey = m.key ?? null;
      post({ type: 'ok' });
      break;
    case 'debug-panic':
      if (m.kind === 'abort') session.debug_abort();
      else debug_panic();
      break;
    default:
      throw new Error(`unknown message ${m.type}`);
  }
}

// Messages (the page's, and a helper's chunks) are handled one after another; a split solve
// awaits its helpers in between. Ports and revokes are taken at once.
let queue = Promise.resolve();

/// A failed message: its error to the page (a trap or panic: this instance is unusable).
function crashed(err, id) {
  let panic = null;
  try { panic = last_panic(); } catch { /* the instance may be gone */ }
  // A trap without a panic (abort, out of memory, stack overflow) is a crash too: the
  // instance may hold a Rust object mid-borrow and half-updated state.
  const trap = err instanceof WebAssembly.RuntimeError;
  const message = panic ? `the solver crashed: ${panic}`
    : trap ? `the solver crashed (${err.message}; out of memory?)` : String(err?.message ?? err);
  self.postMessage({ id, type: 'error', message, panic: !!panic || trap });
}

self.onmessage = (e) => {
  const t = e.data?.type;
  if (t === 'init') { start(e.data.module); return; }
  if (t === 'shard-ports') { adoptPorts(e.data.ports); return; }
  if (t === 'shard-port') { adoptHelperPort(e.data.port); return; }
  queue = queue.then(() => handle(e.data)).catch((err) => crashed(err, e.data.id));
};

ready.then(() => self.postMessage({ type: 'ready' }),
  (err) => self.postMessage({ type: 'error', message: `cannot start the solver: ${err?.message ?? err}`, panic: true }));
