// The 3-D view: loads the page's wasm (the wgpu renderer), runs the render loop on demand,
// turns mouse input into orbit / pan / zoom, picks panels, and applies the colour modes.
import initViewer, { create_viewer } from './pkg/paneling_viewer.js';
import { panelColors } from './colors.js';

export const HEAT = {
  divergence: { field: 'divergence', unit: 'mm', label: 'divergence', threshold: (t) => t.divergence_mm },
  kink: { field: 'kink', unit: '°', label: 'kink angle', threshold: (t) => t.kink_deg },
  deviation: { field: 'deviation', unit: 'mm', label: 'deviation from the surface', threshold: (t) => t.deviation_mm },
  importance: { field: 'importance', unit: '', label: 'importance (0–1)', threshold: () => null },
};

export class View {
  static async create(canvas, forceWebgl2) {
    await initViewer({ module_or_path: new URL('./pkg/paneling_viewer_bg.wasm', import.meta.url) });
    const v = await create_viewer(canvas, forceWebgl2);
    return new View(canvas, v);
  }

  constructor(canvas, viewer) {
    this.canvas = canvas;
    this.v = viewer;
    this.backend = viewer.backend();
    this.raf = 0;
    this.report = null;
    this.geometry = null;
    this.mode = 'type';
    this.onPick = () => {};
    this.onFrame = () => {};
    new ResizeObserver(() => this.requestRender()).observe(canvas);
    this.bindMouse();
  }

  get frames() {
    return this.v.frames();
  }

