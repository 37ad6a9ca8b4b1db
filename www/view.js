// The 3-D view: loads the page's wasm (the wgpu renderer), runs the render loop on demand,
// turns mouse input into orbit / pan / zoom, picks panels, applies the colour modes, the
// material, the reflection-line count, the ground, MSAA, and makes PNG images offscreen.
import initViewer, { create_viewer } from './pkg/paneling_viewer.js';
import { panelColors } from './colors.js';

export const HEAT = {
  divergence: { field: 'divergence', unit: 'mm', label: 'divergence', threshold: (t) => t.divergence_mm },
  kink: { field: 'kink', unit: '°', label: 'kink angle', threshold: (t) => t.kink_deg },
  deviation: { field: 'deviation', unit: 'mm', label: 'deviation from the surface', threshold: (t) => t.deviation_mm },
  importance: { field: 'importance', unit: '', label: 'importance (0–1)', threshold: () => null },
};

/// The colour modes' materials (shaders/panels.wgsl); 'auto' follows the cost preset.
const MATERIALS = { matte: 0, glass: 1, metal: 2 };

export class View {
  /// `module`: the renderer's wasm compiled already (boot.js), or null.
  static async create(canvas, forceWebgl2, module = null) {
    await initViewer({ module_or_path: module ?? new URL('./pkg/paneling_viewer_bg.wasm', import.meta.url) });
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
    this.surface = null; // the reference surface's arrays as uploaded (setSurface)
    this.mode = 'type';
    this.material = 'auto';
    this.onPick = () => {};
    this.onFrame = () => {};
    // A frame on a resize; not on the observer's first notice of the size already drawn
    // (each frame is a full-canvas pass: on a software renderer ~0.3 s of CPU beside the solve).
    this.drawn = null; // [width, height] of the last frame, device pixels
    new ResizeObserver(() => {
      const [w, h] = this.deviceSize();
      if (this.drawn?.[0] !== w || this.drawn?.[1] !== h) this.requestRender();
    }).observe(canvas);
    this.bindMouse();
  }

  get frames() {
    return this.v.frames();
  }

  /// The canvas's laid-out size in device pixels: [width, height].
  deviceSize() {
    const dpr = window.devicePixelRatio || 1;
    return [Math.max(1, Math.round(this.canvas.clientWidth * dpr)), Math.max(1, Math.round(this.canvas.clientHeight * dpr))];
  }

  resizeIfNeeded() {
    const [w, h] = this.deviceSize();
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
    if (ok) {
      this.drawn = [this.canvas.width, this.canvas.height];
      this.onFrame(this.v.frames());
    }
    return ok;
  }

  /// Asks for a frame at the next animation frame. None while nothing is loaded: an empty
  /// frame is the background alone, which #view's CSS gradient already shows, so a page that
  /// starts its renderer before its model arrives draws nothing until the surface is set.
  requestRender() {
    if (this.raf || !(this.surface || this.report)) return;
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
    if (fit) this.home();
    this.applyMode();
  }

  /// Clears the panels and shows the loaded surface alone.
  setInput(g) {
    this.report = null;
    this.geometry = null;
    this.v.set_panels(new Float32Array(), new Float32Array(), new Uint32Array(), new Uint32Array(), new Float32Array(), new Uint8Array());
    this.v.set_axes(new Float32Array());
    this.setSurface(g);
    this.home();
  }

  /// Fits the model to 80% of the canvas, keeping the view direction (the Fit button).
  fit() {
    this.resizeIfNeeded();
    this.v.fit(this.radius ?? 1);
    this.requestRender();
  }

  /// The opening view of a new model: three-quarter, a little above eye height, fitted.
  home() {
    this.resizeIfNeeded();
    this.v.home(this.radius ?? 1);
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

  /// 'auto' (glass or metal after the result's cost preset, matte for a custom table),
  /// 'matte', 'glass' or 'metal'.
  setMaterial(m) {
    this.material = m;
    this.applyMaterial();
    this.requestRender();
  }

  /// The material drawn now (resolving 'auto').
  get materialShown() {
    if (this.material !== 'auto') return this.material;
    const preset = this.report?.cost_table?.name;
    return preset in MATERIALS ? preset : 'matte';
  }

  applyMaterial() {
    this.v.set_material(MATERIALS[this.materialShown] ?? 0);
  }

  /// Reflection lines across the model (1 to 200).
  setStripes(n) {
    const k = Number(n);
    if (!(k >= 1 && k <= 200)) throw new Error(`reflection lines: ${n} stripes, expected 1 to 200`);
    this.v.set_zebra_stripes(k);
    this.requestRender();
  }

  /// The ground disc with the model's contact shadow.
  setGround(on) { this.v.set_ground(!!on); this.requestRender(); }

  /// 4 asks for 4× MSAA (the default; one sample where the adapter refuses it), 1 turns it off.
  setMsaa(samples) { this.v.set_samples(samples); this.requestRender(); }
  get samples() { return this.v.samples(); }

  /// The lights of the current view and the eye, for tests: world directions towards the
  /// lights, linear colours (the formula is lit() in shaders/common.wgsl).
  lighting() {
    const l = Array.from(this.v.lighting());
    return {
      key: l.slice(0, 3), keyIntensity: l[3], fill: l.slice(4, 7), fillIntensity: l[7],
      sky: l.slice(8, 11), backFactor: l[11], ground: l.slice(12, 15), specular: l[15], shininess: l[16],
      eye: Array.from(this.v.eye()), target: this.camera().slice(0, 3), samples: this.samples,
      msaaRefused: this.v.msaa_refused() ?? null,
    };
  }

  applyMode() {
    this.applyMaterial();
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

  /// The current view drawn offscreen at `scale` × the canvas size: {width, height, rgba}.
  async image({ scale = 1, transparent = false } = {}) {
    this.resizeIfNeeded();
    this.v.begin_image(scale, transparent);
    const t0 = performance.now();
    for (;;) {
      const img = this.v.poll_image();
      if (img) return img;
      if (performance.now() - t0 > 60000) throw new Error('the image took over a minute to read back');
      await new Promise((r) => setTimeout(r, 2));
    }
  }

  /// A PNG of the current view at `scale` × the canvas size (1, 2 or 4), optionally on a
  /// transparent background.
  async screenshot({ scale = 1, transparent = false } = {}) {
    const { width, height, rgba } = await this.image({ scale, transparent });
    const c = document.createElement('canvas');
    c.width = width;
    c.height = height;
    c.getContext('2d').putImageData(new ImageData(new Uint8ClampedArray(rgba.buffer, rgba.byteOffset, rgba.length), width, height), 0, 0);
    const blob = await new Promise((resolve) => c.toBlob(resolve, 'image/png'));
    if (!blob) throw new Error(`the browser could not encode a ${width} × ${height} PNG`);
    return blob;
  }
}
