// The page side of the solver worker: requests with ids and promises, progress callbacks,
// cancel = terminate + respawn, and re-feeding the kept input bytes to a fresh worker. A worker
// made with `helpers: N` splits each solve over N more workers (www/shards.js).
import { ShardPool } from './shards.js';

let nextId = 1;

/// Solver runs requested from any worker of the page (solves, frontier points, comparisons);
/// showing a stored paneling is not one. `metrics().solver_runs` reads it.
export const counters = { solver_runs: 0 };

const WASM_URL = new URL('./pkg/paneling_worker_bg.wasm', import.meta.url);
let compiled = null;

/// The solver's wasm module, compiled once per page (streaming, off the main thread) and posted
/// to every worker — the first one, its respawns after a cancel or a crash, the frontier's — which
/// then only instantiates it. Resolves to null when the page cannot compile it (a host that
/// serves .wasm with another MIME type, say): each worker then fetches and compiles it itself
/// and reports any failure.
export function solverModule() {
  compiled ??= WebAssembly.compileStreaming(fetch(WASM_URL))
    .catch(() => fetch(WASM_URL).then((r) => {
      if (!r.ok) throw new Error(`${r.status} ${r.statusText}`);
      return r.arrayBuffer();
    }).then((b) => WebAssembly.compile(b)))
    .catch((e) => { console.warn('the page could not compile the solver; each worker compiles its own:', e); return null; });
  return compiled;
}

function startWorker() {
  const w = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
  // The worker waits for this first message; requests posted before it queue up there.
  solverModule().then((module) => w.postMessage({ type: 'init', module }));
  return w;
}

/// Progress reaches the page at most every PROGRESS_MS (the latest of each interval, the first
/// at once): the worker reports every 1% of a stage, and each status change costs the page a
/// repaint and a composite of the whole window, in software on a machine without a GPU, taken
/// from the cores the solve runs on (docs/performance.md, "One solve over every core"): four a
/// second keep the bar moving for a fraction of that. `cancel()` drops a pending one (the
/// request has ended).
export const PROGRESS_MS = 250;
export function throttled(f) {
  let last = -Infinity, timer = null, args = null;
  const fire = () => { timer = null; last = performance.now(); f(...args); };
  const g = (...a) => {
    args = a;
    if (timer) return;
    const wait = last + PROGRESS_MS - performance.now();
    if (wait <= 0) fire();
    else timer = setTimeout(fire, Math.ceil(wait));
  };
  g.cancel = () => { clearTimeout(timer); timer = null; };
  return g;
}

export class SolverWorker {
  /// onCrash(message, hadPending) is called when the worker panics or dies (it is respawned
  /// already). `helpers`: how many more workers each solve is split over (0: none), started
  /// with the first solve when `lazyHelpers`.
  constructor({ onCrash, helpers = 0, lazyHelpers = false } = {}) {
    this.onCrash = onCrash ?? (() => {});
    // A helper's crash costs its shard a rerun, not an error on the page.
    this.shards = helpers > 0 ? new ShardPool(helpers, () => new SolverWorker({ onCrash: (msg) => console.warn('a solver helper restarted:', msg) }), { lazy: lazyHelpers }) : null;
    this.input = null;      // what the page last loaded: {type, name} or {type, files, roles}
    this.loaded = null;     // the input this worker instance has loaded
    this.generation = 0;    // bumped by every restart: work begun before it is stale
    this.reason = null;     // why the last restart happened
    this.onRestart = null;  // called after every restart (a helper's pool joins it again)
    this.onBusy = null;     // a helper's chunks running: onBusy(0 | 1)
    this.spawn();
  }

  spawn() {
    this.pending = new Map();
    this.loaded = null;
    /// Resolves when this instance has started its wasm (for the page's boot marks).
    this.ready = new Promise((resolve) => { this.onReady = resolve; });
    const w = startWorker();
    this.worker = w;
    w.onmessage = (e) => this.receive(e.data);
    w.onerror = (e) => {
      e.preventDefault?.();
      this.crash(`the solver worker failed: ${e.message || 'script error'}`, this.pending.size > 0);
    };
  }

