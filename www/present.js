// Presentation mode: what a façade engineer shows a client. The view fills the window; a panel
// beside it (below it on a phone) holds the model's title and notes, the cost of what is shown
// (with the project's currency label and factor), its savings against all-custom panels and
// against the local fit, molds and panels by type, the frontier chart with the shown point and
// one quality slider over the frontier's points (finest left, cheapest right; ← / → step it).
// Space turns the model on a turntable, 1–9 recall saved camera views (shift+digit saves one in
// the browser, per model; the project's `presentation.views` are the views a published site
// comes with, and the browser's own override them),
// A/B splits the view between two frontier points (ab.js), Esc returns to the workbench.
// Everything shown from the project (title, notes, labels) is set as text, never as HTML.
import { sliderOrder } from './site.js';
import { TYPE_ORDER, typeColor, css } from './colors.js';
import { makeAB } from './ab.js';

const $ = (id) => document.getElementById(id);

/// Formats a cost in the project's money: × cost_factor, with the currency label.
export function money(cost, pres) {
  if (cost == null || !Number.isFinite(cost)) return '–';
  const f = pres?.cost_factor;
  const cur = pres?.currency ?? '';
  if (f) return `${cur ? `${cur} ` : ''}${Math.round(cost * f).toLocaleString('en-US')}`;
  return `${cost.toLocaleString('en-US', { maximumFractionDigits: 1 })}${cur ? ` ${cur}` : ' (cost units)'}`;
}

const pct = (x) => `${(100 * x).toFixed(0)} %`;
const sameView = (a, b) => a && b && a.kink_deg === b.kink_deg && a.divergence_mm === b.divergence_mm;

function node(tag, cls, parent, text) {
  const e = document.createElement(tag);
  if (cls) e.className = cls;
  if (text != null) e.textContent = text;
  parent?.appendChild(e);
  return e;
}

