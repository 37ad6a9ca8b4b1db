// Shared set-up for the browser tests: a static server for dist/ on a free localhost port,
// Debian's chromium through playwright-core (flags from shared/TOOLCHAIN.md), and helpers that
// check what the page shows.
import http from 'node:http';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
export const DIST = process.env.PANELING_DIST ?? path.join(root, 'dist');
export const ARTIFACTS = path.join(root, 'test-artifacts');
fs.mkdirSync(ARTIFACTS, { recursive: true });

const TYPES = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8', '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8', '.wasm': 'application/wasm', '.json': 'application/json', '.png': 'image/png',
  '.svg': 'image/svg+xml', '.wgsl': 'text/plain; charset=utf-8',
};

/// Serves dist/ (or `root`, e.g. an unzipped published site) under `prefix` (a sub-path, to
/// check that every URL is relative). `hook(rel, res)` may answer a request itself (true).
/// `cache`: the Cache-Control header (no-store: every load as a first visit).
export function serve(prefix = '/app/', { root = DIST, hook = null, cache = 'no-store' } = {}) {
  const server = http.createServer((req, res) => {
    const url = new URL(req.url, 'http://x');
    if (!url.pathname.startsWith(prefix)) { res.writeHead(404); res.end('outside the app'); return; }
    let rel = decodeURIComponent(url.pathname.slice(prefix.length)) || 'index.html';
    if (hook?.(rel, res)) return;
    const file = path.join(root, path.normalize(rel));
    if (!file.startsWith(root) || !fs.existsSync(file) || fs.statSync(file).isDirectory()) { res.writeHead(404); res.end('not found'); return; }
    res.writeHead(200, { 'content-type': TYPES[path.extname(file)] ?? 'application/octet-stream', 'cache-control': cache,
      ...(cache === 'no-store' ? {} : { 'last-modified': fs.statSync(file).mtime.toUTCString() }) });
    fs.createReadStream(file).pipe(res);
  });
  return new Promise((resolve) => server.listen(0, '127.0.0.1', () => {
    const { port } = server.address();
    resolve({ server, origin: `http://127.0.0.1:${port}`, url: `http://127.0.0.1:${port}${prefix}`, close: () => new Promise((r) => server.close(r)) });
  }));
}

const BASE_ARGS = ['--no-sandbox', '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run'];
const WEBGPU_ARGS = ['--enable-unsafe-webgpu', '--enable-features=Vulkan', '--use-vulkan=swiftshader', '--use-angle=swiftshader'];

// More flags for experiments, e.g. PANELING_CHROMIUM_ARGS='--js-flags=--no-liftoff'.
const EXTRA_ARGS = (process.env.PANELING_CHROMIUM_ARGS ?? '').split(' ').filter(Boolean);
const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';

/// Chromium with the SwiftShader WebGPU flags, for both backends: 'webgl2' pages are opened with
/// ?backend=webgl2. (The flags also give the compositor a GPU; without them every WebGL frame is
/// read back synchronously on the main thread, 100-200 ms per frame here.) `plain: true`
/// launches without them: no WebGPU adapter, so the page must fall back to WebGL2 by itself.
export function launch(backend, { plain = false } = {}) {
  return chromium.launch({
    executablePath: CHROMIUM,
    args: [...(plain ? BASE_ARGS : [...BASE_ARGS, ...WEBGPU_ARGS]), ...EXTRA_ARGS],
  });
}

/// A browser on its own profile in `dir` (as a visitor's browser keeps one: its HTTP cache and
/// V8's cache of compiled wasm outlive a page), with `launch`'s flags; returns its context.
export function launchProfile(backend, dir) {
  return chromium.launchPersistentContext(dir, {
    executablePath: CHROMIUM,
    viewport: { width: 1280, height: 800 },
    args: [...BASE_ARGS, ...WEBGPU_ARGS, ...EXTRA_ARGS],
  });
}

export const BACKENDS = (process.env.PANELING_BACKENDS ?? 'webgpu,webgl2').split(',');

/// Opens the app; records console errors, page errors and requests that leave the origin.
export async function openPage(browser, srv, backend, query = '') {
  // backend: 'webgpu' | 'webgl2' (adds ?backend=webgl2) | 'auto' (no query: the page decides).
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, acceptDownloads: true });
  const page = await context.newPage();
  const log = { console: [], errors: [], foreign: [] };
  page.on('console', (m) => log.console.push(`${m.type()}: ${m.text()}`));
  page.on('pageerror', (e) => log.errors.push(String(e)));
  const watch = (req) => {
    const u = req.url();
    if (!(u.startsWith(srv.origin + '/') || u.startsWith('data:') || u.startsWith('blob:'))) log.foreign.push(u);
  };
  page.on('request', watch);
  context.on('request', watch); // worker requests too
  const q = new URLSearchParams(query);
  if (backend === 'webgl2') q.set('backend', 'webgl2');
  const qs = q.toString();
  await page.goto(srv.url + (qs ? `?${qs}` : ''));
  return { context, page, log };
}

