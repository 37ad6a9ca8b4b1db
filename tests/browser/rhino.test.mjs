// Rhino files in the page (SPEC section 10), on both backends: a `.3dm` written here
// with rhino3dm (a NURBS quarter cylinder, r = 5 m, with a 3 × 3 layout of closed polylines)
// dropped on the file input loads, says what chord error its meshing reached, solves to one
// cylinder mold of the true radius and draws green cylinder panels; rhino3dm is fetched only
// then, from dist/vendor (no request leaves the origin); Export › Rhino 3DM downloads a file that
// rhino3dm reads back (layers, panels with user strings, units); a file without role layers says
// which mesh it took; a truncated file and a layout off the surface give messages naming the
// file and the object while the previous model and result stay. Under the Content-Security-
// Policy of the published site (script-src 'self' 'wasm-unsafe-eval') on the page, a .3dm
// loads (rhino3dm runs in a module worker, which the page's policy does not cover); with that
// policy on the worker scripts too, the page says why it cannot (rhino3dm needs 'unsafe-eval').
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';
import { serve, launch, openPage, waitState, ARTIFACTS, BACKENDS, DIST } from './helpers.mjs';
import { rhino3dm } from '../../www/rhino.js';
import * as fx from '../node/rhino-fixtures.mjs';

const srv = await serve('/app/');
after(() => srv.close());
const rh = await rhino3dm();

/// Share of canvas pixels in the cylinder colour's hue (green over red and blue), from a screenshot.
async function greenShare(page, file) {
  const png = await (await page.$('#canvas')).screenshot({ path: file });
  return page.evaluate(async (b64) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = new OffscreenCanvas(img.width, img.height);
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, img.width, img.height).data;
    let green = 0, n = 0;
    for (let i = 0; i < d.length; i += 16, n++) if (d[i + 1] > d[i] + 25 && d[i + 1] > d[i + 2] + 15) green++;
    return green / n;
  }, png.toString('base64'));
}

const drop = (page, name, bytes) => page.setInputFiles('#file-input', { name, mimeType: 'application/octet-stream', buffer: Buffer.from(bytes) });

