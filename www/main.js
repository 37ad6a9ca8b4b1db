// The page: wires the UI, the solver worker(s) and the view together, and exposes the
// scripting API of SPEC section 7 as window.paneling.
import { View } from './view.js';
import { SolverWorker } from './api.js';
import * as ui from './ui.js';
import { saveSession } from './store.js';
import { TYPE_ORDER } from './colors.js';
import { makeExport } from './exports.js';
import { makeCompare, renderCompare } from './compare.js';
import { early } from './boot.js';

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
  sweepWorkers: [],
  sweepPoints: [],
  compared: null,      // the last comparison: {rows, options}
  needFit: true,
  presets: {},
  costPreset: 'glass',
  costTable: null,
  types: [...DEFAULT_TYPES],
  inputGeometry: null, // the loaded surface alone (drawn until the first result)
  // Boot marks (ms since navigation start): the page's modules evaluated, the renderer ready,
  // the example loaded in the worker, its first result received, shown; firstPaneling: the
  // first frame drawn with a result.
  metrics: { firstPaneling: null, firstResultAt: null, solves: [], after: [], boot: { main: performance.now() } },
};

const mark = (k) => { app.metrics.boot[k] ??= Math.round(performance.now()); };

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
  return { reportBytes: r.report, reportBlob: r.reportBlob ?? null, slimText: r.slim, geometry: r.geometry, ms: r.ms, options };
}

