// Small hand-written UI pieces: stats table, cumulative histograms (SVG; the frontier chart is
// www/frontier.js),
// the legend / colour bar, the panel info box, the cost table and the mold-type toggles.
import { TYPE_ORDER, typeColor, css, HEAT_STOPS, panelColors } from './colors.js';
import { HEAT } from './view.js';

const SVG = 'http://www.w3.org/2000/svg';
const fmt = (x, d = 2) => (x == null || Number.isNaN(x) ? '–' : Number(x).toFixed(d));
const esc = (s) => String(s).replace(/[&<>"']/g, (c) => `&#${c.charCodeAt(0)};`);

/// Applies the colours written as data-bg / data-left attributes through element.style: the
/// page's Content-Security-Policy refuses style attributes in HTML, not styles set from JS.
function paint(root) {
  for (const e of root.querySelectorAll('[data-bg]')) e.style.background = e.dataset.bg;
  for (const e of root.querySelectorAll('[data-left]')) e.style.left = e.dataset.left;
}

function el(tag, attrs = {}, parent = null) {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  parent?.appendChild(e);
  return e;
}

/// The stats table: molds and panels per type, costs, savings, validity, maxima.
export function renderStats(table, report, ms) {
  if (!report) { table.innerHTML = '<tr><td class="muted">no result yet</td></tr>'; return; }
  const s = report.summary;
  const types = TYPE_ORDER.filter((t) => s.molds_by_type[t] || s.panels_by_type[t])
    .concat(Object.keys(s.panels_by_type).filter((t) => !TYPE_ORDER.includes(t)));
  let h = '<thead><tr><th>type</th><th>molds</th><th>panels</th></tr></thead><tbody>';
  for (const t of types) {
    h += `<tr data-type="${esc(t)}"><td><span class="sw sw-small" data-bg="${css(typeColor(t))}"></span> ${esc(t)}</td>` +
      `<td>${s.molds_by_type[t] ?? 0}</td><td>${s.panels_by_type[t] ?? 0}</td></tr>`;
  }
  const rows = [
    ['molds', report.molds.length], ['panels', report.panels.length],
    ['total cost', fmt(report.total_cost)], ['all-custom cost', fmt(report.all_custom_cost)],
    ['savings vs custom', `${fmt(100 * report.savings, 1)} %`],
    ['valid', report.valid ? 'yes' : `<b class="invalid">no</b> (${s.violations} violations)`],
    ['max divergence', `${fmt(s.max_divergence_mm)} mm`], ['max kink', `${fmt(s.max_kink_deg)} °`],
    ['max kink (sharp)', `${fmt(s.max_kink_sharp_deg)} °`],
    ['sharp seams', `${s.sharp_seams_marked ?? 0} marked, ${s.sharp_seams_auto ?? 0} found` +
      (report.thresholds?.sharp_auto_deg != null ? ` above ${report.thresholds.sharp_auto_deg}°` : '')], ['max deviation', `${fmt(s.max_deviation_mm)} mm`],
    ['cost table', esc(report.cost_table.name)],
    ['solve time', ms != null ? `${fmt(ms / 1000, 2)} s` : '–'],
  ];
  h += '</tbody><tbody>' + rows.map(([k, v]) => `<tr data-key="${k}"><td>${k}</td><td colspan="2">${v}</td></tr>`).join('') + '</tbody>';
  if (report.messages?.length) h += `<tbody><tr><td colspan="3">${report.messages.map(esc).join('<br>')}</td></tr></tbody>`;
  table.innerHTML = h;
  paint(table);
}

/// A cumulative histogram (fraction of samples ≤ x) with the threshold marked.
export function cumulativePlot(box, values, { unit, threshold }) {
  box.innerHTML = '';
  const W = 260, H = 120, L = 34, B = 22, T = 6, R = 8;
  const svg = el('svg', { viewBox: `0 0 ${W} ${H}`, role: 'img' }, box);
  // The worker sends the samples sorted; sort (typed, numeric) only when they are not.
  let v = values instanceof Float32Array ? values : Float32Array.from(values ?? []);
  let sorted = true;
  for (let i = 1; i < v.length && sorted; i++) sorted = v[i - 1] <= v[i];
  if (!sorted) v = Float32Array.from(v).sort();
  v = v.filter((x) => Number.isFinite(x));
  if (!v.length) { el('text', { x: W / 2, y: H / 2, 'text-anchor': 'middle', 'font-size': 11, fill: '#888' }, svg).textContent = 'no samples'; return; }
  const xmax = Math.max(v[v.length - 1], threshold ?? 0) * 1.05 || 1;
  const X = (x) => L + (x / xmax) * (W - L - R), Y = (f) => H - B - f * (H - B - T);
  // At most ~400 steps drawn: one per quantile.
  let d = `M${X(0)},${Y(0)}`;
  const step = Math.max(1, Math.floor(v.length / 400));
  for (let i = 0; i < v.length; i += step) {
    const j = Math.min(v.length - 1, i + step - 1);
    d += ` L${X(v[i]).toFixed(1)},${Y(i / v.length).toFixed(1)} L${X(v[j]).toFixed(1)},${Y((j + 1) / v.length).toFixed(1)}`;
  }
  d += ` L${X(xmax)},${Y(1)}`;
  el('path', { d, fill: 'none', stroke: '#2563eb', 'stroke-width': 1.5 }, svg);
  el('line', { x1: L, y1: Y(0), x2: W - R, y2: Y(0), stroke: '#999' }, svg);
  el('line', { x1: L, y1: Y(0), x2: L, y2: T, stroke: '#999' }, svg);
  if (threshold != null) {
    el('line', { x1: X(threshold), y1: T, x2: X(threshold), y2: Y(0), stroke: '#dc2626', 'stroke-dasharray': '3 2' }, svg);
    el('text', { x: X(threshold) + 2, y: T + 9, 'font-size': 9, fill: '#dc2626' }, svg).textContent = `limit ${fmt(threshold)} ${unit}`;
  }
  for (const f of [0, 0.5, 1]) el('text', { x: L - 3, y: Y(f) + 3, 'font-size': 9, 'text-anchor': 'end' }, svg).textContent = `${f * 100}%`;
  for (const x of [0, xmax / 2, xmax]) el('text', { x: X(x), y: H - 8, 'font-size': 9, 'text-anchor': 'middle' }, svg).textContent = fmt(x, 2);
  el('text', { x: W - R, y: H - 0.5, 'font-size': 9, 'text-anchor': 'end', fill: '#555' }, svg).textContent = `${unit} · ${v.length} samples`;
}

/// The legend for the colour mode: type swatches, mold saturation, or a colour bar with units.
export function renderLegend(box, view) {
  const r = view.report, m = view.mode;
  if (!r) { box.innerHTML = '<span class="muted">reference surface</span>'; return; }
  if (m === 'type') {
    const counts = r.summary.panels_by_type;
    box.innerHTML = '<b>mold type</b><br>' + TYPE_ORDER.filter((t) => counts[t]).map((t) =>
      `<div data-type="${t}"><span class="sw" data-bg="${css(typeColor(t))}"></span>${t} (${counts[t]})</div>`).join('');
  } else if (m === 'mold') {
    const cols = panelColors(r, 'mold');
    const molds = [...r.molds].sort((a, b) => b.panel_count - a.panel_count).slice(0, 8);
    box.innerHTML = '<b>mold</b> (hue) · <b>reuse</b> (saturation)<br>' + molds.map((mo) => {
      const i = r.panels.findIndex((p) => p.mold === mo.id);
      const c = i >= 0 ? [cols[4 * i], cols[4 * i + 1], cols[4 * i + 2]] : [0.5, 0.5, 0.5];
      return `<div><span class="sw" data-bg="${css(c)}"></span>mold ${mo.id} ${mo.type} × ${mo.panel_count}</div>`;
    }).join('') + (r.molds.length > 8 ? `<div class="muted">… ${r.molds.length - 8} more</div>` : '');
  } else if (m === 'zebra') {
    box.innerHTML = '<b>reflection lines</b><br><span class="muted">stripes bend at kinks</span>';
  } else {
    const info = view.heatInfo(m);
    if (!info) { box.innerHTML = `<b>${HEAT[m].label}</b><br><span class="muted">not available for this project</span>`; return; }
    const grad = HEAT_STOPS.map((c, i) => `${css(c)} ${i * 25}%`).join(', ');
    const tpos = info.threshold != null ? Math.min(100, (100 * info.threshold) / info.max) : null;
    box.innerHTML = `<b>${info.label}</b>${info.unit ? ` (${info.unit})` : ''}<br>` +
      `<div class="colorbar" data-bg="linear-gradient(to right, ${grad})">` +
      (tpos != null ? `<div title="limit" class="colorbar-limit" data-left="${tpos}%"></div>` : '') +
      `</div><div class="colorbar-ticks"><span>${fmt(info.min)}</span><span>${fmt(info.max)} ${info.unit}</span></div>` +
      (info.threshold != null ? `<div class="muted">limit ${fmt(info.threshold)} ${info.unit} · max ${fmt(info.dataMax)}</div>` : '');
  }
  paint(box);
}

/// A panel's cost share: its panel cost plus its mold's cost split over the mold's panels.
export function panelCost(report, p) {
  const mold = report.molds[p.mold];
  const t = report.cost_table;
  return (t.panel_cost[p.type] ?? 0) + (t.mold_cost[p.type] ?? 0) / Math.max(1, mold?.panel_count ?? 1);
}

export function renderPanelInfo(box, report, id) {
  const p = report?.panels?.[id];
  if (!p) { box.hidden = true; return; }
  const mold = report.molds[p.mold];
  box.hidden = false;
  box.innerHTML = `<b>panel ${p.id}</b> <button type="button" class="close">×</button><table>` + [
    ['type', esc(p.type)], ['mold id', p.mold], ['reuse count', mold?.panel_count ?? 1],
    ['mold params', esc(Object.entries(mold?.params ?? {}).map(([k, v]) => `${k} ${fmt(v, 3)}`).join(', ') || '–')],
    ['area', `${fmt(p.area_m2)} m²`], ['max divergence', `${fmt(p.max_divergence_mm)} mm`],
    ['max kink', `${fmt(p.max_kink_deg)} °`], ['max deviation', `${fmt(p.max_deviation_mm)} mm`],
    ['cost', fmt(panelCost(report, p))],
  ].map(([k, v]) => `<tr data-key="${k}"><td>${k}</td><td>${v}</td></tr>`).join('') + '</table>';
}

/// The editable cost table; `onChange(table)` after an edit.
export function renderCostTable(tbody, table, onChange) {
  const types = TYPE_ORDER.filter((t) => t in table.mold_cost || t in table.panel_cost);
  tbody.innerHTML = types.map((t) => `<tr><td>${t}</td>` +
    `<td><input type="number" min="0" step="0.1" data-kind="mold_cost" data-type="${t}" value="${table.mold_cost[t] ?? 0}"></td>` +
    `<td><input type="number" min="0" step="0.1" data-kind="panel_cost" data-type="${t}" value="${table.panel_cost[t] ?? 0}"></td></tr>`).join('');
  tbody.querySelectorAll('input').forEach((inp) => inp.addEventListener('change', () => {
    const v = Number(inp.value);
    if (!(v >= 0)) { inp.value = table[inp.dataset.kind][inp.dataset.type]; return; }
    table[inp.dataset.kind][inp.dataset.type] = v;
    table.name = 'custom';
    onChange(table);
  }));
}

export function renderTypes(box, enabled, onChange) {
  box.innerHTML = TYPE_ORDER.filter((t) => t !== 'custom').map((t) =>
    `<label><input type="checkbox" value="${t}" ${enabled.includes(t) ? 'checked' : ''}> ` +
    `<span class="sw sw-small" data-bg="${css(typeColor(t))}"></span> ${t}</label>`).join('');
  paint(box);
  box.querySelectorAll('input').forEach((c) => c.addEventListener('change', () =>
    onChange([...box.querySelectorAll('input:checked')].map((x) => x.value))));
}
