// The page: wires the UI, the solver worker(s) and the view together, and exposes the
// scripting API of SPEC section 7 as window.paneling.
import { startRenderer } from './start-view.js';
import { SolverWorker, counters } from './api.js';
import * as ui from './ui.js';
import { makeAutosave } from './autosave.js';
import { VIEW_TOOL_IDS, applyViewTools } from './view-tools.js';
import { TYPE_ORDER } from './colors.js';
import { makeExport, download } from './exports.js';
import { makeFrontier, frontierCsv } from './frontier.js';
import { Known } from './known.js';
import { makeCompare, renderCompare } from './compare.js';
import { early } from './boot.js';
import { makePresent } from './present.js';
import { makeLinks } from './links.js';
import { withSurface } from './opening.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
const DEFAULT_TYPES = ['plane', 'cylinder', 'paraboloid', 'torus', 'cubic', 'cone'];

const app = {
  view: null,
  worker: null,
  inputSummary: null,
  report: null,        // the slim report shown (no seams / interior points: fast to parse)
  shown: null,         // {reportBytes, slimText, geometry, ms, options} shown
  fullReport: null,    // the full report of `shown`, parsed on demand
  solving: null,       // token of the running solve
  frontier: null,      // the frontier of the loaded model (FRONTIER.json's object) or null
  frontierRun: null,   // the frontier being computed: {workers, grid, points, state, ...}
  frontierShown: null, // the frontier point shown, or null
  known: null,         // the valid panelings solved for the loaded model (known.js)
  compared: null,      // the last comparison: {rows, options}
  needFit: true,
  presets: {},
  costPreset: 'glass',
  costTable: null,
  types: [...DEFAULT_TYPES],
  inputGeometry: null, // the loaded surface alone (drawn until the first result)
  opening: null,       // a published site's opening frame's header (opening.js), once drawn
  openingCamera: null, // the camera a published site's link names for its opening frame
  viewStarted: null,   // settles once the renderer has started (or failed to): boot()'s startView()
  // Boot marks (ms since navigation start): the page's modules evaluated, the renderer ready,
  // the example loaded in the worker, its first result received, shown; firstPaneling: the
  // first frame drawn with a result, and firstPanelingFrames: the frames drawn by then.
  metrics: { firstPaneling: null, firstPanelingFrames: null, firstResultAt: null, solves: [], after: [], split: [], frontiers: [], boot: { main: performance.now() } },
};
app.known = new Known(app.presets);

const mark = (k) => { app.metrics.boot[k] ??= Math.round(performance.now()); };
/// Resolves on the first frame drawn with a paneling (at once when there is no renderer).
let firstFrameDrawn;
app.firstFrame = new Promise((resolve) => { firstFrameDrawn = resolve; });

// ---------------------------------------------------------------- status and errors

function setStatus(state, text, fraction = null) {
  const s = $('status');
  s.dataset.state = state;
  $('status-text').textContent = text;
  const p = $('status-progress');
  p.hidden = fraction == null;
  if (fraction != null) p.value = fraction;
  $('cancel').hidden = state !== 'solving';
}

function showError(message, { status = true } = {}) {
  const li = document.createElement('li');
  li.className = 'error';
  li.innerHTML = '<span class="msg"></span><button type="button" title="dismiss">×</button>';
  li.querySelector('.msg').textContent = message;
  li.querySelector('button').onclick = () => li.remove();
  $('errors').appendChild(li);
  while ($('errors').children.length > 5) $('errors').firstChild.remove();
  if (status) setStatus('error', 'error (see above)');
}

const isCancel = (e) => /^(cancelled|superseded)/.test(e?.message ?? '');

function fail(e) {
  if (!isCancel(e)) showError(e.message ?? String(e));
  return e;
}

const onCrash = (message, hadPending) => { if (!hadPending) showError(message); };

function newWorker() {
  return new SolverWorker({ onCrash });
}

// ---------------------------------------------------------------- options and controls

const SLIDERS = [
  ['kink', 'kink_deg', '°'], ['divergence', 'divergence_mm', 'mm'], ['deviation', 'deviation_mm', 'mm'],
];

