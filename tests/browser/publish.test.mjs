// Publishing: the page's publish() zips a static site (fflate); unzipped (fflate in Node) and
// served under a sub-path it opens in presentation mode with the paneling on screen (first
// from its opening frame), every frontier point shown with no solver run and no request
// leaving the origin; the title is shown as text; the camera views saved when publishing are
// its views 1–9, and views saved in the browser override them. A site whose frontier is
// truncated or of another model, whose model is missing, or whose opening frame is missing,
// truncated or of another model, says so and falls back to what it has.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { unzipSync } from 'fflate';
import { decodeOpening, checkOpening } from '../../www/opening.js';
import { serve, launch, openPage, waitState, canvasStats, ARTIFACTS, BACKENDS } from './helpers.mjs';

const app = await serve('/app/');
after(() => app.close());
const backend = BACKENDS[0];
const TITLE = '<img src=x onerror=alert(1)> Hall façade';
const GRID = { kink_deg: [0.3, 3], divergence_mm: [0.1, 3] };

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'paneling-site-'));
after(() => fs.rmSync(tmp, { recursive: true, force: true }));

/// Opens the site in `dir` under a sub-path; `hook` may answer some files itself.
async function openSite(browser, dir, hook) {
  const srv = await serve('/demo/site/', { root: dir, hook });
  const o = await openPage(browser, srv, backend);
  o.srv = srv;
  return o;
}

