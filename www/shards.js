// The page's side of one solve split over its workers (src/web/schedule.rs): a pool of helper
// workers, each holding the page's input and building the same problem as the solving worker
// from the solve's options ('shard-problem'), and joined to the solving worker by a
// MessageChannel of its own ('shard-port' / 'shard-ports'), over which the solving worker sends
// the solve's fits and chunks of each map stage and the helper answers. The page is not on that
// path: a page busy drawing delays no chunk. A helper that dies mid-solve (a crash, or stopped)
// is respawned by its SolverWorker and joined again; the solving worker takes back what it held.
// No shared memory: static hosts cannot send the COOP/COEP headers it needs.

/// How many workers one solve uses: `?workers=N` (1: the solving worker alone), else one per
/// core up to MAX_DEFAULT (each worker holds its own copy of the problem).
const MAX_DEFAULT = 8;
export function workerCount(params = new URLSearchParams(globalThis.location?.search ?? '')) {
  const asked = Number(params.get('workers'));
  if (asked >= 1) return Math.floor(asked);
  return Math.max(1, Math.min(navigator.hardwareConcurrency || 2, MAX_DEFAULT));
}

export class ShardPool {
  /// `spawn()` makes a SolverWorker (a helper). `lazy`: the helpers start with the first solve
  /// (a published demo opens on stored panelings: its helpers would only slow its first frame).
  constructor(size, spawn, { lazy = false } = {}) {
    this.count = size;
    this.spawn = spawn;
    this.helpers = [];
    this.owner = null;     // the SolverWorker whose solves the helpers serve
    this.key = null;       // the current solve's problem: its options without candidates (JSON)
    // Chunks sent to helpers, taken back from them and run by the solving worker (it counts
    // them per solve: `base` holds the earlier solves'), and the chunks running in helpers now.
    this.stats = { jobs: 0, retries: 0, running: 0, here: 0 };
    this.base = { jobs: 0, retries: 0, here: 0 };
    if (!lazy) this.start();
  }

  get size() {
    return this.count;
  }

  /// Spawns the helpers (once).
  start() {
    while (this.helpers.length < this.count) {
      const w = this.spawn();
      if (this.input) w.input = this.input;
      const h = { w, index: this.helpers.length, gen: -1, loaded: null, options: null, link: null, running: 0, chain: Promise.resolve() };
      w.onRestart = () => this.rejoin(h);
      w.onBusy = (running) => { this.stats.running += running - h.running; h.running = running; };
      this.helpers.push(h);
    }
  }

  /// The page loaded `input`: every helper loads it too (now, beside the solving worker).
  load(input) {
    this.input = input;
    for (const h of this.helpers) {
      h.w.input = input;
      this.enqueue(h, () => h.w.ensureLoaded()).catch(() => {});
    }
  }

  /// A split solve of `input` with `options` on `owner` begins: the helpers build its problem
  /// at once. Returns the problem's key and the ports of helpers not yet joined to `owner`'s
  /// worker, for the solve's message.
  begin(owner, input, options) {
    this.owner = owner;
    this.input = input;
    this.start();
    const { candidates, warm, ...rest } = options ?? {};
    this.key = JSON.stringify(rest);
    this.base = { jobs: this.stats.jobs, retries: this.stats.retries, here: this.stats.here };
    const ports = [];
    for (const h of this.helpers) {
      h.w.input = input;
      if (h.link?.owner !== owner.worker || h.link?.gen !== h.w.generation) ports.push(this.join(h));
      this.enqueue(h, () => this.prime(h)).catch(() => {});
    }
    return { key: this.key, ports };
  }

  /// A new channel between helper `h` and the owner's worker: the helper's end posted to it,
  /// the owner's end returned ({index, port}).
  join(h) {
    const c = new MessageChannel();
    h.w.worker.postMessage({ type: 'shard-port', port: c.port2 }, [c.port2]);
    h.link = { owner: this.owner.worker, gen: h.w.generation };
    return { index: h.index, port: c.port1 };
  }

  /// Helper `h` was respawned: it loads the input and builds the problem again, and the owner
  /// gets its new port (and takes back the chunks its predecessor held).
  rejoin(h) {
    h.options = null;
    this.stats.running -= h.running;
    h.running = 0;
    if (!this.owner) return;
    const p = this.join(h);
    this.owner.worker.postMessage({ type: 'shard-ports', ports: [p] }, [p.port]);
    this.enqueue(h, () => this.prime(h)).catch(() => {});
  }

  /// Runs `f` after everything sent to helper `h` before; a failure does not stop the chain.
  enqueue(h, f) {
    const p = h.chain.then(f);
    h.chain = p.catch(() => {});
    return p;
  }

  /// Sends helper `h` what it lacks for the current solve: the input and the problem.
  async prime(h) {
    const w = h.w;
    await w.ensureLoaded();
    if (h.loaded !== w.loaded || h.gen !== w.generation) Object.assign(h, { loaded: w.loaded, gen: w.generation, options: null });
    if (this.key && h.options !== this.key) {
      const key = this.key;
      await w.afterLoad({ type: 'shard-problem', options: JSON.parse(key), key });
      h.options = key;
    }
  }

  /// The owner's counts for its current solve.
  noteStats(m) {
    this.stats.jobs = this.base.jobs + m.sent;
    this.stats.retries = this.base.retries + m.reclaimed;
    this.stats.here = this.base.here + (m.here ?? 0);
  }

  /// The owner was restarted (a cancel or a crash): the helpers are joined to its new worker
  /// at once, so that they drop the cancelled solve's chunks they still hold.
  ownerRestarted(owner) {
    this.owner = owner;
    const ports = this.helpers.map((h) => this.join(h));
    if (ports.length) owner.worker.postMessage({ type: 'shard-ports', ports }, ports.map((p) => p.port));
  }

  /// Stops helper `i` as a crash would (a test of the respawn): the owner runs its chunks.
  kill(i) {
    this.helpers[i % this.size]?.w.restart(new Error('the solver worker was stopped'));
  }

  terminate(reason) {
    for (const h of this.helpers) h.w.terminate(reason);
  }
}