/// The full report (SPEC section 6) of what is shown; parsed on first use.
function fullReport() {
  if (!app.shown) return null;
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

function showInput(r) {
  app.inputSummary = r.summary;
  const s = r.summary;
  $('input-info').textContent = `${s.message}: ${s.surface_triangles} surface triangles, ${s.layout_faces} layout faces`;
  $('input-info').title = s.message;
  if (s.presets) for (const t of s.presets) app.presets[t.name] = t;
  setControls({ ...s.thresholds, sharp_auto_deg: s.sharp_auto_deg ?? null, costs: s.costs, types: s.types });
  app.report = null;
  app.shown = null;
  app.needFit = true;
  app.inputGeometry = r.geometry;
  if (app.view) { app.view.setInput(r.geometry); ui.renderLegend($('legend'), app.view); }
  ui.renderStats($('stats'), null);
  $('panel-info').hidden = true;
  app.compared = null;
  renderCompare($('compare-table'), null);
}

// ---------------------------------------------------------------- actions

function stopRunning(reason) {
  if (app.solving) { app.solving = null; app.worker.restart(new Error(reason)); }
  stopSweep();
}

/// `wait: false` (the boot, which solves next and saves then) does not wait for the autosave;
/// `reply`: the worker's reply to this input's load, requested already (boot.js).
async function load(input, { wait = true, reply = null, note = null } = {}) {
  stopRunning('cancelled: a new input was loaded');
  setStatus('loading', 'loading…');
  try {
    const r = await (reply ?? app.worker.load(input));
    if (note) r.summary.message = note;
    showInput(r);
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

async function solve(options = {}) {
  const opts = { ...uiOptions(), ...options };
  setControls(opts);
  if (!app.worker.input) throw fail(new Error('nothing loaded: pick an example or drop files first'));
  stopRunning('superseded by a newer solve');
  const token = {};
  app.solving = token;
  setStatus('solving', 'solving…', 0);
  try {
    // warm: a change of the kink threshold alone re-uses the worker's fits and registrations.
    const r = await app.worker.solve({ ...opts, warm: true }, (stage, f) => {
      if (app.solving === token) setStatus('solving', `${stage}…`, f);
    });
    if (app.solving !== token) throw new Error('superseded');
    app.solving = null;
    app.metrics.lastSolvedAt = performance.now();
    mark('solved');
    const fit = app.needFit;
    app.needFit = false;
    await show(resultOf(r, opts), { fit });
    mark('shown');
    app.metrics.solves.push(r.ms);
    app.metrics.after.push(r.after ?? null);
    setStatus('done', `solved in ${(r.ms / 1000).toFixed(2)} s`);
    await autosave({ now: true });
    return summaryOf(app.report);
  } catch (e) {
    if (app.solving === token) app.solving = null;
    // A cancelled or superseded solve rejects quietly; any other error is shown.
    if (!isCancel(e)) fail(e);
    throw e;
  }
}

function cancel() {
  const running = !!app.solving || app.sweepWorkers.length > 0;
  stopRunning('cancelled');
  if (running) setStatus(app.report ? 'done' : 'idle', app.report ? 'cancelled (previous result shown)' : 'cancelled');
}

function uiSolve(options) {
  solve(options).catch(() => {}); // errors are shown in the page already
}

// ---------------------------------------------------------------- sweep

function stopSweep() {
  for (const w of app.sweepWorkers) w.terminate();
  app.sweepWorkers = [];
}

async function sweep({ from = Number($('sweep-from').value), to = Number($('sweep-to').value), steps = Number($('sweep-steps').value) } = {}) {
  if (!app.worker.input) throw fail(new Error('nothing loaded: pick an example or drop files first'));
  if (!(from > 0 && to > from && steps >= 2)) throw fail(new Error(`sweep: need 0 < from < to and at least 2 steps (got ${from}, ${to}, ${steps})`));
  stopRunning('cancelled: sweep started');
  const ks = Array.from({ length: steps }, (_, i) => Number((from * (to / from) ** (i / (steps - 1))).toPrecision(3)));
  const n = Math.max(1, Math.min(navigator.hardwareConcurrency || 2, ks.length, 16));
  const base = uiOptions();
  const input = app.worker.input;
  const workers = Array.from({ length: n }, () => { const w = newWorker(); w.input = input; return w; });
  app.sweepWorkers = workers;
  app.sweepPoints = [];
  const queue = [...ks];
  let done = 0;
  setStatus('solving', `sweep 0/${ks.length} (${n} workers)`, 0);
  const redraw = () => ui.sweepPlot($('sweep-plot'), app.sweepPoints, null, pickSweepPoint);
  try {
    await Promise.all(workers.map(async (w) => {
      while (queue.length && app.sweepWorkers === workers) {
        const k = queue.shift();
        const r = await w.solve({ ...base, kink_deg: k });
        const res = resultOf(r, { ...base, kink_deg: k });
        const slim = JSON.parse(res.slimText);
        app.sweepPoints.push({ kink_deg: k, ...res, slim, report: slim });
        done++;
        setStatus('solving', `sweep ${done}/${ks.length} (${n} workers)`, done / ks.length);
        redraw();
      }
    }));
  } catch (e) {
    if (app.sweepWorkers === workers) { stopSweep(); fail(e); }
    throw e;
  } finally {
    if (app.sweepWorkers === workers) stopSweep();
  }
  if (done < ks.length) throw new Error('cancelled');
  setStatus('done', `sweep of ${ks.length} kink limits done`);
  return app.sweepPoints.map((p) => ({ kink_deg: p.kink_deg, total_cost: p.report.total_cost, max_kink_deg: p.report.summary.max_kink_deg, molds: p.report.molds.length, valid: p.report.valid }));
}

function pickSweepPoint(p) {
  setControls(p.options);
  show(p, { fit: false });
  ui.sweepPlot($('sweep-plot'), app.sweepPoints, p, pickSweepPoint);
  setStatus('done', `showing the sweep point for kink ≤ ${p.kink_deg}°`);
  autosave({ now: true });
}

const exportFile = makeExport({ app, setStatus, fail, uiOptions, isCancel });
const compare = makeCompare({ app, $, setStatus, fail, stopRunning, uiOptions, isCancel, autosave });

// ---------------------------------------------------------------- autosave

let saveTimer = 0;
/// Saves the session to IndexedDB: at once with `now` (after a load, a solve, a comparison, on
/// pagehide; the promise settles when it is stored), else debounced (view toggles). Never throws.
function autosave({ now = false } = {}) {
  clearTimeout(saveTimer);
  const save = () => {
    const v = app.view;
    return saveSession({
      version: 1,
      input: app.worker.input,
      inputSummary: app.inputSummary,
      options: uiOptions(),
      mode: $('color-mode').value, ghost: $('show-ghost').checked, seams: $('show-seams').checked, axes: $('show-axes').checked,
      camera: v ? v.camera() : null,
      result: app.shown ? {
        // store.js keeps the worker's Blob as it is, and reads it back as the bytes.
        reportBytes: app.shown.reportBlob ? { blobOf: 'Uint8Array', blob: app.shown.reportBlob } : app.shown.reportBytes,
        slimText: app.shown.slimText, geometry: app.shown.geometry, ms: app.shown.ms, options: app.shown.options,
      } : null,
      compared: app.compared ?? null,
    }).catch((e) => console.warn('autosave failed', e));
  };
  if (now) return save();
  saveTimer = setTimeout(save, 300);
  return Promise.resolve();
}

async function restore(saved) {
  app.worker.input = saved.input;
  app.inputSummary = saved.inputSummary;
  if (saved.inputSummary?.presets) for (const t of saved.inputSummary.presets) app.presets[t.name] = t;
  $('input-info').textContent = `${saved.inputSummary?.message ?? 'restored'} (restored)`;
  if (saved.input?.type === 'load-example') $('example').value = saved.input.name;
  setControls(saved.options ?? {});
  $('color-mode').value = saved.mode ?? 'type';
  $('show-ghost').checked = !!saved.ghost;
  $('show-seams').checked = saved.seams !== false;
  $('show-axes').checked = !!saved.axes;
  applyViewToggles();
  app.compared = saved.compared ?? null;
  renderCompare($('compare-table'), app.compared?.rows);
  if (saved.result) {
    show(saved.result, { fit: !saved.camera });
    app.needFit = false;
    if (saved.camera) app.view?.setCamera(saved.camera);
    setStatus('done', 'restored the last session');
  } else {
    setStatus('idle', 'restored the last input');
  }
}

// ---------------------------------------------------------------- wiring

function applyViewToggles() {
  if (!app.view) return;
  app.view.setMode($('color-mode').value);
  app.view.setGhost($('show-ghost').checked);
  app.view.setSeams($('show-seams').checked);
  app.view.setAxes($('show-axes').checked);
  ui.renderLegend($('legend'), app.view);
}

function wire() {
  showSliderValues();
  for (const [id] of SLIDERS) {
    $(id).addEventListener('input', showSliderValues);
    $(id).addEventListener('change', () => uiSolve());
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
  $('sweep').addEventListener('click', () => sweep().catch(() => {}));
  $('compare').addEventListener('click', () => compare().catch(() => {}));
  for (const b of document.querySelectorAll('[data-export]')) b.addEventListener('click', () => exportFile(b.dataset.export).catch(() => {}));
  for (const id of ['color-mode', 'show-ghost', 'show-seams', 'show-axes']) $(id).addEventListener('change', () => { applyViewToggles(); autosave(); });
  $('fit').addEventListener('click', () => app.view?.fit());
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

async function createView() {
  const force = params.get('backend') === 'webgl2';
  let canvas = $('canvas');
  try {
    return await View.create(canvas, force);
  } catch (e) {
    if (force) throw e;
    // A canvas keeps its first context type: retry WebGL2 on a fresh canvas.
    console.warn('WebGPU renderer failed, falling back to WebGL2:', e);
    const fresh = canvas.cloneNode(false);
    canvas.replaceWith(fresh);
    return View.create(fresh, true);
  }
}

/// Starts the renderer; once it is up it draws whatever was loaded or solved meanwhile.
async function startView() {
  try {
    const view = await createView();
    $('backend').textContent = view.backend === 'webgpu' ? 'WebGPU' : 'WebGL2';
    $('backend').dataset.backend = view.backend;
    view.onPick = (id) => {
      view.setSelected(id);
      ui.renderPanelInfo($('panel-info'), app.report, id);
    };
    view.onFrame = () => {
      if (app.report && app.metrics.firstPaneling == null) app.metrics.firstPaneling = performance.now();
    };
    app.view = view;
    mark('view');
    if (app.shown) view.setResult(app.report, app.shown.geometry, { fit: true, thresholds: app.report.thresholds });
    else if (app.inputGeometry) view.setInput(app.inputGeometry);
    applyViewToggles();
  } catch (e) {
    $('backend').textContent = 'no renderer';
    // The status line belongs to whatever the worker is doing meanwhile.
    showError(`graphics: ${e.message ?? e} (the solver still works; results are shown in the tables)`, { status: false });
  }
}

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
  const saved = await early.saved;
  const first = await early.load;
  if (saved?.input) {
    await viewP;
    await restore(saved);
  } else {
    if (first) {
      $('example').value = first.input.name;
      await load(first.input, { wait: false, reply: first.reply }).then(() => { mark('loaded'); return solve(); }).catch(() => {});
      await viewP;
    } else {
      await viewP;
      setStatus('idle', 'ready');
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
  // Beyond SPEC section 7: for presentations and tests.
  sweep,
  export: exportFile,
  compare,
  metrics: () => ({ ...app.metrics, boot: { ...app.metrics.boot } }),
  // kind 'panic' (a Rust panic) or 'abort' (a trap without a panic, as out of memory gives).
  _debugPanic: (kind = 'panic') => app.worker.request({ type: 'debug-panic', kind }).catch((e) => { throw fail(e); }),
  _types: TYPE_ORDER,
};
window.paneling.ready = boot();