describe('publish', () => {
  let browser;
  let site; // the unzipped folder
  before(async () => { browser = await launch(backend); });
  after(async () => { await browser?.close(); });

  test('publish() → zip → unzip → served under a sub-path: presentation mode, no solver run, no foreign request', async () => {
    const { page, context } = await openPage(browser, app, backend, 'example=grid12&fresh');
    await waitState(page, 'done');
    // A camera view saved in presentation mode goes into the site.
    await page.evaluate(async () => { await window.paneling.ready; window.paneling.present(true); });
    await page.keyboard.press('Shift+Digit2');
    const view2 = await page.evaluate(() => window.paneling._presentCameraA());
    await page.evaluate(() => window.paneling.present(false));
    const b64 = await page.evaluate(async ({ grid, title }) => {
      await window.paneling.frontier(grid);
      const blob = await window.paneling.publish({ title, notes: 'Three levels of smoothness.\nSecond line.', currency: '€', cost_factor: 850 });
      const bytes = new Uint8Array(await blob.arrayBuffer());
      let s = '';
      for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
      return btoa(s);
    }, { grid: GRID, title: TITLE });
    // The same through the Publish… dialog: a zip download named after the title. The point the
    // site opens on is on screen: its opening frame is the page's own render geometry.
    const opensOn = await page.evaluate(async () => {
      const f = window.paneling.frontier();
      const order = f.points.filter((p) => p.valid !== false).sort((a, b) => b.total_cost - a.total_cost || a.kink_deg - b.kink_deg || a.divergence_mm - b.divergence_mm);
      const p = order[Math.floor(order.length / 2)];
      await window.paneling.show(p);
      return { kink_deg: p.kink_deg, divergence_mm: p.divergence_mm };
    });
    await page.click('#publish');
    await page.waitForSelector('#publish-dialog[open]');
    assert.equal(await page.inputValue('#publish-dialog input[name=kink_deg]'), GRID.kink_deg.join(', '), 'the computed frontier\'s grid');
    await page.fill('#publish-dialog input[name=title]', 'From the dialog');
    const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#publish-dialog button[value=publish]')]);
    assert.equal(dl.suggestedFilename(), 'From_the_dialog-site.zip');
    const fromDialog = unzipSync(new Uint8Array(fs.readFileSync(await dl.path())));
    assert.equal(JSON.parse(new TextDecoder().decode(fromDialog['model.paneling.json'])).presentation.title, 'From the dialog');
    const shownFrame = decodeOpening(fromDialog['opening.bin'].slice().buffer);
    const dialogFrontier = JSON.parse(new TextDecoder().decode(fromDialog['frontier.json']));
    const at = dialogFrontier.points.find((p) => p.kink_deg === opensOn.kink_deg && p.divergence_mm === opensOn.divergence_mm);
    checkOpening(shownFrame, dialogFrontier, at, fromDialog['model.paneling.json']);
    await context.close();
    const zip = Buffer.from(b64, 'base64');
    fs.writeFileSync(path.join(ARTIFACTS, 'published-grid12.zip'), zip);
    const files = unzipSync(new Uint8Array(zip));
    for (const f of ['index.html', 'model.paneling.json', 'frontier.json', 'opening.bin', 'main.js', 'pkg/paneling_worker_bg.wasm', 'pkg/paneling_viewer_bg.wasm', 'vendor/fflate.js']) {
      assert.ok(files[f], `${f} is in the zip`);
    }
    site = path.join(tmp, 'site');
    for (const [n, bytes] of Object.entries(files)) {
      fs.mkdirSync(path.dirname(path.join(site, n)), { recursive: true });
      fs.writeFileSync(path.join(site, n), bytes);
    }
    const model = JSON.parse(fs.readFileSync(path.join(site, 'model.paneling.json'), 'utf8'));
    assert.equal(model.presentation.title, TITLE);
    assert.equal(model.presentation.cost_factor, 850);
    assert.deepEqual(model.presentation.views, { 2: view2 }, 'the saved view is in the model');

    const o = await openSite(browser, site);
    await o.page.waitForFunction(() => window.paneling?.metrics?.().firstPaneling != null, null, { timeout: 60000 });
    await o.page.waitForSelector('#present-panel:not([hidden])');
    const m = await o.page.evaluate(() => window.paneling.metrics());
    assert.equal(m.solver_runs, 0, 'the paneling came from the stored frontier');
    assert.ok(m.boot.opening != null && m.boot.opening <= m.firstPaneling, `the first frame is the opening frame: ${JSON.stringify(m.boot)}`);
    await o.page.evaluate(() => window.paneling.ready);
    assert.ok(await o.page.evaluate(() => window.paneling.report()?.seams?.length > 0), 'the worker\'s evaluation replaced it');
    const stats = await canvasStats(o.page, path.join(ARTIFACTS, 'published-view.png'));
    assert.ok(stats.colours > 20 && stats.variance > 20, `drawn: ${JSON.stringify(stats)}`);
    await o.page.screenshot({ path: path.join(ARTIFACTS, 'published.png') });
    // Title and notes as text, never HTML.
    const title = await o.page.$eval('#present-panel .p-title', (e) => ({ text: e.textContent, html: e.innerHTML, imgs: e.querySelectorAll('img').length }));
    assert.equal(title.text, TITLE);
    assert.equal(title.imgs, 0);
    assert.match(await o.page.$eval('#present-panel .p-notes', (e) => e.textContent), /Second line/);
    assert.match(await o.page.$eval('#present-panel .p-total', (e) => e.textContent), /^€ [\d,]+$/);
    assert.equal(await o.page.title(), `${TITLE} · Paneling`);
    // Every frontier point, and the API as in the page.
    const n = await o.page.evaluate(async () => {
      const f = window.paneling.frontier();
      for (const p of f.points.filter((q) => q.valid)) await window.paneling.show(p);
      return f.points.length;
    });
    assert.equal(n, GRID.kink_deg.length * GRID.divergence_mm.length);
    assert.equal(await o.page.evaluate(() => window.paneling.metrics().solver_runs), 0, 'no solver run for any point');
    assert.deepEqual(o.log.foreign, [], 'no request left the origin');
    assert.deepEqual(o.log.errors, []);
    assert.deepEqual(o.log.console.filter((l) => /Content Security Policy|Refused to/i.test(l)), []);
    // View 2 is the published one; one saved in this browser overrides it after a reload.
    const cam = () => o.page.evaluate(() => window.paneling._presentCameraA());
    const near = (a, b) => a.length === 6 && a.every((x, i) => Math.abs(x - b[i]) <= 1e-6 * Math.max(1, Math.abs(b[i])));
    await o.page.keyboard.press('Digit2');
    assert.ok(near(await cam(), view2), 'view 2 from the site');
    const c = await o.page.$eval('#canvas', (e) => { const r = e.getBoundingClientRect(); return { x: r.x + r.width / 2, y: r.y + r.height / 2 }; });
    await o.page.mouse.move(c.x, c.y);
    await o.page.mouse.down();
    await o.page.mouse.move(c.x + 70, c.y + 20, { steps: 3 });
    await o.page.mouse.up();
    await o.page.keyboard.press('Shift+Digit2');
    const own = await cam();
    assert.ok(!near(own, view2), 'the camera moved');
    // It can still solve live.
    const live = await o.page.evaluate(() => window.paneling.solve({ kink_deg: 2 }));
    assert.ok(live.total_cost > 0);
    await o.page.reload();
    await o.page.waitForFunction(() => window.paneling?.metrics?.().firstPaneling != null, null, { timeout: 60000 });
    await o.page.keyboard.press('Digit2');
    assert.ok(near(await cam(), own), 'the browser\'s view 2 overrides the site\'s');
    await o.context.close();
    await o.srv.close();
  });

  test('a truncated frontier, a frontier of another model, a missing model: said plainly, with a fallback', async () => {
    assert.ok(site, 'the first test published a site');
    const frontierText = fs.readFileSync(path.join(site, 'frontier.json'), 'utf8');
    const modelText = fs.readFileSync(path.join(site, 'model.paneling.json'), 'utf8');
    const answer = (name, body, type = 'application/json') => (rel, res) => {
      if (rel !== name) return false;
      if (body == null) { res.writeHead(404); res.end('not found'); return true; }
      res.writeHead(200, { 'content-type': type });
      res.end(body);
      return true;
    };
    // The opening frame missing, truncated, or of another model (its header's model hash
    // changed): said; the first frame waits for the worker's evaluation, still no solver run.
    const opening = fs.readFileSync(path.join(site, 'opening.bin'));
    const foreign = Buffer.from(opening);
    const at = foreign.indexOf('"model_hash":"') + 14;
    foreign.write('01234567', at, 'latin1');
    for (const [body, want] of [[null, /opening\.bin is missing/], [opening.subarray(0, opening.length >> 1), /opening\.bin is truncated/],
      [foreign, /opening\.bin is of another model/]]) {
      const o = await openSite(browser, site, answer('opening.bin', body, 'application/octet-stream'));
      await o.page.waitForFunction(() => window.paneling?.metrics?.().firstPaneling != null, null, { timeout: 60000 });
      await o.page.evaluate(() => window.paneling.ready);
      assert.match(await o.page.$eval('#errors', (e) => e.textContent), want);
      assert.match(await o.page.$eval('#errors', (e) => e.textContent), /first frame waits for the stored paneling's evaluation/);
      const m = await o.page.evaluate(() => window.paneling.metrics());
      assert.equal(m.solver_runs, 0, 'the stored paneling, evaluated');
      assert.equal(m.boot.opening, undefined, 'no opening frame drawn');
      assert.deepEqual(o.log.errors, []);
      await o.context.close(); await o.srv.close();
    }

    // Truncated frontier: the error names the file; the site solves live.
    let o = await openSite(browser, site, answer('frontier.json', frontierText.slice(0, frontierText.length >> 1)));
    await waitState(o.page, 'done', 60000);
    assert.match(await o.page.$eval('#errors', (e) => e.textContent), /frontier\.json is truncated.*solves live/);
    assert.equal(await o.page.evaluate(() => window.paneling.metrics().solver_runs), 1);
    await o.context.close(); await o.srv.close();

    // Another model: one layout vertex moved.
    const other = JSON.parse(modelText);
    other.layout.vertices[0][2] += 1e-4;
    o = await openSite(browser, site, answer('model.paneling.json', JSON.stringify(other)));
    await waitState(o.page, 'done', 60000);
    assert.match(await o.page.$eval('#errors', (e) => e.textContent), /another model|project_hash|different model/i);
    assert.equal(await o.page.evaluate(() => window.paneling.metrics().solver_runs), 1, 'solved live');
    await o.context.close(); await o.srv.close();

    // Missing model: said; the frontier's chart and costs are still shown.
    o = await openSite(browser, site, answer('model.paneling.json', null));
    await waitState(o.page, 'error', 60000);
    assert.match(await o.page.$eval('#errors', (e) => e.textContent), /model\.paneling\.json is missing/);
    await o.page.waitForSelector('#present-panel .p-chart svg');
    assert.match(await o.page.$eval('#present-panel .p-total', (e) => e.textContent), /model is missing/);
    assert.deepEqual(o.log.errors, []);
    await o.context.close(); await o.srv.close();
  });
});
