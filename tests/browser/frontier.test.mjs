// The frontier in the page (SPEC sections 7 and 8) on a generated 100-panel layout (the
// `grid100` example), one backend: the kink slider's round trip shows the first paneling again
// (or a cheaper one) without a solve; the frontier computed in workers is monotone, its chart
// draws its lines and points; show() and the snapping sliders run no solver; a value off the
// grid is never dearer than the tighter grid point; a foreign or malformed frontier is refused;
// a cancelled frontier keeps its finished points, marked partial; exports and the autosave.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import { serve, launch, openPage, waitState, ARTIFACTS, BACKENDS } from './helpers.mjs';

const srv = await serve('/app/');
after(() => srv.close());
const backend = BACKENDS[0];

/// Pixels of the chart's screenshot near each of `colours` (hex), decoded in the page.
async function chartPixels(page, colours) {
  const png = await (await page.$('#frontier-chart svg')).screenshot({ path: `${ARTIFACTS}/${backend}-frontier-chart.png` });
  return page.evaluate(async ({ b64, colours }) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = new OffscreenCanvas(img.width, img.height);
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, img.width, img.height).data;
    const want = colours.map((h) => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16)));
    const counts = want.map(() => 0);
    for (let i = 0; i < d.length; i += 4) {
      want.forEach((w, k) => { if (Math.abs(d[i] - w[0]) + Math.abs(d[i + 1] - w[1]) + Math.abs(d[i + 2] - w[2]) < 40) counts[k]++; });
    }
    return { width: img.width, height: img.height, counts };
  }, { b64: png.toString('base64'), colours });
}

