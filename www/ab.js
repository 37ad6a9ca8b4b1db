// The A/B split of presentation mode: two frontier points side by side with one camera. A is
// the page's own view (whatever the quality slider shows); B is a second View on a second
// canvas, drawn from B's stored paneling by the worker's `show-paneling` (no solver run).
// Either side's orbit, pan or zoom moves both: the camera is copied across every frame the
// split is open. Each half carries a label with its thresholds and cost (as text).
import { View } from './view.js';
import { pointOptions } from './frontier.js';

const $ = (id) => document.getElementById(id);
const same = (a, b) => a.length === b.length && a.every((x, i) => x === b[i]);

export function makeAB({ app, money }) {
  let viewB = null;   // created on first use, kept (a wgpu device per open would leak)
  let canvasB = null;
  let labelA = null, labelB = null, chooser = null;
  let raf = 0;
  let last = null;
  let frontier = null, order = [], pointB = null, pointA = null;
  const state = { on: false };

  const describe = (p) => `kink ≤ ${p.kink_deg}°, divergence ≤ ${p.divergence_mm} mm`;

  function labels() {
    labelA.textContent = pointA ? `A · ${describe(pointA)} · ${money(app.report?.total_cost ?? pointA.total_cost)}` : 'A';
    labelB.textContent = pointB ? `B · ${describe(pointB)} · ${money(viewB?.report?.total_cost ?? pointB.total_cost)}` : 'B';
  }

  async function showB(p) {
    pointB = p;
    const paneling = frontier.panelings?.[p.paneling];
    if (!paneling) throw new Error(`the frontier holds no paneling for ${describe(p)}`);
    const r = await app.worker.showPaneling(paneling, pointOptions(frontier, p, app.presets));
    if (pointB !== p || !state.on) return;
    const slim = typeof r.slim === 'string' ? JSON.parse(r.slim) : r.slim;
    viewB.setResult(slim, r.geometry, { thresholds: slim.thresholds });
    viewB.setMode(app.view.mode);
    viewB.setCamera(app.view.camera());
    chooser.value = String(order.indexOf(p));
    labels();
  }

  /// Copies the camera from whichever side moved since the last frame to the other.
  function sync() {
    const a = app.view.camera(), b = viewB.camera();
    if (last && !same(a, last)) viewB.setCamera(a);
    else if (last && !same(b, last)) app.view.setCamera(b);
    last = app.view.camera();
    raf = requestAnimationFrame(sync);
  }

  async function open(f, a, b, pointOrder) {
    if (!app.view) throw new Error('no renderer');
    frontier = f;
    order = pointOrder;
    pointA = a;
    const view = $('view');
    if (!canvasB) {
      canvasB = document.createElement('canvas');
      canvasB.id = 'canvas-b';
      labelA = document.createElement('div');
      labelA.className = 'ab-label ab-a';
      labelA.id = 'ab-label-a';
      labelB = document.createElement('div');
      labelB.className = 'ab-label ab-b';
      labelB.id = 'ab-label-b';
      chooser = document.createElement('select');
      chooser.id = 'ab-choose';
      chooser.className = 'ab-choose';
      chooser.title = 'the point shown as B';
      chooser.addEventListener('change', () => showB(order[Number(chooser.value)]).catch((e) => { labelB.textContent = `B: ${e.message}`; }));
    }
    chooser.replaceChildren(...order.map((p, i) => { const o = document.createElement('option'); o.value = String(i); o.textContent = `${describe(p)} · ${money(p.total_cost)}`; return o; }));
    view.append(canvasB, labelA, labelB, chooser);
    document.body.classList.add('ab');
    state.on = true;
    viewB ??= await View.create(canvasB, app.view.backend === 'webgl2');
    app.view.requestRender();
    labels();
    await showB(b);
    last = app.view.camera();
    raf = requestAnimationFrame(sync);
  }

  function close() {
    state.on = false;
    cancelAnimationFrame(raf);
    document.body.classList.remove('ab');
    for (const e of [canvasB, labelA, labelB, chooser]) e?.remove();
    app.view?.requestRender();
  }

  /// The slider moved A: relabel.
  function followA(p) {
    if (!state.on || !p) return;
    pointA = p;
    labels();
  }

  return { open, close, followA, get on() { return state.on; }, get viewB() { return viewB; }, get pointB() { return pointB; } };
}
