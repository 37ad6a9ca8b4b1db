// The page's exports. A file is handed to the browser only once its bytes are complete (one
// Blob, one download): an export that fails, is cancelled or whose worker crashes downloads
// nothing. Exports that need the worker can be cancelled like a solve (terminate + respawn).

export function download(name, data, type) {
  const blob = data instanceof Blob ? data : new Blob([data], { type });
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}

const NAMES = { 'schedule-csv': ['schedule.csv', 'text/csv'], 'panels-obj': ['panels.obj', 'text/plain'], glb: ['glb', 'model/gltf-binary'], '3dm': ['3dm', 'model/vnd.3dm'] };

/// The shown paneling as a .3dm (www/rhino.js, loaded on first use): the report + the worker's panel meshes.
async function rhinoBytes(app, obj) {
  return (await import('./rhino.js')).rhinoExport(app.shown.reportBytes, obj);
}

/// The export action over main.js's state and helpers.
export function makeExport({ app, setStatus, fail, uiOptions, isCancel }) {
  // Asks the worker; a running solve or comparison keeps its token (the export queues behind
  // it), otherwise the export holds one so that Cancel stops it.
  async function fromWorker(format, options) {
    const token = app.solving ? null : {};
    if (token) app.solving = token;
    try {
      // A worker respawned since (a cancel, a crash) or a restored result: the worker gets the
      // shown paneling back first (no solve), so the export is of what is on screen.
      const shown = app.shown;
      if (format !== 'project-json' && shown?.paneling && shown.generation !== app.worker.generation) {
        await app.worker.showPaneling(shown.paneling, options);
        shown.generation = app.worker.generation;
      }
      return await app.worker.export(format, options);
    } finally {
      if (token && app.solving === token) app.solving = null;
    }
  }

  /// `options` of 'png': {scale: 1 | 2 | 4, transparent: bool}; the page's PNG controls by default.
  return async function exportFile(format, options = {}) {
    const base = (app.inputSummary?.name ?? 'paneling').replace(/\.[^.]*$/, '').replace(/[^\w.-]+/g, '_');
    if (format === 'png') {
      if (!app.view) throw fail(new Error('screenshot: no renderer'));
      const scale = Number(options.scale ?? document.getElementById('png-scale')?.value ?? 1);
      const transparent = !!(options.transparent ?? document.getElementById('png-transparent')?.checked);
      if (![1, 2, 4].includes(scale)) throw fail(new Error(`PNG export: scale ${options.scale} is not 1, 2 or 4`));
      let blob;
      try {
        blob = await app.view.screenshot({ scale, transparent });
      } catch (e) {
        throw fail(new Error(`PNG export at ${scale}×: ${e.message ?? e}`));
      }
      return download(`${base}${scale > 1 ? `@${scale}x` : ''}.png`, blob, 'image/png');
    }
    if (app.shown?.opening && format !== 'project-json') {
      throw fail(new Error(`export ${format}: the stored paneling is still being evaluated, try again in a moment`));
    }
    if (format === 'report-json') {
      if (!app.shown) throw fail(new Error(`export ${format}: no result yet, solve first`));
      return download(`${base}.report.json`, app.shown.reportBytes, 'application/json');
    }
    const project = format === 'project-json';
    const [suffix, type] = project ? ['paneling.json', 'application/json'] : NAMES[format] ?? [];
    if (!suffix) throw fail(new Error(`unknown export ${format}`));
    if (!project && !app.shown) throw fail(new Error(`export ${format}: no result yet, solve first`));
    const name = `${base}.${suffix}`;
    setStatus('solving', `exporting ${format}…`);
    try {
      const data = format === '3dm' ? await rhinoBytes(app, await fromWorker('panels-obj', app.shown.options))
        : await fromWorker(format, project ? app.shown?.options ?? uiOptions() : app.shown.options);
      download(name, data, type);
      setStatus('done', `exported ${name}`);
    } catch (e) {
      if (isCancel(e)) setStatus(app.report ? 'done' : 'idle', `export of ${name} cancelled, nothing written`);
      else fail(e);
      throw e;
    }
  };
}
