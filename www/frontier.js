// The cost–quality frontier in the page (SPEC sections 7 and 8): its chart (drawFrontierChart,
// also used by the presentation mode), its CSV, and the frontier panel's actions — computing
// it in one worker per core with each point's progress shown and cancellable, showing a point
// without the solver, loading a FRONTIER.json checked against the loaded model.

const SVG = 'http://www.w3.org/2000/svg';
export const PALETTE = ['#2563eb', '#dc2626', '#059669', '#d97706', '#7c3aed', '#0891b2', '#db2777', '#4b5563'];
const fmt = (x, d = 1) => (x == null || !Number.isFinite(x) ? '–' : Number(x).toFixed(d));

function el(tag, attrs = {}, parent = null) {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  parent?.appendChild(e);
  return e;
}

/// Round tick values over [lo, hi] (about n of them).
function ticks(lo, hi, n = 5) {
  const span = hi - lo || 1;
  const step0 = span / n, mag = 10 ** Math.floor(Math.log10(step0));
  const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((s) => s >= step0) ?? step0;
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step) out.push(Number(v.toPrecision(12)));
  return out;
}

/// Savings of `cost` against `ref` as a percentage (1 − cost/ref).
const saving = (cost, ref) => (ref > 0 ? 100 * (1 - cost / ref) : null);

