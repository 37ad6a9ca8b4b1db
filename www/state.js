// Links to a view: what the page shows (the model, the thresholds or the frontier point, the
// colour mode, the camera, presentation on or off) as URL parameters, and back. Pure functions
// over URLSearchParams, no DOM: the page (present.js) and the tests use them.
//
//   example=NAME          a built-in model (left out in a published site: its model is the site's)
//   k, d, dev             kink (°), divergence and deviation (mm) of a plain solve
//   costs=glass|metal|{…} the cost preset, or a cost table as JSON
//   types=plane,cone,…    the mold types (left out when they are the default set)
//   crease=DEG            crease detection above DEG (left out when off)
//   fk=…&fd=…             the frontier grid's kink and divergence axes …
//   pk, pd                … and the point of it shown (a frontier point link)
//   mode=NAME             the colour mode (left out for `type`)
//   cam=a,b,c,d,e,f       the camera (View.camera())
//   present               presentation mode

export const DEFAULT_TYPES = ['plane', 'cylinder', 'paraboloid', 'torus', 'cubic', 'cone'];
export const COLOR_MODES = ['type', 'mold', 'divergence', 'kink', 'deviation', 'importance', 'zebra'];
/// Parameters that make a URL a link to a view (the page then ignores the autosave).
const LINK_KEYS = ['k', 'd', 'dev', 'fk', 'pk', 'cam', 'mode', 'costs', 'types', 'crease'];

/// Shortest text that reads back to the same float64 (JS's own number printing).
const num = (x) => String(Number(x));
/// Nine significant digits: the camera is float32, which nine digits give back exactly.
const cam9 = (x) => String(Number(Number(x).toPrecision(9)));

/// The query string (without `?`) of a view. `s`: {example, options: {kink_deg, divergence_mm,
/// deviation_mm, costs, types, sharp_auto_deg}, grid: {kink_deg, divergence_mm} | null, point:
/// {kink_deg, divergence_mm} | null, mode, camera: number[6] | null, present}.
export function encodeState(s) {
  const q = new URLSearchParams();
  if (s.example) q.set('example', s.example);
  const o = s.options ?? {};
  if (s.point && s.grid) {
    q.set('fk', s.grid.kink_deg.map(num).join(','));
    q.set('fd', s.grid.divergence_mm.map(num).join(','));
    q.set('pk', num(s.point.kink_deg));
    q.set('pd', num(s.point.divergence_mm));
  } else {
    if (o.kink_deg != null) q.set('k', num(o.kink_deg));
    if (o.divergence_mm != null) q.set('d', num(o.divergence_mm));
  }
  if (o.deviation_mm != null) q.set('dev', num(o.deviation_mm));
  if (typeof o.costs === 'string') q.set('costs', o.costs);
  else if (o.costs && typeof o.costs === 'object') q.set('costs', JSON.stringify(o.costs));
  if (Array.isArray(o.types) && o.types.join() !== DEFAULT_TYPES.join()) q.set('types', o.types.join(','));
  if (o.sharp_auto_deg != null) q.set('crease', num(o.sharp_auto_deg));
  if (s.mode && s.mode !== 'type') q.set('mode', s.mode);
  if (s.camera?.length === 6) q.set('cam', s.camera.map(cam9).join(','));
  if (s.present) q.set('present', '');
  // Commas are fine in a query: left readable.
  return q.toString().replace(/%2C/g, ',').replace(/present=(&|$)/, 'present$1');
}

const numbers = (text, what) => {
  const v = text.split(',').map(Number);
  if (!v.length || v.some((x) => !Number.isFinite(x))) throw new Error(`link: ${what} must be numbers separated by commas, got "${text}"`);
  return v;
};
const positive = (text, what) => {
  const [x] = numbers(text, what);
  if (!(x > 0)) throw new Error(`link: ${what} must be a positive number, got "${text}"`);
  return x;
};

/// True when the URL carries a view (thresholds, a frontier point, a camera …).
export function isLink(params) {
  return LINK_KEYS.some((k) => params.has(k));
}

/// The view a URL asks for: {example, options (only what it names), grid, point, mode, camera,
/// present}. Throws an Error naming the parameter for a malformed one.
export function decodeState(params) {
  const s = { example: params.get('example'), options: {}, grid: null, point: null, mode: null, camera: null, present: params.has('present') };
  const o = s.options;
  if (params.has('k')) o.kink_deg = positive(params.get('k'), 'k (kink °)');
  if (params.has('d')) o.divergence_mm = positive(params.get('d'), 'd (divergence mm)');
  if (params.has('dev')) o.deviation_mm = positive(params.get('dev'), 'dev (deviation mm)');
  if (params.has('costs')) {
    const c = params.get('costs');
    if (c.startsWith('{')) {
      try { o.costs = JSON.parse(c); } catch (e) { throw new Error(`link: costs is not a cost table (${e.message})`); }
    } else o.costs = c;
  }
  if (params.has('types')) o.types = params.get('types').split(',').filter(Boolean);
  if (params.has('crease')) o.sharp_auto_deg = positive(params.get('crease'), 'crease (°)');
  if (params.has('pk') || params.has('pd')) {
    if (!(params.has('pk') && params.has('pd'))) throw new Error('link: a frontier point needs both pk and pd');
    s.point = { kink_deg: positive(params.get('pk'), 'pk (kink °)'), divergence_mm: positive(params.get('pd'), 'pd (divergence mm)') };
    if (params.has('fk') && params.has('fd')) s.grid = { kink_deg: numbers(params.get('fk'), 'fk'), divergence_mm: numbers(params.get('fd'), 'fd') };
  }
  if (params.has('mode')) {
    const m = params.get('mode');
    if (!COLOR_MODES.includes(m)) throw new Error(`link: mode "${m}" is not one of ${COLOR_MODES.join(', ')}`);
    s.mode = m;
  }
  if (params.has('cam')) {
    const c = numbers(params.get('cam'), 'cam');
    if (c.length !== 6) throw new Error(`link: cam needs 6 numbers, got ${c.length}`);
    s.camera = c;
  }
  return s;
}
