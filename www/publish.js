// Publishing (SPEC section 9): "Publish…" asks for a title, notes, the cost panel's currency and
// factor, and which frontier (the one computed, or a grid to compute), then writes a zip of a
// static site: every file of the built page (files.json lists them; index.html gets the
// published marker), the model's project JSON with its `presentation` object (the camera views
// saved in presentation mode included), its frontier with every point's paneling, and the
// opening frame (opening.js: the render geometry of the point the site opens on). Unzipped on
// any static host, under any sub-path, it opens in presentation mode and shows the frontier's
// panelings without running the solver.
// The zip is written by fflate (npm, vendored into dist/vendor by scripts/build.sh): a small,
// well-kept, dependency-free zip library that runs in the page and in Node.
import { zipSync, strToU8 } from './vendor/fflate.js';
import { publishedIndex, FILES_LIST, MODEL_FILE, FRONTIER_FILE, checkFrontier, pickPoint } from './site.js';
import { encodeOpening, OPENING_FILE } from './opening.js';
import { SolverWorker } from './api.js';
import { download } from './exports.js';
import { pointOptions } from './frontier.js';

const DEFAULT_KINKS = [0.5, 1, 2, 4];

const list = (text, what) => {
  const v = String(text).split(/[\s,;]+/).filter(Boolean).map(Number);
  if (!v.length || v.some((x) => !(x > 0))) throw new Error(`publish: ${what} must be positive numbers separated by commas, got "${text}"`);
  return v;
};

/// The `presentation` object from the dialog's or the API's options (empty fields left out).
export function presentationOf(o, base = {}) {
  const p = { ...base };
  for (const k of ['title', 'notes', 'currency']) if (o[k] != null) p[k] = String(o[k]);
  if (o.cost_factor != null && o.cost_factor !== '') {
    const f = Number(o.cost_factor);
    if (!(f > 0 && Number.isFinite(f))) throw new Error(`publish: the cost factor must be a positive number, got "${o.cost_factor}"`);
    p.cost_factor = f;
  }
  for (const k of Object.keys(p)) if (p[k] === '' || p[k] == null) delete p[k];
  return p;
}

/// The site's files as {path: bytes}: the built page as served here, the model, the frontier,
/// the opening frame (`opening(model bytes)` → its bytes).
export async function siteFiles({ projectText, frontier, title, opening }) {
  const r = await fetch(FILES_LIST);
  if (!r.ok) throw new Error(`publish: ${FILES_LIST} is missing (${r.status}): this page was not built by scripts/build.sh`);
  const listText = await r.text();
  const names = JSON.parse(listText).filter((n) => n !== MODEL_FILE && n !== FRONTIER_FILE && n !== OPENING_FILE);
  // The list goes along: a published site can be published again.
  const files = { [FILES_LIST]: strToU8(listText) };
  await Promise.all(names.map(async (n) => {
    const f = await fetch(n);
    if (!f.ok) throw new Error(`publish: cannot read ${n} from this page (${f.status})`);
    files[n] = new Uint8Array(await f.arrayBuffer());
  }));
  if (!files['index.html']) throw new Error('publish: index.html is not in the page\'s file list');
  files['index.html'] = strToU8(publishedIndex(new TextDecoder().decode(files['index.html']), title));
  files[MODEL_FILE] = strToU8(projectText);
  files[FRONTIER_FILE] = strToU8(JSON.stringify(frontier));
  files[OPENING_FILE] = opening(files[MODEL_FILE]);
  return files;
}