/// The frontier chart: cost against the kink limit, one line per divergence limit, the
/// all-custom cost and the local fit's costs as reference lines (dashed), the savings of a
/// point on hover, each point clickable (`onPick(point)`), the `shown` point highlighted. An
/// SVG that fills `element`'s width at any size. Returns the SVG (or null without points).
export function drawFrontierChart(element, frontier, { shown = null, references = {}, onPick = null } = {}) {
  element.innerHTML = '';
  const points = frontier?.points ?? [];
  if (!points.length) {
    element.innerHTML = '<div class="muted">no frontier yet</div>';
    return null;
  }
  const W = 400, H = 280, L = 50, R = 10, T = 40, B = 40;
  const svg = el('svg', { viewBox: `0 0 ${W} ${H}`, role: 'img', class: 'frontier-chart', 'data-points': points.length,
    'aria-label': 'cost against kink limit, one line per divergence limit' }, element);
  svg.style.width = '100%';
  svg.style.height = 'auto';
  const kinks = frontier.thresholds.kink_deg, divs = frontier.thresholds.divergence_mm;
  const allCustom = references.all_custom ?? frontier.all_custom_cost ?? null;
  const localOf = (p) => (typeof references.local === 'function' ? references.local(p) : references.local ?? p.local_cost ?? null);
  const k0 = Math.min(...kinks), k1 = Math.max(...kinks);
  const log = k1 / k0 >= 4;
  const fx = (k) => (log ? Math.log(k) : k);
  const X = (k) => (k1 === k0 ? (L + W - R) / 2 : L + ((fx(k) - fx(k0)) / (fx(k1) - fx(k0))) * (W - L - R));
  const costs = points.map((p) => p.total_cost);
  const locals = points.map(localOf).filter(Number.isFinite);
  let lo = Math.min(...costs, ...locals), hi = Math.max(...costs, ...locals);
  const pad = Math.max((hi - lo) * 0.08, hi * 0.01, 1e-6);
  lo -= pad; hi += pad;
  const customOnChart = Number.isFinite(allCustom) && allCustom <= hi + (hi - lo) * 0.6;
  if (customOnChart) hi = Math.max(hi, allCustom + pad);
  lo = Math.max(0, lo);
  const Y = (c) => H - B - ((c - lo) / (hi - lo || 1)) * (H - B - T);
  // Axes, grid and ticks.
  for (const v of ticks(lo, hi)) {
    el('line', { x1: L, x2: W - R, y1: Y(v), y2: Y(v), stroke: '#eee' }, svg);
    el('text', { x: L - 5, y: Y(v) + 4, 'font-size': 11, 'text-anchor': 'end', fill: '#444' }, svg).textContent = fmt(v, v >= 100 ? 0 : 1);
  }
  for (const k of kinks) {
    el('line', { x1: X(k), x2: X(k), y1: T, y2: H - B, stroke: '#f1f1f1' }, svg);
    el('text', { x: X(k), y: H - B + 15, 'font-size': 11, 'text-anchor': 'middle', fill: '#444' }, svg).textContent = `${k}°`;
  }
  el('line', { x1: L, y1: H - B, x2: W - R, y2: H - B, stroke: '#888' }, svg);
  el('line', { x1: L, y1: H - B, x2: L, y2: T, stroke: '#888' }, svg);
  el('text', { x: (L + W - R) / 2, y: H - 6, 'font-size': 12, 'text-anchor': 'middle' }, svg).textContent = `kink limit (°${log ? ', log scale' : ''})`;
  el('text', { x: 14, y: (T + H - B) / 2, 'font-size': 12, 'text-anchor': 'middle', transform: `rotate(-90 14 ${(T + H - B) / 2})` }, svg).textContent = 'total cost';
  // The all-custom reference: a line, or a note when it is far above the frontier.
  if (Number.isFinite(allCustom)) {
    if (customOnChart) {
      el('line', { x1: L, x2: W - R, y1: Y(allCustom), y2: Y(allCustom), stroke: '#6b7280', 'stroke-width': 1.5, 'stroke-dasharray': '6 4', class: 'ref-custom' }, svg);
      el('text', { x: W - R - 2, y: Y(allCustom) - 4, 'font-size': 11, 'text-anchor': 'end', fill: '#6b7280' }, svg).textContent = `all custom ${fmt(allCustom)}`;
    } else {
      el('text', { x: L + 4, y: T - 6, 'font-size': 11, fill: '#6b7280', class: 'ref-custom' }, svg).textContent = `all custom ${fmt(allCustom)} (above the chart)`;
    }
  }
  // One line per divergence, its local-fit reference dashed in the same colour.
  const tip = el('text', { x: L + 4, y: T - 22, 'font-size': 12, fill: '#111', class: 'tip' }, svg);
  const defaultTip = 'hover a point for its savings; click to show it';
  tip.textContent = defaultTip;
  divs.forEach((d, j) => {
    const colour = PALETTE[j % PALETTE.length];
    const row = points.filter((p) => p.divergence_mm === d).sort((a, b) => a.kink_deg - b.kink_deg);
    if (!row.length) return;
    const loc = row.filter((p) => Number.isFinite(localOf(p)));
    if (loc.length) {
      el('polyline', { points: loc.map((p) => `${X(p.kink_deg)},${Y(localOf(p))}`).join(' '), fill: 'none', stroke: colour, 'stroke-opacity': 0.55,
        'stroke-width': 1.5, 'stroke-dasharray': '3 3', class: 'ref-local', 'data-divergence': d }, svg);
    }
    el('polyline', { points: row.map((p) => `${X(p.kink_deg)},${Y(p.total_cost)}`).join(' '), fill: 'none', stroke: colour, 'stroke-width': 3,
      class: 'line', 'data-divergence': d }, svg);
    // Legend, top right.
    const lx = W - R - 80, ly = T + 4 + 16 * j;
    el('line', { x1: lx, x2: lx + 18, y1: ly, y2: ly, stroke: colour, 'stroke-width': 3 }, svg);
    el('text', { x: lx + 22, y: ly + 4, 'font-size': 11 }, svg).textContent = `≤ ${d} mm`;
  });
  if (locals.length) {
    const ly = T + 4 + 16 * divs.length;
    el('line', { x1: W - R - 80, x2: W - R - 62, y1: ly, y2: ly, stroke: '#555', 'stroke-dasharray': '3 3' }, svg);
    el('text', { x: W - R - 58, y: ly + 4, 'font-size': 11 }, svg).textContent = 'local fit';
  }
  const isShown = (p) => shown && p.kink_deg === shown.kink_deg && p.divergence_mm === shown.divergence_mm;
  for (const p of points) {
    const colour = PALETTE[Math.max(0, divs.indexOf(p.divergence_mm)) % PALETTE.length];
    const sel = isShown(p);
    if (sel) el('circle', { cx: X(p.kink_deg), cy: Y(p.total_cost), r: 11, fill: 'none', stroke: '#111', 'stroke-width': 2.5, class: 'shown-ring' }, svg);
    const c = el('circle', { cx: X(p.kink_deg), cy: Y(p.total_cost), r: 6.5, fill: p.valid ? colour : '#fff', stroke: sel ? '#111' : colour,
      'stroke-width': 2, class: `pt${sel ? ' sel' : ''}`, 'data-kink': p.kink_deg, 'data-divergence': p.divergence_mm, 'data-cost': p.total_cost, tabindex: 0 }, svg);
    c.style.cursor = 'pointer';
    const local = localOf(p);
    const text = `kink ≤ ${p.kink_deg}°, divergence ≤ ${p.divergence_mm} mm: cost ${fmt(p.total_cost)}` +
      (Number.isFinite(allCustom) ? ` · saves ${fmt(saving(p.total_cost, allCustom))}% vs all custom` : '') +
      (Number.isFinite(local) ? `, ${fmt(saving(p.total_cost, local))}% vs local fit` : '') + (p.valid ? '' : ' · NOT valid');
    el('title', {}, c).textContent = text;
    c.addEventListener('mouseenter', () => { tip.textContent = text; });
    c.addEventListener('mouseleave', () => { tip.textContent = defaultTip; });
    if (onPick) {
      c.addEventListener('click', () => onPick(p));
      c.addEventListener('keydown', (e) => { if (e.key === 'Enter' || e.key === ' ') onPick(p); });
    }
  }
  if (frontier.partial) el('text', { x: L + 4, y: H - B - 6, 'font-size': 11, fill: '#b45309' }, svg).textContent = `partial: ${points.length} of ${kinks.length * divs.length} points`;
  return svg;
}