function uiOptions() {
  const o = {};
  for (const [id, key] of SLIDERS) o[key] = Number($(id).value);
  o.costs = app.costPreset === 'custom' ? structuredClone(app.costTable) : app.costPreset;
  o.types = [...app.types];
  // null: no crease detection (a marked line stays sharp).
  o.sharp_auto_deg = $('crease-auto').checked ? Number($('crease-deg').value) : null;
  return o;
}

function showSliderValues() {
  for (const [id, , unit] of SLIDERS) $(`${id}-out`).textContent = `${Number($(id).value)} ${unit}`;
}

function setControls(o) {
  for (const [id, key] of SLIDERS) {
    if (o[key] == null) continue;
    const s = $(id);
    if (o[key] > Number(s.max)) s.max = o[key];
    if (o[key] < Number(s.min)) s.min = o[key];
    s.value = o[key];
  }
  showSliderValues();
  if ('sharp_auto_deg' in o) {
    $('crease-auto').checked = o.sharp_auto_deg != null;
    if (o.sharp_auto_deg != null) $('crease-deg').value = o.sharp_auto_deg;
  }
  if (typeof o.costs === 'string') {
    app.costPreset = o.costs;
    app.costTable = structuredClone(app.presets[o.costs] ?? app.costTable);
  } else if (o.costs && typeof o.costs === 'object') {
    app.costPreset = 'custom';
    app.costTable = structuredClone(o.costs);
  }
  $('cost-preset').value = app.costPreset;
  if (app.costTable) ui.renderCostTable($('cost-table').tBodies[0], app.costTable, onCostEdit);
  if (Array.isArray(o.types)) {
    app.types = o.types.filter((t) => t !== 'custom');
    ui.renderTypes($('types'), app.types, (t) => { app.types = t; uiSolve(); });
  }
}

function onCostEdit(table) {
  app.costTable = table;
  app.costPreset = 'custom';
  $('cost-preset').value = 'custom';
  uiSolve();
}

// ---------------------------------------------------------------- showing results

function summaryOf(r) {
  return { summary: r.summary, total_cost: r.total_cost, all_custom_cost: r.all_custom_cost, savings: r.savings, valid: r.valid };
}

/// A solve reply as the page keeps it.
function resultOf(r, options) {
  // paneling: its stored form (JSON text), which puts it back in a worker without a solve;
  // generation: the main worker's instance that holds it.
  return { reportBytes: r.report, reportBlob: r.reportBlob ?? null, slimText: r.slim, geometry: r.geometry, ms: r.ms, options,
    paneling: r.paneling ?? null, generation: app.worker.generation };
}

/// The full report (SPEC section 6) of what is shown; parsed on first use. Null while a
/// published site's opening frame waits for the worker's evaluation.
function fullReport() {
  if (!app.shown?.reportBytes) return null;
  app.fullReport ??= JSON.parse(new TextDecoder().decode(app.shown.reportBytes));
  return app.fullReport;
}

function show(result, { fit = false } = {}) {
  app.shown = result;
  app.fullReport = null;
  app.report = result.slim ?? JSON.parse(result.slimText);
  result.slim = app.report;
  // The view first; the tables and plots in a task after its next frame, so neither task runs
  // long and the paneling is on screen before them.
  if (app.view) app.view.setResult(app.report, result.geometry, { fit, thresholds: app.report.thresholds });
  $('panel-info').hidden = true;
  // One task per table or plot: on a 10 000-panel result each takes tens of milliseconds.
  const t = app.report.thresholds;
  const steps = [
    () => { if (app.view) ui.renderLegend($('legend'), app.view); ui.renderStats($('stats'), app.report, result.ms); },
    () => ui.cumulativePlot($('hist-divergence'), result.geometry.sampleDivergence, { unit: 'mm', threshold: t.divergence_mm }),
    () => ui.cumulativePlot($('hist-kink'), result.geometry.sampleKink, { unit: '°', threshold: t.kink_deg }),
  ];
  return new Promise((resolve) => afterFrame(function next() {
    if (app.shown !== result) { resolve(); return; }
    steps.shift()();
    if (steps.length) { setTimeout(next, 0); return; }
    app.metrics.lastShownAt = performance.now();
    if (app.metrics.firstResultAt == null) app.metrics.firstResultAt = app.metrics.lastShownAt;
    resolve();
  }));
}