/// `ctx`: {app, uiOptions, setStatus, fail, views (the presentation mode's saved views)}.
/// Returns {publish(options) → Blob, openDialog()}.
export function makePublish({ app, uiOptions, setStatus, fail, views }) {
  /// The opening frame of frontier point `pt` as a function of the model file's bytes (and
  /// `presentation`, the model's presentation object): the
  /// render geometry on screen when it is that point's, else that of a worker of its own (the
  /// page's worker and view stay as they are).
  async function openingOf(frontier, pt, presentation) {
    const s = app.shown;
    let r = app.frontierShown === pt && s && !s.opening ? { slim: s.slimText ?? s.slim, geometry: s.geometry } : null;
    if (!r) {
      const w = new SolverWorker();
      w.input = app.worker.input;
      try {
        const x = await w.showPaneling(frontier.panelings[pt.paneling], pointOptions(frontier, pt, app.presets));
        r = { slim: x.slim, geometry: x.geometry };
      } finally {
        w.terminate();
      }
    }
    return (model) => encodeOpening({ project_hash: frontier.project_hash, model, presentation, point: pt, report: r.slim, geometry: r.geometry });
  }

  async function frontierFor(o) {
    const cur = window.paneling.frontier?.() ?? null;
    const grid = o.kink_deg || o.divergence_mm ? {
      kink_deg: o.kink_deg ?? cur?.thresholds?.kink_deg ?? DEFAULT_KINKS,
      divergence_mm: o.divergence_mm ?? cur?.thresholds?.divergence_mm ?? [uiOptions().divergence_mm],
    } : null;
    const same = cur && (!grid || (grid.kink_deg.join() === cur.thresholds.kink_deg.join() && grid.divergence_mm.join() === cur.thresholds.divergence_mm.join()));
    if (same && !cur.partial) return cur;
    const g = grid ?? { kink_deg: DEFAULT_KINKS, divergence_mm: [uiOptions().divergence_mm] };
    return window.paneling.frontier(g);
  }

  /// {title, notes, currency, cost_factor, kink_deg: [...], divergence_mm: [...]} → the zip.
  async function publish(o = {}) {
    try {
      if (!app.worker?.input) throw new Error('publish: nothing loaded');
      const presentation = presentationOf(o, app.inputSummary?.presentation ?? {});
      const saved = views?.() ?? {};
      if (Object.keys(saved).length) presentation.views = saved;
      const frontier = checkFrontier(await frontierFor(o), 'the frontier');
      setStatus('solving', 'publishing…');
      // The project with the frontier's settings, at the shown point's thresholds (the site
      // opens on it) or the middle of the quality slider's.
      const shown = app.frontierShown && frontier.points.includes(app.frontierShown) ? app.frontierShown : pickPoint(frontier.points, null);
      const project = JSON.parse(await app.worker.export('project-json', pointOptions(frontier, shown, app.presets)));
      if (Object.keys(presentation).length) project.presentation = presentation;
      else delete project.presentation;
      const opening = await openingOf(frontier, shown, project.presentation ?? null);
      const files = await siteFiles({ projectText: JSON.stringify(project), frontier, title: presentation.title, opening });
      const zip = zipSync(files, { level: 6 });
      setStatus('done', `published: ${Object.keys(files).length} files, ${(zip.length / 1e6).toFixed(1)} MB zipped`);
      return new Blob([zip], { type: 'application/zip' });
    } catch (e) {
      throw fail(e);
    }
  }

  let dialog = null;
  function field(form, label, name, type = 'text') {
    const l = document.createElement('label');
    l.textContent = label;
    const i = document.createElement(type === 'textarea' ? 'textarea' : 'input');
    if (type !== 'textarea') i.type = type;
    i.name = name;
    l.appendChild(i);
    form.appendChild(l);
    return i;
  }

  function openDialog() {
    if (!dialog) {
      dialog = document.createElement('dialog');
      dialog.id = 'publish-dialog';
      const form = document.createElement('form');
      form.method = 'dialog';
      const h = document.createElement('h2');
      h.textContent = 'Publish a presentation';
      form.appendChild(h);
      field(form, 'Title', 'title');
      field(form, 'Notes', 'notes', 'textarea');
      field(form, 'Currency label (e.g. €)', 'currency');
      field(form, 'Money per cost unit', 'cost_factor');
      field(form, 'Frontier: kink limits (°)', 'kink_deg');
      field(form, 'Frontier: divergence limits (mm)', 'divergence_mm');
      const err = document.createElement('p');
      err.className = 'publish-error';
      form.appendChild(err);
      const row = document.createElement('div');
      row.className = 'buttons';
      for (const [label, value] of [['Publish', 'publish'], ['Cancel', 'cancel']]) {
        const b = document.createElement('button');
        b.textContent = label;
        b.value = value;
        b.type = value === 'cancel' ? 'button' : 'submit';
        if (value === 'cancel') b.onclick = () => dialog.close();
        row.appendChild(b);
      }
      form.appendChild(row);
      form.addEventListener('submit', (e) => {
        e.preventDefault();
        const v = Object.fromEntries(new FormData(form));
        let o;
        try {
          o = { ...v, kink_deg: list(v.kink_deg, 'kink limits'), divergence_mm: list(v.divergence_mm, 'divergence limits') };
          presentationOf(o);
        } catch (x) { err.textContent = x.message; return; }
        dialog.close();
        const name = (o.title || app.inputSummary?.name || 'paneling').replace(/\.[^.]*$/, '').replace(/[^\w.-]+/g, '_');
        publish(o).then((blob) => download(`${name}-site.zip`, blob, 'application/zip'), () => {});
      });
      dialog.appendChild(form);
      document.body.appendChild(dialog);
    }
    const f = dialog.querySelector('form').elements;
    const cur = window.paneling.frontier?.() ?? null;
    const p = app.inputSummary?.presentation ?? {};
    f.namedItem('title').value = p.title ?? app.inputSummary?.name ?? '';
    f.namedItem('notes').value = p.notes ?? '';
    f.namedItem('currency').value = p.currency ?? '';
    f.namedItem('cost_factor').value = p.cost_factor ?? '';
    f.namedItem('kink_deg').value = (cur?.thresholds?.kink_deg ?? DEFAULT_KINKS).join(', ');
    f.namedItem('divergence_mm').value = (cur?.thresholds?.divergence_mm ?? [uiOptions().divergence_mm]).join(', ');
    dialog.querySelector('.publish-error').textContent = '';
    dialog.showModal();
  }

  return { publish, openDialog };
}