  receive(m) {
    if (m.type === 'ready') { this.onReady(); return; }
    if (m.type === 'shard-busy') { this.onBusy?.(m.running); return; }
    const p = this.pending.get(m.id);
    if (m.type === 'error' && m.panic) {
      if (p) { this.pending.delete(m.id); p.progress?.cancel(); p.reject(new Error(m.message)); }
      this.crash(m.message, !!p);
      return;
    }
    if (!p) return;
    if (m.type === 'progress') { p.progress?.(m.stage, m.fraction); return; }
    if (m.type === 'shard-stats') { this.shards?.noteStats(m); return; }
    this.pending.delete(m.id);
    p.progress?.cancel();
    if (m.type === 'error') p.reject(new Error(m.message));
    else p.resolve(m);
  }

  crash(message, hadPending) {
    this.restart(new Error(message));
    this.onCrash(message, hadPending);
  }

  /// Terminates the worker (rejecting what is in flight with `reason`) and starts a fresh one.
  restart(reason = new Error('cancelled')) {
    this.worker.terminate();
    const pending = this.pending;
    this.generation++;
    this.reason = reason;
    this.spawn();
    // The helpers drop the chunks of the solve that ended here.
    this.shards?.ownerRestarted(this);
    for (const p of pending.values()) { p.progress?.cancel(); p.reject(reason); }
    this.onRestart?.();
  }

  get busy() {
    return this.pending.size > 0;
  }

  request(msg, { transfer = [], onProgress } = {}) {
    const id = nextId++;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject, progress: onProgress && throttled(onProgress) });
      this.worker.postMessage({ ...msg, id }, transfer);
    });
  }

  /// Loads an input descriptor; the page keeps the bytes (copied, not transferred).
  async load(input) {
    this.shards?.load(input);
    const r = await this.request(input);
    this.input = input;
    this.loaded = input;
    return r;
  }

  async ensureLoaded() {
    if (this.input && this.loaded !== this.input) {
      const input = this.input;
      // Loaded behind the page, which has the input's geometry already.
      await this.request({ ...input, geometry: false });
      this.loaded = input;
    }
  }

  /// Loads the input if this instance lacks it, then sends `msg`; a restart in between rejects
  /// with the restart's reason instead of reaching the fresh worker.
  async afterLoad(msg, opts) {
    const gen = this.generation;
    await this.ensureLoaded();
    if (gen !== this.generation) throw this.reason;
    return this.request(msg, opts);
  }

  /// A solve, split over the helpers when there are any.
  solve(options, onProgress) {
    counters.solver_runs++;
    const helpers = this.shards?.size ?? 0;
    let key = '';
    if (helpers) {
      const b = this.shards.begin(this, this.input, options);
      key = b.key;
      if (b.ports.length) this.worker.postMessage({ type: 'shard-ports', ports: b.ports }, b.ports.map((p) => p.port));
    }
    return this.afterLoad({ type: 'solve', options, helpers, key }, { onProgress });
  }

  /// The side-by-side comparison: {rows} (see src/web/compare.rs).
  compare(options, methods, onProgress) {
    counters.solver_runs++;
    return this.afterLoad({ type: 'compare', options, methods }, { onProgress });
  }

  /// One frontier grid point solved cold (options hold its kink_deg and divergence_mm):
  /// {point, ms}.
  frontierPoint(options, onProgress) {
    counters.solver_runs++;
    return this.afterLoad({ type: 'frontier-point', options }, { onProgress });
  }

  /// The monotone take-over of solved points on `grid`: resolves to the frontier object.
  async frontierMerge(options, points, grid) {
    return (await this.afterLoad({ type: 'frontier-merge', options, points, grid })).frontier;
  }

  /// A stored paneling shown at `options`' thresholds, without the solver: a solve's reply.
  showPaneling(paneling, options) {
    return this.afterLoad({ type: 'show-paneling', paneling, options });
  }

  /// Checks a frontier (object or JSON text) against the loaded model: resolves to it, parsed.
  async checkFrontier(text, options) {
    return (await this.afterLoad({ type: 'frontier-check', text, options })).frontier;
  }

  async export(format, options) {
    return (await this.afterLoad({ type: 'export', format, options })).data;
  }

  /// Stops the worker for good; what is in flight rejects with `reason`.
  terminate(reason = new Error('cancelled')) {
    this.worker.terminate();
    this.shards?.terminate(reason);
    for (const p of this.pending.values()) p.reject(reason);
    this.pending.clear();
  }
}