for (const backend of BACKENDS) {
  describe(`Rhino files on ${backend}`, () => {
    let browser;
    before(async () => { browser = await launch(backend); });
    after(async () => { await browser?.close(); });

    test('a .3dm loads, solves to one cylinder mold, exports back to a .3dm; bad files keep the result', async () => {
      const { page, context, log } = await openPage(browser, srv, backend, 'example=none&fresh');
      const fetched = [];
      context.on('request', (r) => { if (/rhino3dm/.test(r.url())) fetched.push(r.url()); });
      await waitState(page, 'idle,done');
      assert.deepEqual(fetched, [], 'rhino3dm is not loaded before a .3dm arrives');

      // The file input: load, then the page solves.
      await drop(page, 'tower.3dm', fx.cylinderModel(rh));
      await waitState(page, 'done,error');
      const errors = await page.$eval('#errors', (e) => e.textContent);
      assert.equal(errors, '', errors);
      const info = await page.$eval('#input-info', (e) => e.textContent);
      assert.match(info, /tower\.3dm \(mm\); surface: 1 NURBS face\(s\) on layer "surface", \d+ triangles; NURBS meshed to a chord error of 0\.1[0-5]\d* mm measured at \d+ points \(target 0\.15 mm/);
      assert.ok(fetched.some((u) => u.endsWith('/app/vendor/rhino3dm.wasm')), fetched.join(' '));
      const rep = await page.evaluate(() => window.paneling.report());
      assert.equal(rep.units, 'mm');
      assert.deepEqual(rep.molds.map((m) => m.type), ['cylinder']);
      assert.ok(Math.abs(rep.molds[0].params.radius - 5000) < 0.5, `radius ${rep.molds[0].params.radius}`);
      // Drawn: the result's frame comes before its tables, and firstResultAt after them.
      await page.waitForFunction(() => window.paneling.metrics().firstResultAt != null);
      const green = await greenShare(page, `${ARTIFACTS}/rhino-${backend}.png`);
      assert.ok(green > 0.02, `cylinder panels drawn in green: ${green} of the pixels`);

      // Export › Rhino 3DM, read back here.
      const [dl] = await Promise.all([page.waitForEvent('download'), page.click('[data-export="3dm"]')]);
      assert.equal(dl.suggestedFilename(), 'tower.3dm');
      const out = `${ARTIFACTS}/${backend}-export.3dm`;
      await dl.saveAs(out);
      const doc = rh.File3dm.fromByteArray(new Uint8Array(fs.readFileSync(out)));
      assert.ok(doc, 'the export reads back');
      assert.equal(doc.settings().modelUnitSystem.value, rh.UnitSystem.Millimeters.value);
      const layers = Array.from({ length: doc.layers().count }, (_, i) => doc.layers().get(i).fullPath);
      for (const l of ['Paneling::cylinder', 'Paneling::seams', 'Paneling::molds']) assert.ok(layers.includes(l), layers.join(', '));
      const panels = [];
      for (let i = 0; i < doc.objects().count; i++) {
        const o = doc.objects().get(i);
        if (layers[o.attributes().layerIndex] === 'Paneling::cylinder') panels.push(Object.fromEntries(o.attributes().getUserStrings()));
      }
      assert.equal(panels.length, 9);
      for (const s of panels) {
        for (const k of ['panel', 'mold', 'type', 'cost', 'max_kink_deg', 'max_divergence_mm', 'max_deviation_mm']) assert.ok(s[k] != null, `${k} in ${JSON.stringify(s)}`);
        assert.equal(Number(s.max_deviation_mm), rep.panels[Number(s.panel)].max_deviation_mm);
      }
      doc.delete();

      // Bad files: the message names the file (and the object); model and result stay.
      const cost = rep.total_cost;
      await drop(page, 'cut.3dm', fx.cylinderModel(rh).slice(0, 700));
      await waitState(page, 'error');
      assert.match(await page.$eval('#errors', (e) => e.textContent), /cut\.3dm: not a Rhino \.3dm file, or a damaged or truncated one/);
      const msg = await page.evaluate(async (b) => {
        try { await window.paneling.loadFiles([new File([new Uint8Array(b)], 'off.3dm')]); return null; } catch (e) { return e.message; }
      }, [...fx.cylinderModel(rh, { offset: 200 })]);
      assert.match(msg, /^off\.3dm: layer "layout", object 5 \(PolylineCurve, id [0-9a-f-]+\): the corner \(2600, 4500, 2000\) is not on the surface/);
      assert.equal(await page.evaluate(() => window.paneling.report().total_cost), cost, 'the previous result stays');
      assert.equal(await page.$eval('#input-info', (e) => e.textContent), info, 'the previous model stays');

      // No role layers: the page says which mesh it took.
      await drop(page, 'plain.3dm', fx.plainMeshesModel(rh));
      await waitState(page, 'done');
      assert.match(await page.$eval('#input-info', (e) => e.textContent), /took mesh 1 on layer "Default" \(900 faces\) as the surface \(it has more faces\) and mesh 0 on layer "Default" \(9 faces\) as the layout/);
      assert.equal((await page.evaluate(() => window.paneling.report())).panels.length, 9);
      assert.deepEqual(log.foreign, [], 'no request leaves the origin');
      assert.deepEqual(log.errors, []);
      await context.close();
    });
  });
}

/// dist/ under /app/ with a Content-Security-Policy header on the page alone (as the published
/// site's <meta> gives it) or on every response (the worker scripts too).
function cspServer(policy, everywhere) {
  const types = { '.html': 'text/html', '.js': 'text/javascript', '.wasm': 'application/wasm', '.css': 'text/css' };
  const server = http.createServer((req, res) => {
    const rel = new URL(req.url, 'http://x').pathname.replace(/^\/app\//, '') || 'index.html';
    const file = path.join(DIST, path.normalize(rel));
    if (!file.startsWith(DIST) || !fs.existsSync(file) || fs.statSync(file).isDirectory()) { res.writeHead(404); res.end(); return; }
    const headers = { 'content-type': types[path.extname(file)] ?? 'application/octet-stream' };
    if (everywhere || rel === 'index.html') headers['content-security-policy'] = policy;
    res.writeHead(200, headers);
    fs.createReadStream(file).pipe(res);
  });
  return new Promise((resolve) => server.listen(0, '127.0.0.1', () => resolve({ url: `http://127.0.0.1:${server.address().port}/app/`, close: () => new Promise((r) => { server.close(r); server.closeAllConnections(); }) })));
}

test('the published site\'s Content-Security-Policy: on the page, a .3dm loads (rhino3dm runs in a worker); on the worker scripts too, the page says why not', async () => {
  const backend = BACKENDS.at(-1);
  const browser = await launch(backend);
  const csp = "default-src 'self'; script-src 'self' 'wasm-unsafe-eval'";
  try {
    for (const everywhere of [false, true]) {
      const s = await cspServer(csp, everywhere);
      const context = await browser.newContext();
      const page = await context.newPage();
      const violations = [];
      // (The page's inline styles are the present helper's business: only scripts count here.)
      page.on('console', (m) => { if (/Content Security Policy/i.test(m.text()) && /script-src|unsafe-eval|worker-src/.test(m.text())) violations.push(m.text()); });
      await page.goto(`${s.url}?example=none&fresh${backend === 'webgl2' ? '&backend=webgl2' : ''}`);
      await waitState(page, 'idle,done');
      const msg = await page.evaluate(async (b) => {
        try {
          await window.paneling.loadFiles([new File([new Uint8Array(b)], 'tower.3dm')]);
          const r = await window.paneling.solve({});
          return `solved: ${r.summary.molds_by_type.cylinder} cylinder mold(s)`;
        } catch (e) { return e.message; }
      }, [...fx.cylinderModel(rh)]);
      if (!everywhere) {
        assert.equal(msg, 'solved: 1 cylinder mold(s)');
        assert.deepEqual(violations, []);
      } else {
        // rhino3dm 8.35.0's embind bindings call `new Function`: without 'unsafe-eval' in the
        // worker's own policy it cannot start.
        assert.match(msg, /cannot start rhino3dm: this page's Content-Security-Policy forbids what it needs \('unsafe-eval' in script-src\)/);
      }
      await context.close();
      await s.close();
    }
  } finally {
    await browser.close();
  }
});
