// The page's renderer start (main.js's boot): the View (view.js) on the page's canvas — WebGPU
// unless `?backend=webgl2`, WebGL2 on a fresh canvas when WebGPU fails — its picking and
// first-frame mark, and drawing whatever was loaded or solved while it started.
import { View } from './view.js';

async function createView($, forceWebgl2, module) {
  const canvas = $('canvas');
  try {
    return await View.create(canvas, forceWebgl2, module);
  } catch (e) {
    if (forceWebgl2) throw e;
    // A canvas keeps its first context type: retry WebGL2 on a fresh canvas.
    console.warn('WebGPU renderer failed, falling back to WebGL2:', e);
    const fresh = canvas.cloneNode(false);
    canvas.replaceWith(fresh);
    return View.create(fresh, true, module);
  }
}

/// `ctx`: main.js's {app, $, ui, early (boot.js: the renderer's wasm compiled early, in a
/// published site), forceWebgl2, mark, applyViewToggles, showError, firstFrameDrawn (called on
/// the first frame with a paneling, or at once without a renderer)}.
export async function startRenderer({ app, $, ui, early, forceWebgl2, mark, applyViewToggles, showError, firstFrameDrawn }) {
  try {
    const view = await createView($, forceWebgl2, await early.viewerModule);
    $('backend').textContent = view.backend === 'webgpu' ? 'WebGPU' : 'WebGL2';
    $('backend').dataset.backend = view.backend;
    view.onPick = (id) => {
      view.setSelected(id);
      ui.renderPanelInfo($('panel-info'), app.report, id);
    };
    view.onFrame = (frames) => {
      if (app.report && app.metrics.firstPaneling == null) {
        app.metrics.firstPaneling = performance.now();
        app.metrics.firstPanelingFrames = frames;
        firstFrameDrawn();
      }
    };
    app.view = view;
    mark('view');
    if (app.shown) {
      view.setResult(app.report, app.shown.geometry, { fit: !app.openingCamera, thresholds: app.report.thresholds });
      if (app.openingCamera) view.setCamera(app.openingCamera);
    } else if (app.inputGeometry) view.setInput(app.inputGeometry);
    applyViewToggles();
  } catch (e) {
    $('backend').textContent = 'no renderer';
    firstFrameDrawn();
    // The status line belongs to whatever the worker is doing meanwhile.
    showError(`graphics: ${e.message ?? e} (the solver still works; results are shown in the tables)`, { status: false });
  }
}
