// The page's autosave: what is kept in the browser (IndexedDB through store.js) for a reload —
// the input, options, view tools, camera, the shown result, the comparison and the frontier —
// and putting it back on the page.
import { saveSession } from './store.js';
import { viewToolState, setViewTools } from './view-tools.js';

/// `deps`: the page's state and the functions that show things (see main.js).
export function makeAutosave({ app, $, uiOptions, setControls, applyViewToggles, renderCompare, frontierPanel, show, setStatus }) {
  let saveTimer = 0;
  /// Saves at once with `now` (after a load, a solve, a comparison, on pagehide; the promise
  /// settles when it is stored), else debounced (view toggles). Never throws.
  function autosave({ now = false } = {}) {
    clearTimeout(saveTimer);
    const save = () => {
      const v = app.view;
      return saveSession({
        version: 1,
        input: app.worker.input,
        inputSummary: app.inputSummary,
        options: uiOptions(),
        ...viewToolState(),
        camera: v ? v.camera() : null,
        // A published site's opening frame has no report yet: the worker's evaluation replaces it.
        result: app.shown && !app.shown.opening ? {
          // store.js keeps the worker's Blob as it is, and reads it back as the bytes.
          reportBytes: app.shown.reportBlob ? { blobOf: 'Uint8Array', blob: app.shown.reportBlob } : app.shown.reportBytes,
          slimText: app.shown.slimText, geometry: app.shown.geometry, ms: app.shown.ms, options: app.shown.options, paneling: app.shown.paneling ?? null,
        } : null,
        compared: app.compared ?? null,
        frontier: app.frontier ?? null,
      }).catch((e) => console.warn('autosave failed', e));
    };
    if (now) return save();
    saveTimer = setTimeout(save, 300);
    return Promise.resolve();
  }

  /// Puts an autosaved state back on the page.
  async function restore(saved) {
    app.worker.input = saved.input;
    app.inputSummary = saved.inputSummary;
    if (saved.inputSummary?.presets) for (const t of saved.inputSummary.presets) app.presets[t.name] = t;
    $('input-info').textContent = `${saved.inputSummary?.message ?? 'restored'} (restored)`;
    if (saved.input?.type === 'load-example') $('example').value = saved.input.name;
    setControls(saved.options ?? {});
    setViewTools(saved);
    applyViewToggles();
    app.compared = saved.compared ?? null;
    renderCompare($('compare-table'), app.compared?.rows);
    if (saved.frontier) frontierPanel.set(saved.frontier);
    if (saved.result) {
      show(saved.result, { fit: !saved.camera });
      app.needFit = false;
      if (saved.camera) app.view?.setCamera(saved.camera);
      setStatus('done', 'restored the last autosave');
    } else {
      setStatus('idle', 'restored the last input');
    }
  }

  return { autosave, restore };
}
