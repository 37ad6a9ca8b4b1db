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
      return await app.worker.export(format, options);
    } finally {
      if (token && app.solving === token) app.solving = null;
    }
  }

  return async function exportFile(format) {
    const base = (app.inputSummary?.name ?? 'paneling').replace(/\.[^.]*$/, '').replace(/[^\w.-]+/g, '_');
    if (format === 'png') {
      if (!app.view) throw fail(new Error('screenshot: no renderer'));
      return download(`${base}.png`, await app.view.screenshot(), 'image/png');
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
