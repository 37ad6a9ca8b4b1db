// Links to a view (SPEC section 7 `state()`): the page's URL for what is shown now, and the
// page's start from such a URL — solve at the link's thresholds, or put the link's frontier
// point on screen (in a published site from the stored frontier; for a built-in example by
// computing the same grid again, which is deterministic) — then the colour mode, the camera
// and presentation mode. In a published site the start shows the stored frontier at once and
// says plainly when the site's model or frontier file is missing, truncated or of another
// model, falling back to what it has (a live solve when the model is there).
import { encodeState, decodeState } from './state.js';
import { isPublished, parseSiteJson, checkFrontier, pickPoint, FRONTIER_FILE, MODEL_FILE } from './site.js';

const $ = (id) => document.getElementById(id);

/// `ctx`: {app, early (boot.js), present (present.js), showError, setStatus, setControls}.
export function makeLinks({ app, early, present, showError, setStatus, setControls }) {
  const published = isPublished();

  function state() {
    const input = app.worker?.input;
    const f = window.paneling.frontier?.() ?? null;
    const point = present.shownPoint;
    const s = {
      example: !published && input?.type === 'load-example' ? input.name : null,
      options: { ...(app.shown?.options ?? {}) },
      grid: point && f ? f.thresholds : null,
      point: point ? { kink_deg: point.kink_deg, divergence_mm: point.divergence_mm } : null,
      mode: $('color-mode').value,
      camera: app.view ? app.view.camera() : null,
      present: present.on,
    };
    if (s.point) { delete s.options.kink_deg; delete s.options.divergence_mm; }
    let q = encodeState(s);
    // A published site opens in presentation mode unless the link says otherwise.
    if (published && !present.on) q += `${q ? '&' : ''}workbench`;
    return `${location.origin}${location.pathname}${q ? `?${q}` : ''}`;
  }

  async function copyLink() {
    const url = state();
    const input = app.worker?.input;
    const note = !published && input && input.type !== 'load-example' ? ' (dropped files are not in it: the link opens the default example)' : '';
    try {
      await navigator.clipboard.writeText(url);
      present.toast(`link copied${note}`);
    } catch {
      // No clipboard permission (an http page, say): show it to copy by hand.
      window.prompt(`Copy this link${note}:`, url);
    }
    return url;
  }

  /// Reads the published site's frontier file and installs it; null (and the reason shown)
  /// when it is missing, truncated or of another model.
  async function siteFrontier() {
    try {
      const f = checkFrontier(parseSiteJson(FRONTIER_FILE, await early.site.frontier));
      await window.paneling.loadFrontier(f);
      return f;
    } catch (e) {
      showError(`${e.message} — this site solves live instead`, { status: false });
      return null;
    }
  }

  /// The boot's last step: `solve` (main.js's) when a model is loaded, else null.
  async function start(solve) {
    let link;
    try {
      link = decodeState(new URLSearchParams(location.search));
    } catch (e) {
      showError(e.message, { status: false });
      link = decodeState(new URLSearchParams());
    }
    if (link.mode) { $('color-mode').value = link.mode; $('color-mode').dispatchEvent(new Event('change')); }
    if (published && !solve) {
      // The model did not load (missing, or the worker said what is wrong with it): the
      // frontier's chart and costs are what is left.
      if (early.site.error) showError(`${early.site.error} — there is nothing to show in 3-D`);
      let f = null;
      try { f = checkFrontier(parseSiteJson(FRONTIER_FILE, await early.site.frontier)); } catch (e) { showError(e.message, { status: false }); }
      present.enter();
      present.showStored(f);
      return;
    }
    if (solve) {
      try {
        if (published) {
          const f = await siteFrontier();
          const want = link.point ?? { kink_deg: app.inputSummary?.thresholds?.kink_deg, divergence_mm: app.inputSummary?.thresholds?.divergence_mm };
          const p = f && pickPoint(f.points, want);
          if (p) await window.paneling.show(p);
          else await solve(link.options);
        } else if (link.point && link.grid) {
          // The link's other settings (costs, types, deviation) first: the frontier uses them.
          setControls(link.options);
          setStatus('solving', 'computing the linked frontier…', 0);
          await window.paneling.frontier({ ...link.options, kink_deg: link.grid.kink_deg, divergence_mm: link.grid.divergence_mm });
          await window.paneling.show(link.point);
        } else {
          await solve(link.options);
        }
      } catch (e) {
        showError(`the linked view: ${e.message ?? e}`, { status: false });
      }
    }
    if (link.camera) app.view?.setCamera(link.camera);
    if (link.present || (published && !new URLSearchParams(location.search).has('workbench'))) present.enter();
  }

  return { state, copyLink, start, published, MODEL_FILE };
}