describe(`frontier on ${backend}`, () => {
  let browser;
  before(async () => { browser = await launch(backend); });
  after(async () => { await browser?.close(); });

  test('slider round trip, frontier, show without solver runs, snapping, refusals, partial cancel', async () => {
    const { page, context, log } = await openPage(browser, srv, backend, 'example=none&workers=2&fresh');
    await waitState(page, 'idle,done');
    await page.evaluate(() => window.paneling.loadExample('grid100'));
    const runs = () => page.evaluate(() => window.paneling.metrics().solver_runs);

    // The kink slider 1° → 2° → 1°: the first 1° paneling (or a cheaper one), no solve.
    const slide = (v) => page.evaluate((v) => new Promise((resolve) => {
      document.addEventListener('paneling:shown', (e) => resolve(e.detail.summary), { once: true });
      const s = document.getElementById('kink');
      s.value = v;
      s.dispatchEvent(new Event('change'));
    }), v);
    const one = await slide(1);
    const two = await slide(2);
    assert.ok(two.total_cost <= one.total_cost + 1e-9, `2° (${two.total_cost}) dearer than 1° (${one.total_cost})`);
    const r0 = await runs();
    const back = await slide(1);
    assert.ok(back.valid && back.total_cost <= one.total_cost + 1e-9, `1° again: ${back.total_cost} after ${one.total_cost}`);
    assert.equal(await runs(), r0, 'thresholds solved before are shown without the solver');
    assert.equal(await page.evaluate(() => window.paneling.report().thresholds.kink_deg), 1);

    // The frontier: two workers, monotone, never above its points' cold solves.
    assert.equal(await page.evaluate(() => window.paneling.frontier()), null);
    const f = await page.evaluate(() => window.paneling.frontier({ kink_deg: [0.5, 1, 2], divergence_mm: [3, 6] }));
    assert.equal(f.format, 'paneling-frontier');
    assert.equal(f.points.length, 6);
    assert.equal(f.partial, false);
    for (const a of f.points) {
      assert.ok(a.valid && a.total_cost <= a.cold_cost + 1e-9);
      for (const b of f.points) if (b.kink_deg >= a.kink_deg && b.divergence_mm >= a.divergence_mm) assert.ok(b.total_cost <= a.total_cost + 1e-9, 'monotone');
    }
    assert.equal((await page.evaluate(() => window.paneling.frontier())).points.length, 6, 'frontier() returns it at once');
    assert.equal(await page.$$eval('#frontier-chart circle.pt', (c) => c.length), 6);
    assert.equal(await page.$$eval('#frontier-chart polyline.line', (c) => c.length), 2, 'one line per divergence');
    const px = await chartPixels(page, ['#2563eb', '#dc2626']);
    assert.ok(px.width >= 300, `chart ${px.width} px wide`);
    assert.ok(px.counts[0] > 200 && px.counts[1] > 200, `line pixels ${px.counts}`);

    // show(): every point on screen without a solver run, the shown point highlighted.
    const before = await runs();
    for (const p of f.points) {
      const s = await page.evaluate((p) => window.paneling.show(p), { kink_deg: p.kink_deg, divergence_mm: p.divergence_mm });
      assert.equal(s.total_cost, p.total_cost);
      const r = await page.evaluate(() => window.paneling.report().thresholds);
      assert.deepEqual([r.kink_deg, r.divergence_mm], [p.kink_deg, p.divergence_mm]);
      assert.deepEqual(await page.$$eval('#frontier-chart circle.pt.sel', (c) => c.map((x) => [Number(x.dataset.kink), Number(x.dataset.divergence)])), [[p.kink_deg, p.divergence_mm]]);
    }
    assert.equal(await runs(), before, 'show() runs no solver');
    const off = await page.evaluate(() => window.paneling.show({ kink_deg: 0.7, divergence_mm: 3 }).then(() => null, (e) => e.message));
    assert.match(off ?? '', /not a point of the frontier/);

    // The sliders snap to the grid and show that point at once; off the grid a warm solve,
    // never dearer than the frontier point at the next tighter grid values.
    const snapped = await slide(1.05);
    assert.equal(await page.$eval('#kink', (s) => Number(s.value)), 1);
    const at = (k, d) => f.points.find((p) => p.kink_deg === k && p.divergence_mm === d);
    assert.equal(snapped.total_cost, at(1, 6).total_cost);
    assert.equal(await runs(), before, 'a snapped slider runs no solver');
    const offGrid = await page.evaluate(() => window.paneling.solve({ kink_deg: 1.5, divergence_mm: 3 }));
    assert.ok(offGrid.valid && offGrid.total_cost <= at(1, 3).total_cost + 1e-9, `1.5°: ${offGrid.total_cost} above ${at(1, 3).total_cost}`);

    // Exports.
    const get = async (id) => {
      const [dl] = await Promise.all([page.waitForEvent('download'), page.click(`#${id}`)]);
      const file = `${ARTIFACTS}/${backend}-${dl.suggestedFilename()}`;
      await dl.saveAs(file);
      return fs.readFileSync(file, 'utf8');
    };
    const saved = JSON.parse(await get('frontier-json'));
    assert.equal(saved.project_hash, f.project_hash);
    assert.equal(saved.panelings.length, f.panelings.length);
    assert.equal((await get('frontier-csv')).trim().split('\n').length, 7);

    // A frontier of another model, or a malformed one, is refused with a message; its own loads.
    const refuse = (x) => page.evaluate((x) => window.paneling.loadFrontier(x).then(() => null, (e) => e.message), x);
    assert.match(await refuse({ ...saved, project_hash: '0123456789abcdef' }) ?? '', /another model/);
    assert.match(await refuse('{"format": "paneling-frontier", "version": 1') ?? '', /not a frontier file/);
    assert.match(await refuse({ ...saved, points: [{ ...saved.points[0], paneling: 99 }, ...saved.points.slice(1)] }) ?? '', /paneling 99/);
    assert.match(await page.$eval('#errors', (e) => e.textContent), /another model/);
    assert.equal((await page.evaluate((t) => window.paneling.loadFrontier(t), JSON.stringify(saved))).points.length, 6);

    // A cancelled frontier keeps its finished points, marked partial.
    const partial = await page.evaluate(() => new Promise((resolve, reject) => {
      const p = window.paneling.frontier({ kink_deg: [0.25, 0.35, 0.5, 0.7, 1, 1.4, 2, 2.8], divergence_mm: [2, 3, 4] });
      const tick = setInterval(() => {
        if (document.querySelector('#frontier-progress li[data-state="done"]')) { clearInterval(tick); window.paneling.cancel(); }
      }, 20);
      p.then(resolve, (e) => reject(e));
    }));
    assert.equal(partial.partial, true);
    assert.ok(partial.points.length >= 1 && partial.points.length < 24, `${partial.points.length} points kept`);
    assert.ok(await page.$$eval('#frontier-progress li[data-state="cancelled"]', (c) => c.length) > 0);
    assert.equal(await page.$$eval('#frontier-chart circle.pt', (c) => c.length), partial.points.length);

    // Autosaved with the model: a reload shows the (partial) frontier again.
    await page.goto(page.url().replace('&fresh', ''));
    await waitState(page, 'done,idle');
    const restored = await page.evaluate(() => window.paneling.frontier());
    assert.equal(restored?.points.length, partial.points.length);
    assert.deepEqual(log.errors, []);
    await context.close();
  });
});
