// The side-by-side comparison (the seed's Fig. 3 on the loaded model): the solver's
// paneling next to the planar-quad mesh, the conical planar-quad mesh and developable strips,
// computed in the solver worker (`compare` message) and shown in #compare-table.
import { TYPE_ORDER } from './colors.js';

const fmt = (x, d = 2) => (x == null || !Number.isFinite(x) ? '–' : Number(x).toFixed(d));
const esc = (s) => String(s).replace(/[&<>"']/g, (c) => `&#${c.charCodeAt(0)};`);

/// Fills the table: one row per method (cost, kink, divergence, deviation, valid) and a line
/// under it with the panels by type (or the reason the method could not run), and one line
/// per report message (e.g. what a rationalisation reached where it could not meet the margin).
export function renderCompare(table, rows) {
  if (!rows) { table.innerHTML = '<tr><td class="muted">press Compare: the solver beside planar quads (PQ), conical PQ and developable strips</td></tr>'; return; }
  let h = '<thead><tr><th>method</th><th>cost</th><th>max kink °</th><th>max div. mm</th><th>max dev. mm</th><th>valid</th></tr></thead><tbody>';
  for (const r of rows) {
    if (r.error) {
      h += `<tr data-method="${esc(r.method)}" class="failed"><td>${esc(r.label)}</td><td colspan="5" class="error">${esc(r.error)}</td></tr>`;
      continue;
    }
    const types = TYPE_ORDER.filter((t) => r.panels_by_type[t]).concat(Object.keys(r.panels_by_type).filter((t) => !TYPE_ORDER.includes(t)));
    h += `<tr data-method="${esc(r.method)}"><td>${esc(r.label)}</td><td data-key="cost">${fmt(r.total_cost, 1)}</td>` +
      `<td data-key="kink">${fmt(r.max_kink_deg)}</td><td data-key="divergence">${fmt(r.max_divergence_mm)}</td>` +
      `<td data-key="deviation">${fmt(r.max_deviation_mm, 1)}</td><td data-key="valid">${r.valid ? 'yes' : 'no'}</td></tr>` +
      `<tr data-method="${esc(r.method)}" class="sub"><td colspan="6" data-key="panels">${r.panels} panels: ` +
      `${types.map((t) => `${esc(t)} ${r.panels_by_type[t]}`).join(', ')}${r.molds ? ` · ${r.molds} mold${r.molds === 1 ? '' : 's'}` : ''}` +
      `${r.planarity_mm != null ? ` · planarity ${r.planarity_mm.toExponential(1)} mm` : ''}</td></tr>` +
      // Why a row is what it is (a rationalisation that could not meet planarity and the
      // deviation margin together says what it reached).
      (r.messages ?? []).map((m) => `<tr data-method="${esc(r.method)}" class="sub reason"><td colspan="6" class="error" data-key="reason">${esc(m)}</td></tr>`).join('');
  }
  table.innerHTML = h + '</tbody>';
}

/// The page's compare action, over main.js's state and helpers (so cancel, errors and the
/// status line behave as for a solve).
export function makeCompare({ app, $, setStatus, fail, stopRunning, uiOptions, isCancel, autosave }) {
  return async function compare({ methods = [] } = {}) {
    if (!app.worker.input) throw fail(new Error('nothing loaded: pick an example or drop files first'));
    stopRunning('superseded by a comparison');
    const options = uiOptions();
    const token = {};
    app.solving = token;
    setStatus('solving', 'comparing…', 0);
    try {
      const r = await app.worker.compare(options, methods, (stage, f) => {
        if (app.solving === token) setStatus('solving', `${stage}…`, f);
      });
      if (app.solving !== token) throw new Error('superseded');
      app.solving = null;
      app.compared = { rows: r.rows, options };
      renderCompare($('compare-table'), r.rows);
      setStatus('done', `compared ${r.rows.length} methods`);
      await autosave({ now: true });
      return r.rows;
    } catch (e) {
      if (app.solving === token) {
        app.solving = null;
        if (!isCancel(e)) fail(e);
      }
      throw e;
    }
  };
}