/// Runs `f` in a task after the next frame (at once-ish when no frame comes: a hidden page).
function afterFrame(f) {
  let done = false;
  const run = () => { if (!done) { done = true; f(); } };
  requestAnimationFrame(() => setTimeout(run, 0));
  setTimeout(run, 100);
}

/// `keepOpening`: the boot's load, which keeps a published site's opening frame on screen.
function showInput(r, { keepOpening = false } = {}) {
  app.inputSummary = r.summary;
  const s = r.summary;
  $('input-info').textContent = `${s.message}: ${s.surface_triangles} surface triangles, ${s.layout_faces} layout faces`;
  $('input-info').title = s.message;
  if (s.presets) for (const t of s.presets) app.presets[t.name] = t;
  setControls({ ...s.thresholds, sharp_auto_deg: s.sharp_auto_deg ?? null, costs: s.costs, types: s.types });
  app.inputGeometry = r.geometry;
  // A published site's opening frame, drawn while the worker loaded its model, stays.
  if (!(keepOpening && app.shown?.opening)) {
    app.report = null;
    app.shown = null;
    app.needFit = true;
    if (app.view) { app.view.setInput(r.geometry); ui.renderLegend($('legend'), app.view); }
    ui.renderStats($('stats'), null);
  }
  $('panel-info').hidden = true;
  app.compared = null;
  renderCompare($('compare-table'), null);
  app.known.clear();
  frontierPanel.set(null);
}

/// A published site's opening frame (opening.js's decoded file) for frontier point `point`,
/// solve options `options`: drawn at once, framed (or at `camera`); the worker's evaluation of
/// the same point replaces it later without moving the camera.
function showOpening(o, point, options, camera) {
  app.opening = o.header;
  const result = { reportBytes: null, reportBlob: null, slimText: null, slim: o.report, geometry: withSurface(o.geometry, app.inputGeometry),
    ms: 0, options, paneling: null, generation: app.worker.generation, opening: true };
  app.needFit = false;
  app.openingCamera = camera ?? null;
  show(result, { fit: !camera });
  if (camera) app.view?.setCamera(camera);
  mark('opening');
  document.dispatchEvent(new CustomEvent('paneling:shown', { detail: { point, summary: summaryOf(app.report) } }));
}

// ---------------------------------------------------------------- actions

function stopSolve(reason) {
  if (app.solving) { app.solving = null; app.worker.restart(new Error(reason)); }
}

function stopRunning(reason) {
  stopSolve(reason);
  frontierPanel.stop();
}

/// `wait: false` (the boot, which solves next and saves then) does not wait for the autosave;
/// `reply`: the worker's reply to this input's load, requested already (boot.js).
async function load(input, { wait = true, reply = null, note = null } = {}) {
  stopRunning('cancelled: a new input was loaded');
  setStatus('loading', 'loading…');
  try {
    const r = await (reply ?? app.worker.load(input));
    if (note) r.summary.message = note;
    showInput(r, { keepOpening: !!reply });
    setStatus('idle', `loaded ${r.summary.name}`);
    const saved = autosave({ now: true });
    if (wait) await saved;
    return r.summary;
  } catch (e) {
    throw fail(e);
  }
}

/// A built-in example: facade, tower, library, or gridN (a generated layout of about N panels,
/// the stress test's). `opts` as for load().
function loadExample(name, opts) {
  $('example').value = name;
  return load({ type: 'load-example', name }, opts);
}

async function loadFiles(files, roles) {
  // A .3dm: www/rhino.js (loaded on first use) turns it into a project file, loaded as one; on
  // an error nothing reaches the worker (the previous model and result stay).
  if ([...files].some((f) => /\.3dm$/i.test(f.name))) {
    setStatus('loading', 'reading the Rhino file…');
    const r = await import('./rhino.js').then((m) => m.rhinoInput(files, uiOptions())).catch((e) => { throw fail(e); });
    return load({ type: 'load-files', files: [r.file], roles: null }, { note: r.message });
  }
  const list = await Promise.all([...files].map(async (f) => ({ name: f.name, bytes: await f.arrayBuffer() })));
  return load({ type: 'load-files', files: list, roles: roles ?? null });
}

