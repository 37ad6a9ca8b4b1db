// The page's entry module. It starts what the first paneling waits for before the page's other
// modules and the renderer load — the solver's wasm compiling (api.js, once for every worker),
// its worker, the autosaved session's read and, when there is none, the example's load in the
// worker; in a published site also its frontier, opening frame and renderer wasm — and only then
// imports main.js (the UI, the renderer), which takes them over. (Module
// requests beyond the browser's six connections per host queue up: the worker's come first.)
import { SolverWorker } from './api.js';
import { workerCount } from './shards.js';
import { loadSession } from './store.js';
import { isLink } from './state.js';
import { isPublished, MODEL_FILE, FRONTIER_FILE } from './site.js';
import { OPENING_FILE } from './opening.js';

const params = new URLSearchParams(location.search);
// A published site (its model and frontier files beside this page) or a link to a view shows
// what it names, not the autosave.
const published = isPublished();
// Crashes before main.js is up (a worker that cannot start, say) wait for its handler.
const crashes = [];
// The solving worker, and its helpers: one solve runs over one worker per core (?workers=N).
// A published demo opens on its stored panelings: its helpers start with its first solve.
const worker = new SolverWorker({ onCrash: (...a) => crashes.push(a), helpers: workerCount(params) - 1, lazyHelpers: published });
const saved = params.has('fresh') || published || isLink(params) ? Promise.resolve(null) : loadSession();
const name = params.get('example') ?? 'facade';
/// A published site's files, fetched at once: the frontier's text and the opening frame's bytes
/// (each null when missing) and why the model could not be read (null when it was).
const site = { frontier: null, opening: null, error: null };
const fetchText = (f) => fetch(f).then((r) => (r.ok ? r.text() : null), () => null);
if (published) {
  site.frontier = fetchText(FRONTIER_FILE);
  site.opening = fetch(OPENING_FILE).then((r) => (r.ok ? r.arrayBuffer() : null), () => null);
}
/// The input asked for and the worker's reply to it (a promise), or null: a session to restore,
/// or ?example=none.
const load = saved.then(async (s) => {
  if (published) {
    const r = await fetch(MODEL_FILE).catch((e) => ({ ok: false, statusText: e.message }));
    const bytes = r.ok ? await r.arrayBuffer() : null;
    if (!bytes?.byteLength) {
      site.error = `${MODEL_FILE} is ${r.ok ? 'empty' : `missing from this site (${r.status ?? ''} ${r.statusText ?? ''})`.replace(/ \)/, ')')}`;
      return null;
    }
    const input = { type: 'load-files', files: [{ name: MODEL_FILE, bytes }], roles: null };
    const reply = worker.load(input);
    reply.catch(() => {});
    return { input, reply };
  }
  if (s?.input || name === 'none') return null;
  const input = { type: 'load-example', name };
  const reply = worker.load(input);
  reply.catch(() => {}); // main.js reports it
  return { input, reply };
});

/// A published site's renderer wasm, compiled while the page's modules load (view.js takes it;
/// null elsewhere, or when it cannot be compiled here: then view.js fetches it itself).
const viewerModule = published
  ? WebAssembly.compileStreaming(fetch(new URL('./pkg/paneling_viewer_bg.wasm', import.meta.url))).catch(() => null)
  : Promise.resolve(null);

export const early = { worker, saved, load, crashes, site, viewerModule };

import('./main.js').catch((e) => {
  const li = document.createElement('li');
  li.className = 'error';
  li.textContent = `the page failed to start: ${e?.message ?? e}`;
  document.getElementById('errors')?.appendChild(li);
  const st = document.getElementById('status');
  if (st) { st.dataset.state = 'error'; document.getElementById('status-text').textContent = 'error (see above)'; }
});