  resizeIfNeeded() {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(this.canvas.clientWidth * dpr));
    const h = Math.max(1, Math.round(this.canvas.clientHeight * dpr));
    if (this.canvas.width !== w || this.canvas.height !== h) {
      this.canvas.width = w;
      this.canvas.height = h;
    }
    this.v.resize(w, h);
  }

  /// Draws a frame now (synchronously): a screenshot must read the canvas in this same task.
  renderNow() {
    this.resizeIfNeeded();
    const ok = this.v.render();
    if (ok) this.onFrame(this.v.frames());
    return ok;
  }

  requestRender() {
    if (this.raf) return;
    this.raf = requestAnimationFrame(() => {
      this.raf = 0;
      this.renderNow();
    });
  }

  /// Uploads the reference surface unless it is the one drawn already (every solve result
  /// carries it again: re-uploading a 320 000-triangle surface is most of a 100 ms task).
  setSurface(g) {
    const s = [g.surfacePositions, g.surfaceNormals, g.surfaceIndices];
    const same = (a, b) => a === b || (a && b && a.length === b.length && a.every((x, i) => x === b[i] || (x !== x && b[i] !== b[i])));
    if (!(this.surface && s.every((a, i) => same(a, this.surface[i])))) {
      this.v.set_surface(...s);
      this.surface = s;
    }
    this.radius = g.radius;
  }

  /// Shows a solve result; `fit` frames the model (a new input), otherwise the view is kept.
  setResult(report, g, { fit = false, thresholds = null } = {}) {
    this.report = report;
    this.geometry = g;
    this.thresholds = thresholds ?? report.thresholds;
    this.v.set_panels(g.positions, g.normals, g.indices, g.triPanel, g.seamLines, g.seamSharp);
    this.v.set_axes(g.axisLines ?? new Float32Array());
    this.setSurface(g);
    if (fit) this.fit();
    this.applyMode();
  }

  /// Clears the panels and shows the loaded surface alone.
  setInput(g) {
    this.report = null;
    this.geometry = null;
    this.v.set_panels(new Float32Array(), new Float32Array(), new Uint32Array(), new Uint32Array(), new Float32Array(), new Uint8Array());
    this.v.set_axes(new Float32Array());
    this.setSurface(g);
    this.fit();
  }

  fit() {
    this.resizeIfNeeded();
    this.v.fit(this.radius ?? 1);
    this.requestRender();
  }

  /// The range and values of a heat mode, or null when the field is missing.
  heatInfo(mode) {
    const h = HEAT[mode];
    const values = h && this.geometry?.fields?.[h.field];
    if (!values || values.length === 0) return null;
    let max = 0;
    for (const x of values) if (x > max) max = x;
    const thr = this.thresholds ? h.threshold(this.thresholds) : null;
    const hi = mode === 'importance' ? 1 : Math.max(max, thr ?? 0, 1e-6);
    return { ...h, values, min: 0, max: hi, threshold: thr, dataMax: max };
  }

  setMode(mode) {
    this.mode = mode;
    this.applyMode();
  }

  applyMode() {
    if (!this.report) { this.requestRender(); return; }
    const m = this.mode;
    if (m === 'zebra') this.v.set_mode(2);
    else if (HEAT[m]) {
      const info = this.heatInfo(m);
      if (info) {
        this.v.set_scalar(info.values, info.min, info.max);
        this.v.set_mode(1);
      } else {
        this.v.set_panel_colors(panelColors(this.report, 'type'));
        this.v.set_mode(0);
      }
    } else {
      this.v.set_panel_colors(panelColors(this.report, m));
      this.v.set_mode(0);
    }
    this.requestRender();
  }

  setSelected(id) { this.v.set_selected(id); this.requestRender(); }
  setGhost(on) { this.v.set_ghost(on); this.requestRender(); }
  setSeams(on) { this.v.set_seams(on); this.requestRender(); }
  /// The cylinder and cone panels' axes, in magenta (the seed's Fig. 9).
  setAxes(on) { this.v.set_show_axes(on); this.requestRender(); }
  camera() { return Array.from(this.v.camera()); }
  setCamera(c) { if (c?.length === 6) { this.v.set_camera(new Float32Array(c)); this.requestRender(); } }

  pickAt(clientX, clientY) {
    const r = this.canvas.getBoundingClientRect();
    const sx = this.canvas.width / r.width, sy = this.canvas.height / r.height;
    return this.v.pick((clientX - r.left) * sx, (clientY - r.top) * sy);
  }

  /// Mouse, pen and touch through pointer events: one pointer orbits (pans with the right or
  /// middle button or shift), two touching pointers pinch-zoom and pan by their midpoint.
  bindMouse() {
    const c = this.canvas;
    let drag = null;
    const touches = new Map(); // pointerId → {x, y} of the pointers down
    let pinch = null;          // {d, mx, my} of the two pointers at the last move
    const two = () => {
      const [a, b] = [...touches.values()];
      return { d: Math.hypot(a.x - b.x, a.y - b.y), mx: (a.x + b.x) / 2, my: (a.y + b.y) / 2 };
    };
    c.addEventListener('contextmenu', (e) => e.preventDefault());
    c.addEventListener('pointerdown', (e) => {
      c.setPointerCapture(e.pointerId);
      touches.set(e.pointerId, { x: e.clientX, y: e.clientY });
      if (touches.size === 2) { pinch = two(); drag = null; return; }
      drag = { x: e.clientX, y: e.clientY, x0: e.clientX, y0: e.clientY, pan: e.button === 2 || e.button === 1 || e.shiftKey };
    });
    c.addEventListener('pointermove', (e) => {
      if (touches.has(e.pointerId)) touches.set(e.pointerId, { x: e.clientX, y: e.clientY });
      const dpr = window.devicePixelRatio || 1;
      if (pinch && touches.size === 2) {
        const p = two();
        if (p.d > 0 && pinch.d > 0) this.v.zoom(pinch.d / p.d);
        this.v.pan((p.mx - pinch.mx) * dpr, (p.my - pinch.my) * dpr);
        pinch = p;
        this.requestRender();
        return;
      }
      if (!drag) return;
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      drag.x = e.clientX;
      drag.y = e.clientY;
      if (drag.pan) this.v.pan(dx * dpr, dy * dpr);
      else this.v.orbit(dx, dy);
      this.requestRender();
    });
    const up = (e) => {
      touches.delete(e.pointerId);
      if (pinch) { if (touches.size < 2) pinch = null; drag = null; return; }
      if (e.type === 'pointerup' && drag && Math.hypot(e.clientX - drag.x0, e.clientY - drag.y0) < 4 && e.button === 0) {
        this.onPick(this.pickAt(e.clientX, e.clientY));
      }
      drag = null;
    };
    c.addEventListener('pointerup', up);
    c.addEventListener('pointercancel', up);
    c.addEventListener('wheel', (e) => {
      e.preventDefault();
      this.v.zoom(Math.exp(e.deltaY * 0.0015));
      this.requestRender();
    }, { passive: false });
    c.addEventListener('dblclick', () => this.fit());
  }

  /// A PNG of the current view (rendered and copied in one task, as WebGL requires).
  screenshot() {
    this.renderNow();
    const copy = document.createElement('canvas');
    copy.width = this.canvas.width;
    copy.height = this.canvas.height;
    copy.getContext('2d').drawImage(this.canvas, 0, 0);
    return new Promise((resolve) => copy.toBlob(resolve, 'image/png'));
  }
}