/// Shows a worker's solve (or show-paneling) reply for options `opts`: the result on screen,
/// its paneling kept among the known ones, `paneling:shown` sent. Resolves to the summary.
async function showReply(r, opts, { point = null } = {}) {
  const fit = app.needFit;
  app.needFit = false;
  if (!point) app.frontierShown = null;
  await show(resultOf(r, opts), { fit });
  app.known.remember(opts, r.paneling, app.report);
  const summary = summaryOf(app.report);
  document.dispatchEvent(new CustomEvent('paneling:shown', { detail: { point, summary } }));
  return summary;
}

/// Solves with `options` over the controls' values. Thresholds solved before (same other
/// options) show the cheapest paneling known for them, and a frontier point shows its own
/// paneling, both without the solver; otherwise a warm solve with the cheapest known panelings
/// at tighter-or-equal thresholds as candidates, so the result is never dearer than they are.
async function solve(options = {}) {
  const opts = { ...uiOptions(), ...options };
  setControls(opts);
  if (!app.worker.input) throw fail(new Error('nothing loaded: pick an example or drop files first'));
  if (frontierPanel.pointAt(opts)) return frontierPanel.show(opts);
  stopRunning('superseded by a newer solve');
  const token = {};
  app.solving = token;
  const before = app.known.solvedBefore(opts);
  setStatus('solving', before ? 'showing the cheapest paneling known for these thresholds…' : 'solving…', 0);
  try {
    let r;
    if (before) {
      r = await app.worker.showPaneling(before.paneling, opts);
    } else {
      // warm: a change of the kink threshold alone re-uses the worker's fits and registrations;
      // the candidates: the cheapest valid panelings known at tighter-or-equal thresholds.
      const candidates = [...app.known.noLooser(opts).slice(0, 2).map((k) => ({ ...k, paneling: JSON.parse(k.paneling) })), ...frontierPanel.candidates(opts)]
        .sort((a, b) => a.total_cost - b.total_cost).slice(0, 2)
        .map(({ kink_deg, divergence_mm, deviation_mm, paneling }) => ({ kink_deg, divergence_mm, deviation_mm, paneling }));
      r = await app.worker.solve({ ...opts, warm: true, candidates }, (stage, f) => {
        if (app.solving === token) setStatus('solving', `${stage}…`, f);
      });
    }
    if (app.solving !== token) throw new Error('superseded');
    app.solving = null;
    app.metrics.lastSolvedAt = performance.now();
    mark('solved');
    const summary = await showReply(r, opts);
    mark('shown');
    app.metrics.solves.push(r.ms);
    app.metrics.after.push(r.after ?? null);
    app.metrics.split.push(r.split ?? null);
    setStatus('done', before ? `the cheapest paneling known for these thresholds (no solve, ${(r.ms / 1000).toFixed(2)} s)` : `solved in ${(r.ms / 1000).toFixed(2)} s`);
    frontierPanel.redraw();
    await autosave({ now: true });
    return summary;
  } catch (e) {
    if (app.solving === token) app.solving = null;
    // A cancelled or superseded solve rejects quietly; any other error is shown.
    if (!isCancel(e)) fail(e);
    throw e;
  }
}

function cancel() {
  const running = !!app.solving || !!app.frontierRun;
  stopRunning('cancelled');
  if (running) setStatus(app.report ? 'done' : 'idle', app.report ? 'cancelled (previous result shown)' : 'cancelled');
}

function uiSolve(options) {
  solve(options).catch(() => {}); // errors are shown in the page already
}

// ---------------------------------------------------------------- frontier

const frontierPanel = makeFrontier({ app, $, params, setStatus, fail, isCancel, stopSolve, uiOptions, newWorker, showReply, autosave: (o) => autosave(o) });
const { autosave, restore } = makeAutosave({ app, $, uiOptions, setControls, applyViewToggles, renderCompare, frontierPanel, show, setStatus });