/// The presentation mode over main.js's state: `app` (view, report, inputSummary, worker),
/// `onExit` when Esc leaves it. Returns {enter, exit, on, refresh, shownPoint, toast, views}.
export function makePresent({ app, copyLink }) {
  let on = false;
  let shown = { point: null, summary: null }; // the last `paneling:shown`
  let order = [];                           // frontier points in slider order
  let chart = null;                         // frontier.js's drawFrontierChart, once imported
  let turning = 0;
  let pending = null;                       // the slider's latest wanted point
  let stored = null;                        // a site's frontier shown without its model
  const ab = makeAB({ app, money: (c) => money(c, pres()) });

  // ------------------------------------------------------------ the panel
  const panel = node('aside', null, null);
  panel.id = 'present-panel';
  panel.hidden = true;
  const title = node('h1', 'p-title', panel);
  const notes = node('p', 'p-notes', panel);
  const costBox = node('div', 'p-cost', panel);
  const total = node('div', 'p-total', costBox);
  const totalNote = node('div', 'p-total-note', costBox);
  const savings = node('div', 'p-savings', panel);
  const types = node('table', 'p-types', panel);
  const chartBox = node('div', 'p-chart', panel);
  const sliderRow = node('div', 'p-slider', panel);
  const sliderLabel = node('label', null, sliderRow);
  node('span', 'p-end', sliderLabel, 'finest');
  const slider = node('input', null, sliderLabel);
  slider.type = 'range';
  slider.min = '0';
  slider.step = '1';
  slider.id = 'present-slider';
  slider.setAttribute('aria-label', 'quality: finest to cheapest frontier point');
  node('span', 'p-end', sliderLabel, 'cheapest');
  const sliderOut = node('output', 'p-point', sliderRow);
  const buttons = node('div', 'p-buttons', panel);
  const button = (label, tip, f) => { const b = node('button', null, buttons, label); b.type = 'button'; b.title = tip; b.onclick = f; return b; };
  const abButton = button('A/B', 'two frontier points side by side, one camera', () => toggleAB());
  const turnButton = button('Turntable', 'turn the model (space)', () => toggleTurntable());
  button('Copy link', 'a link to this view', () => copyLink());
  button('Workbench', 'back to the workbench (Esc)', () => exit());
  node('div', 'p-help', panel, '← → quality · space turntable · 1–9 views (shift+digit saves) · Esc workbench');
  const toastBox = node('div', 'p-toast', null);
  toastBox.id = 'present-toast';
  toastBox.setAttribute('role', 'status');
  toastBox.hidden = true;

  /// The project's presentation object (a published site's opening frame carries it until the
  /// worker has loaded the model).
  function pres() {
    return app.inputSummary ? app.inputSummary.presentation ?? null : app.opening?.presentation ?? null;
  }

  function toast(text) {
    toastBox.textContent = text;
    toastBox.hidden = false;
    clearTimeout(toast.t);
    toast.t = setTimeout(() => { toastBox.hidden = true; }, 2200);
  }

  // ------------------------------------------------------------ contents

  function frontier() {
    return window.paneling.frontier?.() ?? stored;
  }

  function refresh() {
    if (!on) return;
    const p = pres();
    title.textContent = p?.title || app.inputSummary?.name || 'Paneling';
    notes.textContent = p?.notes ?? '';
    notes.hidden = !p?.notes;
    const r = app.report;
    const f = frontier();
    total.textContent = r ? money(r.total_cost, p) : stored ? 'the model is missing' : 'no paneling yet';
    totalNote.textContent = r ? `${r.molds.length} molds · ${r.panels.length} panels${r.valid ? '' : ' · not valid'}` : '';
    const local = shown.point?.local_cost ?? f?.points?.find((q) => sameView(q, shown.point))?.local_cost ?? null;
    const lines = [];
    if (r) lines.push(`${pct(r.savings)} less than all-custom panels (${money(r.all_custom_cost, p)})`);
    if (r && local) lines.push(`${pct(1 - r.total_cost / local)} less than the local fit (${money(local, p)})`);
    savings.replaceChildren(...lines.map((t) => node('div', null, null, t)));
    renderTypes(r);
    renderChart(f);
    renderSlider(f);
  }

  function renderTypes(r) {
    types.replaceChildren();
    if (!r) return;
    const s = r.summary;
    const head = node('tr', null, node('thead', null, types));
    for (const h of ['', 'molds', 'panels']) node('th', null, head, h);
    const body = node('tbody', null, types);
    for (const t of TYPE_ORDER.filter((x) => s.panels_by_type[x] || s.molds_by_type[x])) {
      const tr = node('tr', null, body);
      tr.dataset.type = t;
      const td = node('td', null, tr);
      node('span', 'sw', td).style.background = css(typeColor(t));
      td.append(t);
      node('td', null, tr, String(s.molds_by_type[t] ?? 0));
      node('td', null, tr, String(s.panels_by_type[t] ?? 0));
    }
  }

  function renderChart(f) {
    chartBox.hidden = !f;
    if (!f) return;
    if (!chart) {
      import('./frontier.js').then((m) => { chart = m.drawFrontierChart; renderChart(frontier()); },
        (e) => { chartBox.textContent = `frontier chart unavailable: ${e.message}`; });
      return;
    }
    // The local-fit reference is each point's own `local_cost` (the chart's default).
    chart(chartBox, f, { shown: shown.point, references: { all_custom: f.all_custom_cost ?? null }, onPick: (q) => showPoint(q) });
  }

  function renderSlider(f) {
    order = f ? sliderOrder(f.points) : [];
    sliderRow.hidden = order.length < 2;
    abButton.hidden = order.length < 2;
    slider.max = String(Math.max(0, order.length - 1));
    const i = order.findIndex((q) => sameView(q, shown.point));
    // A newer point asked for and not shown yet keeps its place on the slider.
    const waiting = pending && !sameView(pending, shown.point);
    if (i >= 0 && !waiting) slider.value = String(i);
    const q = waiting ? pending : i >= 0 ? order[i] : null;
    sliderOut.textContent = q ? `kink ≤ ${q.kink_deg}°, divergence ≤ ${q.divergence_mm} mm` : 'not a frontier point';
  }

  /// Shows frontier point `q` (no solver run); the latest wanted point wins.
  async function showPoint(q) {
    pending = q;
    try {
      await window.paneling.show(q);
    } catch (e) {
      if (pending === q) { pending = null; toast(e.message); refresh(); }
    }
  }

  slider.addEventListener('input', () => {
    const q = order[Number(slider.value)];
    if (q) { sliderOut.textContent = `kink ≤ ${q.kink_deg}°, divergence ≤ ${q.divergence_mm} mm`; showPoint(q); }
  });

  function step(d) {
    if (order.length < 2) { toast('this model has no frontier to step through'); return; }
    const i = Math.min(order.length - 1, Math.max(0, Number(slider.value) + d));
    if (i === Number(slider.value) && order.findIndex((q) => sameView(q, shown.point)) === i) return;
    slider.value = String(i);
    slider.dispatchEvent(new Event('input'));
  }

  // ------------------------------------------------------------ camera: turntable and views

  function toggleTurntable(want = !turning) {
    if (!want) { cancelAnimationFrame(turning); turning = 0; turnButton.classList.remove('on'); return; }
    turnButton.classList.add('on');
    let last = performance.now();
    // 0.026 px/ms of orbit (0.01 rad per px): about 15° a second.
    const tick = (t) => {
      const v = app.view;
      if (v) { v.v.orbit((t - last) * 0.026, 0); v.requestRender(); }
      last = t;
      turning = requestAnimationFrame(tick);
    };
    turning = requestAnimationFrame(tick);
  }

  const viewsKey = () => `paneling.views.${app.worker?.input?.name ?? app.inputSummary?.name ?? 'model'}`;
  function ownViews() {
    try { return JSON.parse(localStorage.getItem(viewsKey()) ?? '{}'); } catch { return {}; }
  }
  /// Views 1–9 of this model: the project's, overridden by those saved in this browser.
  function views() {
    return { ...(pres()?.views ?? {}), ...ownViews(), ...saveView.mem };
  }
  function saveView(n) {
    if (!app.view) return;
    const own = ownViews();
    own[n] = app.view.camera();
    try { localStorage.setItem(viewsKey(), JSON.stringify(own)); } catch { /* private mode: kept for this page only */ }
    saveView.mem = { ...saveView.mem, [n]: own[n] };
    toast(`view ${n} saved`);
  }
  function recallView(n) {
    const c = views()[n];
    if (!c) { toast(`no view ${n} saved yet (shift+${n} saves the current one)`); return; }
    toggleTurntable(false);
    app.view?.setCamera(c);
    toast(`view ${n}`);
  }

  // ------------------------------------------------------------ A/B

  async function toggleAB() {
    if (ab.on) { ab.close(); abButton.classList.remove('on'); return; }
    const f = frontier();
    if (!f || order.length < 2) { toast('A/B needs a frontier with two points or more'); return; }
    const i = Math.max(0, order.findIndex((q) => sameView(q, shown.point)));
    const b = order[i === order.length - 1 ? 0 : order.length - 1];
    abButton.classList.add('on');
    try {
      await ab.open(f, shown.point ?? order[i], b, order);
    } catch (e) {
      abButton.classList.remove('on');
      toast(`A/B: ${e.message}`);
    }
  }

  // ------------------------------------------------------------ keys, enter, exit

  function onKey(e) {
    if (!on || e.ctrlKey || e.metaKey || e.altKey) return;
    if (e.target?.closest?.('input[type=text], textarea, select, dialog')) return;
    if (e.key === 'Escape') { e.preventDefault(); exit(); }
    else if (e.key === 'ArrowLeft') { e.preventDefault(); step(-1); }
    else if (e.key === 'ArrowRight') { e.preventDefault(); step(1); }
    else if (e.key === ' ') { e.preventDefault(); toggleTurntable(); }
    else if (/^Digit[1-9]$/.test(e.code)) { e.preventDefault(); const n = e.code.slice(5); if (e.shiftKey) saveView(n); else recallView(n); }
  }
  document.addEventListener('keydown', onKey);
  document.addEventListener('paneling:shown', (e) => { shown = e.detail ?? shown; refresh(); ab.followA?.(shown.point); });
  document.addEventListener('paneling:frontier', () => refresh());

  function enter() {
    if (on) return;
    on = true;
    const view = $('view');
    if (!panel.isConnected) { document.body.appendChild(panel); view.appendChild(toastBox); }
    document.body.classList.add('presenting');
    panel.hidden = false;
    refresh();
    app.view?.requestRender();
  }

  function exit() {
    if (!on) return;
    on = false;
    toggleTurntable(false);
    if (ab.on) { ab.close(); abButton.classList.remove('on'); }
    document.body.classList.remove('presenting');
    panel.hidden = true;
    app.view?.requestRender();
  }

  /// A published site whose model is missing: its frontier's chart and costs alone.
  function showStored(f) {
    stored = f;
    refresh();
  }

  return { enter, exit, refresh, toast, showStored, views, get on() { return on; }, get shownPoint() { return shown.point; }, ab };
}