/// Waits until #status has one of `states` (comma list); returns the state.
export async function waitState(page, states = 'done', timeout = 900000) {
  const want = states.split(',');
  await page.waitForFunction((w) => w.includes(document.getElementById('status')?.dataset.state), want, { timeout });
  return page.$eval('#status', (s) => s.dataset.state);
}

/// Pixel statistics of the canvas from a screenshot, decoded in the page: distinct colours and
/// the luminance variance. A blank canvas has one colour and zero variance.
export async function canvasStats(page, file) {
  const canvas = await page.$('#canvas');
  const png = await canvas.screenshot(file ? { path: file } : {});
  return page.evaluate(async (b64) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = new OffscreenCanvas(img.width, img.height);
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, img.width, img.height).data;
    const colours = new Set();
    let s = 0, s2 = 0, n = 0, magenta = 0;
    for (let i = 0; i < d.length; i += 16) {
      const l = 0.299 * d[i] + 0.587 * d[i + 1] + 0.114 * d[i + 2];
      s += l; s2 += l * l; n++;
      if (d[i] > 170 && d[i + 1] < 90 && d[i + 2] > 170) magenta++;
      colours.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
    }
    const mean = s / n;
    // magenta: sampled pixels of the axes' colour (view.js setAxes).
    return { width: img.width, height: img.height, colours: colours.size, variance: s2 / n - mean * mean, mean, magenta };
  }, png.toString('base64'));
}

/** OBJ text of a flat 2 m × 2 m square of n × n quads at z = 0 (each quad as two triangles when
 * `tri`). */
export function flatGridObj(n, tri) {
  const v = [], f = [];
  for (let j = 0; j <= n; j++) for (let i = 0; i <= n; i++) v.push(`v ${(2 * i) / n} ${(2 * j) / n} 0`);
  const id = (i, j) => j * (n + 1) + i + 1;
  for (let j = 0; j < n; j++) for (let i = 0; i < n; i++) {
    if (tri) f.push(`f ${id(i, j)} ${id(i + 1, j)} ${id(i + 1, j + 1)}`, `f ${id(i, j)} ${id(i + 1, j + 1)} ${id(i, j + 1)}`);
    else f.push(`f ${id(i, j)} ${id(i + 1, j)} ${id(i + 1, j + 1)} ${id(i, j + 1)}`);
  }
  return [...v, ...f].join('\n') + '\n';
}

/// OBJ text of an `n` × `m` grid of quads (each as two triangles when `tri`) over the unit
/// square mapped by `at(u, v)` → [x, y, z].
function gridObj(n, m, tri, at) {
  const v = [], f = [];
  for (let j = 0; j <= m; j++) for (let i = 0; i <= n; i++) v.push(`v ${at(i / n, j / m).map((x) => x.toFixed(9)).join(' ')}`);
  const id = (i, j) => j * (n + 1) + i + 1;
  for (let j = 0; j < m; j++) for (let i = 0; i < n; i++) {
    if (tri) f.push(`f ${id(i, j)} ${id(i + 1, j)} ${id(i + 1, j + 1)}`, `f ${id(i, j)} ${id(i + 1, j + 1)} ${id(i, j + 1)}`);
    else f.push(`f ${id(i, j)} ${id(i + 1, j)} ${id(i + 1, j + 1)} ${id(i, j + 1)}`);
  }
  return `${v.join('\n')}\n${f.join('\n')}\n`;
}

/// A small curved input that solves in well under a second: a cylindrical patch (radius 3 m,
/// 1.2 rad × 2 m) as a triangle surface, and a `nu` × `nv` quad layout on it. OBJ text.
export function smallInput(nu = 4, nv = 3) {
  const at = (u, v) => { const a = -0.6 + 1.2 * u; return [3 * Math.sin(a), 2 * v, 3 * Math.cos(a) - 3]; };
  return { surface: gridObj(48, 32, true, at), layout: gridObj(nu, nv, false, at) };
}

/// A 3 × 2 m sheet folded along x = 1.5 (z = 0.3 |x − 1.5|: F turns by 33° there), as OBJ
/// surface (48 × 32 quads, two triangles each) and layout (4 × 2 quads, the fold along their
/// middle column edge, so two seams lie on it); nothing marked sharp.
export function foldedInput() {
  const at = (u, v) => [3 * u, 2 * v, 0.3 * Math.abs(3 * u - 1.5)];
  return { surface: gridObj(48, 32, true, at), layout: gridObj(4, 2, false, at) };
}

/// Opens the page without an example and loads + solves the small input; returns the page.
export async function openSmall(browser, srv, backend, query = '') {
  const o = await openPage(browser, srv, backend, `example=none${query ? `&${query}` : ''}`);
  await waitState(o.page, 'idle,done');
  await o.page.evaluate(async ({ surface, layout }) => {
    await window.paneling.loadFiles([new File([surface], 'patch.obj'), new File([layout], 'patch-layout.obj')]);
    await window.paneling.solve({});
  }, smallInput());
  return o;
}