const TYPES = ['plane', 'cylinder', 'cone', 'paraboloid', 'torus', 'cubic', 'custom'];

/// One row per point, the columns of `paneling frontier --csv`.
export function frontierCsv(f) {
  let s = 'kink_deg,divergence_mm,total_cost,all_custom_cost,savings,molds,panels';
  for (const t of TYPES) s += `,molds_${t},panels_${t}`;
  s += ',max_kink_deg,max_divergence_mm,max_deviation_mm,valid,cold_cost,paneling\n';
  const sum = (o) => Object.values(o ?? {}).reduce((a, b) => a + b, 0);
  for (const p of f.points) {
    const m = p.summary;
    const savings = f.all_custom_cost > 0 ? 1 - p.total_cost / f.all_custom_cost : 0;
    s += `${p.kink_deg},${p.divergence_mm},${p.total_cost},${f.all_custom_cost},${savings},${sum(m.molds_by_type)},${sum(m.panels_by_type)}`;
    for (const t of TYPES) s += `,${m.molds_by_type[t] ?? 0},${m.panels_by_type[t] ?? 0}`;
    s += `,${m.max_kink_deg},${m.max_divergence_mm},${m.max_deviation_mm},${p.valid},${p.cold_cost},${p.paneling}\n`;
  }
  return s;
}

/// A list of positive numbers from text ("0.25, 0.5 1") or an array: sorted, without repeats.
export function parseList(v, what) {
  const list = (Array.isArray(v) ? v : String(v ?? '').split(/[\s,;]+/).filter(Boolean)).map(Number);
  if (!list.length) throw new Error(`frontier: give at least one ${what}`);
  const bad = list.find((x) => !(Number.isFinite(x) && x > 0));
  if (bad !== undefined) throw new Error(`frontier: ${what} must be positive numbers, got ${bad}`);
  return [...new Set(list)].sort((a, b) => a - b);
}

/// The solve options of frontier point `pt` (the frontier's settings, a preset's name where
/// its table is the preset's).
export function pointOptions(f, pt, presets = {}) {
  const t = f.cost_table;
  const preset = presets[t?.name] && JSON.stringify(presets[t.name]) === JSON.stringify(t) ? t.name : null;
  return { kink_deg: pt.kink_deg, divergence_mm: pt.divergence_mm, deviation_mm: f.deviation_mm, costs: preset ?? structuredClone(t),
    types: [...f.types], seam_samples: f.seam_samples, sharp_auto_deg: f.sharp_auto_deg, seed: f.seed };
}