/// A slider move once a frontier exists: kink and divergence snap to its grid (within a tenth
/// of the grid value) and show that point at once; off the grid, a warm solve.
function onSliderChange(id) {
  const f = app.frontier;
  if (f && (id === 'kink' || id === 'divergence')) {
    const axis = id === 'kink' ? f.thresholds.kink_deg : f.thresholds.divergence_mm;
    const v = Number($(id).value);
    const near = axis.reduce((a, b) => (Math.abs(b - v) < Math.abs(a - v) ? b : a));
    if (Math.abs(near - v) <= Math.max(0.1 * near, Number($(id).step) || 0)) {
      $(id).value = near;
      showSliderValues();
    }
  }
  uiSolve();
}

function exportFrontier(kind) {
  const f = app.frontier;
  if (!f) throw fail(new Error('export frontier: no frontier yet'));
  const base = (app.inputSummary?.name ?? 'paneling').replace(/\.[^.]*$/, '').replace(/[^\w.-]+/g, '_');
  if (kind === 'csv') download(`${base}.frontier.csv`, frontierCsv(f), 'text/csv');
  else download(`${base}.FRONTIER.json`, JSON.stringify(f, null, 1), 'application/json');
}

const exportFile = makeExport({ app, setStatus, fail, uiOptions, isCancel });
const compare = makeCompare({ app, $, setStatus, fail, stopRunning, uiOptions, isCancel, autosave });
// Presentation mode, links to a view, publishing (publish.js and its zip library load on use).
const present = makePresent({ app, copyLink: () => links.copyLink() });
const links = makeLinks({ app, early, present, showError, setStatus, setControls, showOpening });
const publisher = () => import('./publish.js').then((m) => (publisher.p ??= m.makePublish({ app, uiOptions, setStatus, fail, views: () => present.views() })));

// ---------------------------------------------------------------- wiring

function applyViewToggles() {
  applyViewTools(app.view, showError);
  if (app.view) ui.renderLegend($('legend'), app.view);
}

function wire() {
  showSliderValues();
  for (const [id] of SLIDERS) {
    $(id).addEventListener('input', showSliderValues);
    $(id).addEventListener('change', () => onSliderChange(id));
  }
  $('crease-auto').addEventListener('change', () => uiSolve());
  $('crease-deg').addEventListener('change', () => { if ($('crease-auto').checked) uiSolve(); });
  $('example').addEventListener('change', () => loadExample($('example').value).then(() => uiSolve(), () => {}));
  $('file-input').addEventListener('change', (e) => {
    const files = [...e.target.files];
    e.target.value = '';
    loadFiles(files).then(() => uiSolve(), () => {});
  });
  $('cost-preset').addEventListener('change', () => {
    const v = $('cost-preset').value;
    app.costPreset = v;
    if (v !== 'custom') app.costTable = structuredClone(app.presets[v] ?? app.costTable);
    if (app.costTable) ui.renderCostTable($('cost-table').tBodies[0], app.costTable, onCostEdit);
    uiSolve();
  });
  $('solve').addEventListener('click', () => uiSolve());
  $('cancel').addEventListener('click', cancel);
  $('frontier').addEventListener('click', () => frontierPanel.compute().catch(() => {}));
  $('frontier-json').addEventListener('click', () => { try { exportFrontier('json'); } catch { /* shown */ } });
  $('frontier-csv').addEventListener('click', () => { try { exportFrontier('csv'); } catch { /* shown */ } });
  $('frontier-file').addEventListener('change', async (e) => {
    const file = e.target.files[0];
    e.target.value = '';
    if (file) frontierPanel.load(await file.text()).catch(() => {});
  });
  $('compare').addEventListener('click', () => compare().catch(() => {}));
  for (const b of document.querySelectorAll('[data-export]')) b.addEventListener('click', () => exportFile(b.dataset.export).catch(() => {}));
  for (const id of VIEW_TOOL_IDS) $(id).addEventListener('change', () => { applyViewToggles(); autosave(); });
  $('fit').addEventListener('click', () => app.view?.fit());
  $('present').addEventListener('click', () => present.enter());
  $('copy-link').addEventListener('click', () => links.copyLink());
  $('publish').addEventListener('click', () => publisher().then((p) => p.openDialog(), fail));
  $('panel-info').addEventListener('click', (e) => {
    if (e.target.classList.contains('close')) { $('panel-info').hidden = true; app.view?.setSelected(-1); }
  });
  // Drag and drop of files anywhere on the page.
  let depth = 0;
  document.addEventListener('dragenter', (e) => { e.preventDefault(); depth++; document.body.classList.add('dragging'); });
  document.addEventListener('dragleave', () => { if (--depth <= 0) { depth = 0; document.body.classList.remove('dragging'); } });
  document.addEventListener('dragover', (e) => e.preventDefault());
  document.addEventListener('drop', (e) => {
    e.preventDefault();
    depth = 0;
    document.body.classList.remove('dragging');
    const files = [...(e.dataTransfer?.files ?? [])];
    if (files.length) loadFiles(files).then(() => uiSolve(), () => {});
  });
  window.addEventListener('pagehide', () => autosave({ now: true }));
}

