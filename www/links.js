// Links to a view (SPEC section 7 `state()`): the page's URL for what is shown now, and the
// page's start from such a URL — solve at the link's thresholds, or put the link's frontier
// point on screen (in a published site from the stored frontier; for a built-in example by
// computing the same grid again, which is deterministic) — then the colour mode, the camera
// and presentation mode. In a published site the start shows the stored frontier at once and
// says plainly when the site's model or frontier file is missing, truncated or of another
// model, falling back to what it has (a live solve when the model is there); its opening frame
// (opening.js) is drawn while the worker loads the model, checks the frontier and evaluates the
// point.
import { encodeState, decodeState } from './state.js';
import { isPublished, parseSiteJson, checkFrontier, pickPoint, FRONTIER_FILE, MODEL_FILE } from './site.js';
import { decodeOpening, checkOpening, OPENING_FILE } from './opening.js';
import { pointOptions } from './frontier.js';

const $ = (id) => document.getElementById(id);

/// `ctx`: {app, early (boot.js), present (present.js), showError, setStatus, setControls,
/// showOpening (main.js)}.
export function makeLinks({ app, early, present, showError, setStatus, setControls, showOpening }) {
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

  /// The published site's frontier file, parsed and lightly checked once: {f} or {error}.
  let frontierFile = null;
  const siteFile = () => (frontierFile ??= early.site.frontier.then((t) => ({ f: checkFrontier(parseSiteJson(FRONTIER_FILE, t)) }))
    .catch((error) => ({ f: null, error })));

  /// The published site's frontier; null (and the reason shown) when it is missing or truncated.
  async function siteFrontier() {
    const { f, error } = await siteFile();
    if (error) showError(`${error.message} — this site solves live instead`, { status: false });
    return f;
  }

  /// The link's state (errors are shown by start()).
  const linkState = () => { try { return decodeState(new URLSearchParams(location.search)); } catch { return decodeState(new URLSearchParams()); } };

  /// Installs frontier `f` (the worker checks it against the model); null (and the reason
  /// shown) when it is of another model.
  async function installFrontier(f) {
    try {
      await window.paneling.loadFrontier(f);
      return f;
    } catch (e) {
      showError(`${e.message} — this site solves live instead`, { status: false });
      return null;
    }
  }

  /// Draws a published site's opening frame as soon as its frontier and opening files and the
  /// model file's bytes (`input`, the model's load) are here, while the worker loads the model:
  /// presentation mode first unless the link says `workbench`. A missing, truncated or foreign
  /// file is said and the first frame waits for the worker's evaluation; a link to another
  /// frontier point does without it. `opened` resolves to the point drawn, or null.
  let opened = Promise.resolve(null);
  function open(input) {
    if (!published) return;
    opened = (async () => {
      const { f } = await siteFile();
      if (!f) return null;
      const link = linkState();
      try {
        const o = decodeOpening(await early.site.opening);
        const at = o.header.point ?? {};
        if (link.point && (link.point.kink_deg !== at.kink_deg || link.point.divergence_mm !== at.divergence_mm)) return null;
        const p = f.points.find((q) => q.kink_deg === at.kink_deg && q.divergence_mm === at.divergence_mm);
        if (!p) throw new Error(`${OPENING_FILE} shows the point kink ≤ ${at.kink_deg}°, divergence ≤ ${at.divergence_mm} mm, which ${FRONTIER_FILE} does not have`);
        checkOpening(o, f, p, new Uint8Array(input.files[0].bytes));
        if (link.mode) { $('color-mode').value = link.mode; $('color-mode').dispatchEvent(new Event('change')); }
        if (link.present || !new URLSearchParams(location.search).has('workbench')) present.enter();
        showOpening(o, p, pointOptions(f, p, app.presets), link.camera);
        // The frontier's chart and slider while the worker checks it.
        present.showStored(f);
        return p;
      } catch (e) {
        showError(`${e.message} — the first frame waits for the stored paneling's evaluation`, { status: false });
        return null;
      }
    })();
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
          let f = await siteFrontier();
          const want = link.point ?? { kink_deg: app.inputSummary?.thresholds?.kink_deg, divergence_mm: app.inputSummary?.thresholds?.divergence_mm };
          const p = f && pickPoint(f.points, want);
          const drawn = await opened;
          // The worker's check and evaluation wait for the opening frame to be on screen (they
          // would share the CPU with the renderer's start), at most a few seconds.
          if (drawn) await Promise.race([app.firstFrame, new Promise((r) => setTimeout(r, 3000))]);
          if (f) f = await installFrontier(f);
          if (drawn && !f) present.showStored(null);
          if (p && f) await window.paneling.show(p);
          else await solve(link.options);
          app.metrics.boot.evaluated ??= Math.round(performance.now());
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
    // The renderer may still be starting (it frames the model when it comes up, after a quick
    // frontier): the link's camera goes on after that.
    if (link.camera) { await app.viewStarted; app.view?.setCamera(link.camera); }
    if (link.present || (published && !new URLSearchParams(location.search).has('workbench'))) present.enter();
  }

  return { state, copyLink, open, start, published, MODEL_FILE };
}
