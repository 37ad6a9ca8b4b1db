// The page's side of one solve split over its workers (src/web/shards.rs): the solving worker
// posts the fits of the solve ('shard-context') and the shards of each map stage ('shard-jobs');
// this pool of helper workers runs them and posts the results back in order. Each helper holds
// the page's input and builds the same problem from the solve's options ('shard-problem'), so
// every shard's result is what the solving worker would have computed. A helper that dies
// mid-solve (a crash, or stopped) is respawned by its SolverWorker and given its shard again.
// Messages go through the page (no shared memory: static hosts cannot send the COOP/COEP
// headers it needs).

/// How many workers one solve uses: `?workers=N` (1: the solving worker alone), else one per
/// core up to MAX_DEFAULT (each worker holds its own copy of the problem).
const MAX_DEFAULT = 8;
export function workerCount(params = new URLSearchParams(globalThis.location?.search ?? '')) {
  const asked = Number(params.get('workers'));
  if (asked >= 1) return Math.floor(asked);
  return Math.max(1, Math.min(navigator.hardwareConcurrency || 2, MAX_DEFAULT));
}

/// Tries of one shard on respawned helpers before the solve fails.
const RETRIES = 2;

export class ShardPool {
  /// `spawn()` makes a SolverWorker (a helper). `lazy`: the helpers start with the first solve
  /// (a published demo opens on stored panelings: its helpers would only slow its first frame).
  constructor(size, spawn, { lazy = false } = {}) {
    this.count = size;
    this.spawn = spawn;
    this.helpers = [];
    if (!lazy) this.start();
    this.options = null;   // the current solve's options (JSON text)
    this.context = null;   // its fits: {id, bytes, shares}
    this.stats = { jobs: 0, retries: 0, running: 0 };
    this.epoch = 0;        // bumped by cancel(): shards of a cancelled solve are not rerun
  }

  get size() {
    return this.count;
  }

  /// Spawns the helpers (once).
  start() {
    while (this.helpers.length < this.count) {
      const w = this.spawn();
      if (this.input) w.input = this.input;
      this.helpers.push({ w, gen: -1, loaded: null, options: null, context: null, chain: Promise.resolve() });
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

  /// A split solve of `input` with `options` begins: the helpers build its problem at once.
  begin(input, options) {
    this.input = input;
    // The fits of an earlier solve are not this one's: it sends its own.
    this.context = null;
    this.start();
    const { candidates, warm, ...rest } = options ?? {};
    this.options = JSON.stringify(rest);
    for (const h of this.helpers) {
      h.w.input = input;
      this.enqueue(h, () => this.prime(h)).catch(() => {});
    }
  }

  /// Runs `f` after everything sent to helper `h` before (its messages stay in order even when
  /// a respawn makes it reload first); a failure does not stop the chain.
  enqueue(h, f) {
    const p = h.chain.then(f);
    h.chain = p.catch(() => {});
    return p;
  }

  /// Sends helper `h` what it lacks for the current solve: the input, the problem, the fits
  /// (a respawned helper, or one that loaded another input since, holds neither of the last two).
  async prime(h) {
    const w = h.w;
    await w.ensureLoaded();
    if (h.gen !== w.generation || h.loaded !== w.loaded) Object.assign(h, { gen: w.generation, loaded: w.loaded, options: null, context: null });
    if (this.options && h.options !== this.options) {
      await w.afterLoad({ type: 'shard-problem', options: JSON.parse(this.options) });
      h.options = this.options;
    }
    const c = this.context;
    if (c && h.context !== c.id) {
      await w.afterLoad({ type: 'shard-context', context: { id: c.id, bytes: c.bytes, shares: c.shares } });
      h.context = c.id;
    }
  }

  /// A request of the solving worker `owner` (a SolverWorker) during its solve.
  handle(owner, m) {
    if (m.type === 'shard-context') {
      this.context = m.context;
      for (const h of this.helpers) this.enqueue(h, () => this.prime(h)).catch(() => {});
      return;
    }
    // 'shard-jobs': shard i to helper i (mod size); the answer goes to the instance that asked.
    const asker = owner.worker;
    const answer = (msg, transfer = []) => { if (owner.worker === asker) asker.postMessage({ type: 'shard-results', token: m.token, ...msg }, transfer); };
    Promise.all(m.jobs.map((job, i) => this.run(this.helpers[i % this.size], job)))
      .then((results) => answer({ results }, results.map((r) => r.buffer)))
      .catch((e) => answer({ error: e?.message ?? String(e) }));
  }

  /// One shard on helper `h` (its bytes are copied, kept for a rerun): resolves to the result's
  /// bytes. A helper that dies while on it is respawned (SolverWorker does) and runs it again.
  async run(h, job, tries = 0) {
    this.stats.jobs++;
    const gen = h.w.generation;
    const epoch = this.epoch;
    try {
      return await this.enqueue(h, async () => {
        await this.prime(h);
        this.stats.running++;
        try {
          return (await h.w.request({ type: 'shard-run', job })).result;
        } finally {
          this.stats.running--;
        }
      });
    } catch (e) {
      const lost = /^no-context/.test(e?.message ?? '');
      if (lost) h.context = null;
      if ((lost || h.w.generation !== gen) && tries < RETRIES && epoch === this.epoch) {
        this.stats.retries++;
        return this.run(h, job, tries + 1);
      }
      throw e;
    }
  }

  /// The solve was cancelled: helpers still on its shards are stopped (and respawned).
  cancel(reason) {
    this.epoch++;
    for (const h of this.helpers) if (h.w.busy) h.w.restart(reason);
    this.context = null;
  }

  /// Stops helper `i` as a crash would (a test of the respawn): its shard runs again.
  kill(i) {
    this.helpers[i % this.size]?.w.restart(new Error('the solver worker was stopped'));
  }

  terminate(reason) {
    for (const h of this.helpers) h.w.terminate(reason);
  }
}