/// The frontier panel's actions over main.js's state and helpers: {compute(options), show(point),
/// load(objectOrText), stop(), pointAt(options), candidates(options), redraw()}.
export function makeFrontier({ app, $, params, setStatus, fail, isCancel, stopSolve, uiOptions, newWorker, showReply, autosave }) {
  const emit = () => document.dispatchEvent(new CustomEvent('paneling:frontier', { detail: app.frontier }));

  function redraw() {
    const f = app.frontier;
    drawFrontierChart($('frontier-chart'), f, { shown: app.frontierShown, onPick: (p) => show(p).catch(() => {}) });
    $('frontier-export').hidden = !f;
    $('frontier-info').textContent = f
      ? `${f.points.length} point${f.points.length === 1 ? '' : 's'}${f.partial ? ' (partial)' : ''}, ${f.panelings.length} distinct panelings; the sliders snap to its grid`
      : '';
  }

  function set(f) {
    app.frontier = f;
    app.frontierShown = null;
    redraw();
    emit();
  }

  /// Whether the frontier was computed with options `o`'s settings (all but kink and divergence).
  function sameSettings(f, o) {
    const table = typeof o.costs === 'string' ? app.presets[o.costs] : o.costs;
    return !!f && f.deviation_mm === o.deviation_mm && JSON.stringify(table) === JSON.stringify(f.cost_table) &&
      JSON.stringify([...f.types].sort()) === JSON.stringify([...(o.types ?? [])].sort()) && (f.sharp_auto_deg ?? null) === (o.sharp_auto_deg ?? null);
  }

  /// The frontier point at `o`'s thresholds (same settings), or null.
  function pointAt(o) {
    const f = app.frontier;
    if (!sameSettings(f, o)) return null;
    return f.points.find((p) => p.kink_deg === o.kink_deg && p.divergence_mm === o.divergence_mm) ?? null;
  }

  /// The frontier points valid at thresholds no looser than `o`'s, as solve candidates.
  function candidates(o) {
    const f = app.frontier;
    if (!sameSettings(f, o)) return [];
    const pts = f.points.filter((p) => p.valid && p.kink_deg <= o.kink_deg && p.divergence_mm <= o.divergence_mm)
      .sort((a, b) => a.total_cost - b.total_cost).slice(0, 2);
    return pts.map((p) => ({ kink_deg: p.kink_deg, divergence_mm: p.divergence_mm, deviation_mm: f.deviation_mm, total_cost: p.total_cost, paneling: f.panelings[p.paneling] }));
  }

  function renderProgress(run) {
    const ol = $('frontier-progress');
    ol.innerHTML = '';
    run.items = run.grid.map((g, i) => {
      const li = document.createElement('li');
      li.dataset.state = 'queued';
      li.dataset.index = i;
      li.innerHTML = `<span class="what"></span> <progress max="1" value="0"></progress> <span class="state">queued</span> <button type="button" title="cancel this point">×</button>`;
      li.querySelector('.what').textContent = `${g.kink_deg}°, ${g.divergence_mm} mm`;
      li.querySelector('button').onclick = () => cancelPoint(run, i);
      ol.appendChild(li);
      return li;
    });
  }

  function mark(run, i, state, fraction = null) {
    const li = run.items[i];
    if (!li) return;
    li.dataset.state = state;
    li.querySelector('.state').textContent = state === 'solving' && fraction != null ? `${Math.round(100 * fraction)}%` : state;
    if (fraction != null) li.querySelector('progress').value = fraction;
    if (state === 'done') li.querySelector('progress').value = 1;
    if (state !== 'queued' && state !== 'solving') li.querySelector('button').hidden = true;
  }

  function cancelPoint(run, i) {
    if (run.state[i] === 'queued') { run.state[i] = 'cancelled'; mark(run, i, 'cancelled'); return; }
    if (run.state[i] === 'solving') {
      run.state[i] = 'cancelled';
      mark(run, i, 'cancelled');
      run.owner[i]?.restart(new Error('cancelled: this point'));
    }
  }

  /// Stops a running frontier: its finished points are kept (merged into a partial frontier).
  function stop() {
    const run = app.frontierRun;
    if (!run) return;
    run.cancelled = true;
    for (const w of run.workers) w.terminate(new Error('cancelled'));
  }

  async function compute(options = {}) {
    if (!app.worker.input) throw fail(new Error('nothing loaded: pick an example or drop files first'));
    let kinks, divs;
    try {
      kinks = parseList(options.kink_deg ?? $('frontier-kinks').value, 'kink limits');
      divs = parseList(options.divergence_mm ?? $('frontier-divergences').value, 'divergence limits');
      if (kinks.length * divs.length > 64) throw new Error(`frontier: ${kinks.length * divs.length} points asked for, at most 64`);
    } catch (e) { throw fail(e); }
    stopSolve('cancelled: frontier started');
    stop();
    const { kink_deg: _k, divergence_mm: _d, ...rest } = options;
    const base = { ...uiOptions(), ...rest };
    delete base.kink_deg;
    delete base.divergence_mm;
    const grid = divs.flatMap((d) => kinks.map((k) => ({ kink_deg: k, divergence_mm: d })));
    const cap = Number(params.get('workers')) || navigator.hardwareConcurrency || 2;
    const n = Math.max(1, Math.min(cap, grid.length, 16));
    const input = app.worker.input;
    const workers = Array.from({ length: n }, () => { const w = newWorker(); w.input = input; return w; });
    const run = { workers, grid, points: grid.map(() => null), state: grid.map(() => 'queued'), owner: [], cancelled: false, items: [] };
    app.frontierRun = run;
    renderProgress(run);
    const t0 = performance.now();
    let done = 0;
    const status = () => setStatus('solving', `frontier ${done}/${grid.length} points (${n} worker${n === 1 ? '' : 's'})`, done / grid.length);
    status();
    let next = 0;
    try {
      await Promise.all(workers.map(async (w) => {
        while (!run.cancelled) {
          while (next < grid.length && run.state[next] !== 'queued') next++;
          if (next >= grid.length) return;
          const i = next++;
          run.state[i] = 'solving';
          run.owner[i] = w;
          mark(run, i, 'solving', 0);
          try {
            const r = await w.frontierPoint({ ...base, ...grid[i] }, (stage, f) => { if (run.state[i] === 'solving') mark(run, i, 'solving', f); });
            run.points[i] = r.point;
            run.state[i] = 'done';
            mark(run, i, 'done');
            done++;
            if (!run.cancelled) status();
          } catch (e) {
            if (run.cancelled || run.state[i] === 'cancelled') { run.state[i] = 'cancelled'; mark(run, i, 'cancelled'); continue; }
            throw e;
          }
        }
      }));
    } catch (e) {
      stop();
      if (app.frontierRun === run) app.frontierRun = null;
      for (let i = 0; i < grid.length; i++) if (run.state[i] !== 'done') mark(run, i, 'cancelled');
      if (!isCancel(e)) fail(e);
      throw e;
    }
    for (const w of workers) w.terminate();
    if (app.frontierRun === run) app.frontierRun = null;
    for (let i = 0; i < grid.length; i++) if (run.state[i] !== 'done') { run.state[i] = 'cancelled'; mark(run, i, 'cancelled'); }
    if (app.worker.input !== input) throw new Error('cancelled: a new input was loaded');
    const finished = run.points.filter(Boolean);
    if (!finished.length) {
      setStatus(app.report ? 'done' : 'idle', 'frontier cancelled before any point finished');
      throw new Error('cancelled: no frontier point finished');
    }
    const f = await app.worker.frontierMerge(base, finished, { kink_deg: kinks, divergence_mm: divs }).catch((e) => { throw fail(e); });
    set(f);
    const s = ((performance.now() - t0) / 1000).toFixed(1);
    setStatus('done', f.partial ? `frontier cancelled: ${finished.length} of ${grid.length} points kept (partial)` : `frontier of ${grid.length} points in ${s} s (${n} worker${n === 1 ? '' : 's'})`);
    app.metrics.frontiers.push({ points: grid.length, workers: n, seconds: Number(s), partial: f.partial });
    await autosave({ now: true });
    return f;
  }

  /// Shows frontier point `point` ({kink_deg, divergence_mm}) without the solver.
  async function show(point) {
    const f = app.frontier;
    if (!f) throw fail(new Error('show: no frontier yet (compute or load one first)'));
    const pt = f.points.find((p) => p.kink_deg === Number(point?.kink_deg) && p.divergence_mm === Number(point?.divergence_mm));
    if (!pt) {
      throw fail(new Error(`show: kink ${point?.kink_deg}°, divergence ${point?.divergence_mm} mm is not a point of the frontier (kink ${f.thresholds.kink_deg.join(', ')}°; divergence ${f.thresholds.divergence_mm.join(', ')} mm${f.partial ? '; partial' : ''})`));
    }
    const opts = pointOptions(f, pt, app.presets);
    stopSolve('superseded by a frontier point');
    const token = {};
    app.solving = token;
    try {
      const r = await app.worker.showPaneling(f.panelings[pt.paneling], opts);
      if (app.solving !== token) throw new Error('superseded');
      app.solving = null;
      app.frontierShown = pt;
      const summary = await showReply(r, opts, { point: pt });
      redraw();
      setStatus('done', `showing the frontier point kink ≤ ${pt.kink_deg}°, divergence ≤ ${pt.divergence_mm} mm (no solve)`);
      autosave({ now: true });
      return summary;
    } catch (e) {
      if (app.solving === token) app.solving = null;
      if (!isCancel(e)) fail(e);
      throw e;
    }
  }

  /// Installs a frontier (object or FRONTIER.json text) for the loaded model.
  async function load(x) {
    if (!app.worker.input) throw fail(new Error('load frontier: nothing loaded: pick an example or drop files first'));
    let text = x;
    if (typeof x !== 'string') {
      try { text = JSON.stringify(x); } catch (e) { throw fail(new Error(`load frontier: not a frontier object (${e.message})`)); }
    }
    if (text == null) throw fail(new Error('load frontier: nothing given'));
    const f = await app.worker.checkFrontier(text, uiOptions()).catch((e) => { throw fail(new Error(`load frontier: ${e.message}`)); });
    set(f);
    setStatus('done', `loaded a frontier of ${f.points.length} points${f.partial ? ' (partial)' : ''}`);
    await autosave({ now: true });
    return f;
  }

  return { compute, show, load, stop, pointAt, candidates, redraw, set };
}