/// Starts the renderer (start-view.js); once it is up it draws whatever was loaded or solved
/// meanwhile.
const startView = () => startRenderer({ app, $, ui, early, forceWebgl2: params.get('backend') === 'webgl2', mark, applyViewToggles, showError, firstFrameDrawn });

async function boot() {
  wire();
  ui.renderTypes($('types'), app.types, (t) => { app.types = t; uiSolve(); });
  ui.renderStats($('stats'), null);
  renderCompare($('compare-table'), null);
  // boot.js started the worker, the session read and the example's load already.
  app.worker = early.worker;
  app.worker.onCrash = onCrash;
  for (const c of early.crashes.splice(0)) onCrash(...c);
  app.worker.ready.then(() => mark('worker'));
  setStatus('loading', 'starting…');
  // The renderer starts while the worker compiles, loads and solves: the first paneling waits
  // for the slower of the two, not for both in turn.
  const viewP = startView();
  app.viewStarted = viewP;
  const saved = await early.saved;
  const first = await early.load;
  if (saved?.input) {
    await viewP;
    await restore(saved);
    await links.start(null);
  } else {
    if (first) {
      $('example').value = first.input.name;
      // A published site draws its opening frame while the worker loads the model.
      links.open(first.input);
      await load(first.input, { wait: false, reply: first.reply })
        .then(() => { mark('loaded'); return links.start(solve); }, () => links.start(null)).catch(() => {});
      await viewP;
    } else {
      await viewP;
      setStatus('idle', 'ready');
      await links.start(null);
    }
  }
}

window.paneling = {
  loadExample,
  loadFiles,
  solve,
  cancel,
  report: fullReport,
  renderer: () => ({ backend: app.view?.backend ?? null, frames: app.view?.frames ?? 0 }),
  // frontier(): the current frontier or null, at once (never computes); frontier(options): computes it.
  frontier: (options) => (options === undefined ? app.frontier : frontierPanel.compute(options)),
  show: (point) => frontierPanel.show(point),
  loadFrontier: (x) => frontierPanel.load(x),
  // The View (www/view.js), for tests and the benchmark: lighting(), setMsaa(), image().
  _view: () => app.view,
  // Beyond SPEC section 7: for presentations and tests.
  export: exportFile,
  exportFrontier,
  compare,
  metrics: () => ({ ...app.metrics, solver_runs: counters.solver_runs, boot: { ...app.metrics.boot },
    workers: 1 + (app.worker?.shards?.size ?? 0), shards: { ...(app.worker?.shards?.stats ?? { jobs: 0, retries: 0 }) } }),
  // kind 'panic' (a Rust panic) or 'abort' (a trap without a panic, as out of memory gives).
  _debugPanic: (kind = 'panic') => app.worker.request({ type: 'debug-panic', kind }).catch((e) => { throw fail(e); }),
  // Stops helper worker i as a crash would: the solving worker takes back the chunks it held.
  _killHelper: (i = 0) => app.worker.shards?.kill(i),
  _types: TYPE_ORDER,
};
// SPEC section 7's state() and publish(), and presentation mode on (true) or off.
Object.assign(window.paneling, {
  state: () => links.state(),
  publish: (o) => publisher().then((p) => p.publish(o)),
  present: (on = true) => (on ? present.enter() : present.exit()),
  // For tests: the cameras of the view and of the A/B split's B side.
  _presentCameraA: () => app.view?.camera() ?? null,
  _presentCameraB: () => present.ab.viewB?.camera() ?? null,
});
window.paneling.ready = boot();
