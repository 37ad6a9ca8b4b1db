// Colours shared by the legend, the colour bar and the renderer (display sRGB values, 0..1;
// the renderer decodes them to linear and lights them as the panels' albedo).
// HEAT_STOPS matches heat() in shaders/panels.wgsl.

export const TYPE_COLORS = {
  plane: [0.62, 0.71, 0.80],
  cylinder: [0.36, 0.70, 0.42],
  cone: [0.20, 0.65, 0.65],
  paraboloid: [0.95, 0.62, 0.25],
  torus: [0.58, 0.42, 0.78],
  cubic: [0.88, 0.35, 0.33],
  custom: [0.55, 0.22, 0.35],
};

export const TYPE_ORDER = ['plane', 'cylinder', 'cone', 'paraboloid', 'torus', 'cubic', 'custom'];

export const HEAT_STOPS = [
  [0.19, 0.25, 0.80],
  [0.15, 0.70, 0.90],
  [0.30, 0.80, 0.35],
  [0.98, 0.85, 0.20],
  [0.85, 0.15, 0.12],
];

export function typeColor(t) {
  return TYPE_COLORS[t] ?? [0.6, 0.6, 0.6];
}

export function css([r, g, b]) {
  const c = (v) => Math.round(Math.max(0, Math.min(1, v)) * 255);
  return `rgb(${c(r)}, ${c(g)}, ${c(b)})`;
}

export function heat(t) {
  const x = Math.max(0, Math.min(1, t)) * 4;
  const i = Math.min(3, Math.floor(x));
  const f = Math.min(1, x - i);
  const a = HEAT_STOPS[i], b = HEAT_STOPS[i + 1];
  return a.map((v, k) => v + (b[k] - v) * f);
}

function hsv(h, s, v) {
  const i = Math.floor(h * 6), f = h * 6 - i;
  const p = v * (1 - s), q = v * (1 - f * s), t = v * (1 - (1 - f) * s);
  return [[v, t, p], [q, v, p], [p, v, t], [p, q, v], [t, p, v], [v, p, q]][((i % 6) + 6) % 6];
}

/// Per-panel RGBA for a colour mode ('type' | 'mold'), from the report.
export function panelColors(report, mode) {
  const n = report.panels.length;
  const out = new Float32Array(n * 4);
  const maxReuse = Math.max(1, ...report.molds.map((m) => m.panel_count));
  report.panels.forEach((p, i) => {
    let c;
    if (mode === 'mold') {
      const m = report.molds[p.mold];
      const reuse = m ? m.panel_count : 1;
      // Hue by mold id (golden-ratio spacing), saturation by reuse: pale = one-off, vivid = reused.
      const s = 0.15 + 0.8 * (maxReuse > 1 ? (reuse - 1) / (maxReuse - 1) : 0);
      c = hsv((p.mold * 0.618034) % 1, s, 0.92);
    } else {
      c = typeColor(p.type);
    }
    out.set([c[0], c[1], c[2], 1], i * 4);
  });
  return out;
}
