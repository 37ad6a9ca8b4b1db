// Presentation mode on a small built-in model (grid12, a dozen panels) and a three-point
// frontier: the mode renders the paneling full-window (pixels; screenshots in test-artifacts/),
// its panel shows the title and the cost; the quality slider and ←/→ show every frontier point
// with no solver run; the A/B split draws both points with their costs; Esc returns to the
// workbench; state() opened in a fresh browser context shows the same paneling, camera and mode.
// At 1280×720 the view reaches the window's bottom edge in presentation mode, and every control
// of the workbench's view toolbar lies inside the window.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { serve, launch, openPage, waitState, canvasStats, ARTIFACTS, BACKENDS } from './helpers.mjs';

const srv = await serve('/app/');
after(() => srv.close());

// Divergence 0.1 mm costs more than 3 mm on grid12: the frontier is not flat.
export const GRID = { kink_deg: [0.3, 3], divergence_mm: [0.1, 3] };

/// Opens grid12, computes the frontier and enters presentation mode; returns the page.
export async function presenting(browser, backend, query = '') {
  const o = await openPage(browser, srv, backend, `example=grid12&fresh${query}`);
  await waitState(o.page, 'done');
  await o.page.evaluate(async (grid) => { await window.paneling.frontier(grid); window.paneling.present(true); }, GRID);
  await o.page.waitForSelector('#present-panel:not([hidden])');
  return o;
}

const shownCost = (page) => page.evaluate(() => window.paneling.report().total_cost);
const cspMessages = (log) => log.console.filter((m) => /Content Security Policy|Refused to/i.test(m));

for (const backend of BACKENDS) {
  describe(`presentation mode on ${backend}`, () => {
    let browser;
    before(async () => { browser = await launch(backend); });
    after(async () => { await browser?.close(); });

    test('renders full-window; the slider and ←/→ show every frontier point without solving; A/B shows both; Esc leaves', async () => {
      const { page, context, log } = await presenting(browser, backend);
      await page.setViewportSize({ width: 1280, height: 720 });
      await page.waitForTimeout(200);
      const box = await page.$eval('#canvas', (c) => { const r = c.getBoundingClientRect(); return { w: r.width, h: r.height }; });
      assert.ok(box.w >= 900 && box.h >= 700, `the view fills the window beside the panel: ${JSON.stringify(box)}`);
      const edge = await page.$eval('#canvas', (c) => ({ bottom: c.getBoundingClientRect().bottom, inner: window.innerHeight }));
      assert.ok(Math.abs(edge.bottom - edge.inner) <= 1, `the canvas reaches the window's bottom: ${JSON.stringify(edge)}`);
      const stats = await canvasStats(page, path.join(ARTIFACTS, `present-view-${backend}.png`));
      assert.ok(stats.colours > 20 && stats.variance > 20, `the paneling is drawn: ${JSON.stringify(stats)}`);
      await page.screenshot({ path: path.join(ARTIFACTS, `present-${backend}.png`) });
      assert.match(await page.$eval('#present-panel .p-title', (e) => e.textContent), /grid12/);
      assert.ok(await page.$('#present-panel .p-chart svg'), 'the frontier chart is drawn');

      // The slider: finest left, cheapest right; every point shown from its stored paneling.
      const points = await page.evaluate(() => {
        const f = window.paneling.frontier();
        return f.points.filter((p) => p.valid).sort((a, b) => b.total_cost - a.total_cost || a.kink_deg - b.kink_deg);
      });
      assert.ok(points.length >= 2, `a frontier with points: ${points.length}`);
      const runs = await page.evaluate(() => window.paneling.metrics().solver_runs);
      // The report, then the panel (after the page's paneling:shown event) show point p.
      const shows = (p) => page.waitForFunction(({ k, d, c }) => {
        const r = window.paneling.report();
        return r?.total_cost === c && r.thresholds.kink_deg === k && r.thresholds.divergence_mm === d &&
          document.querySelector('#present-panel .p-point').textContent === `kink ≤ ${k}°, divergence ≤ ${d} mm`;
      }, { k: p.kink_deg, d: p.divergence_mm, c: p.total_cost });
      assert.ok(points[0].total_cost > points[points.length - 1].total_cost, 'the finest point costs more than the cheapest');
      await page.$eval('#present-slider', (s) => { s.value = '0'; s.dispatchEvent(new Event('input')); });
      await shows(points[0]);
      for (let i = 1; i < points.length; i++) {
        await page.keyboard.press('ArrowRight');
        await shows(points[i]);
        assert.equal(await page.$eval('#present-slider', (s) => Number(s.value)), i);
        // The panel's total follows its point label (it is written once the frame is shown).
        const want = String(Number(points[i].total_cost.toFixed(1))).replace(/\.0$/, '');
        await page.waitForFunction((w) => document.querySelector('#present-panel .p-total')?.textContent.replace(/[^\d.]/g, '') === w, want, { timeout: 10000 }).catch(() => {});
        const total = await page.$eval('#present-panel .p-total', (e) => e.textContent);
        assert.equal(total.replace(/[^\d.]/g, ''), want, total);
      }
      await page.keyboard.press('ArrowLeft');
      await shows(points[points.length - 2]);
      assert.equal(await page.evaluate(() => window.paneling.metrics().solver_runs), runs, 'no solver run while stepping');

      // A/B: the shown point on the left, another on the right, both costs written.
      await page.click('#present-panel button:text("A/B")');
      await page.waitForFunction(() => /B · .*\d/.test(document.getElementById('ab-label-b')?.textContent ?? ''));
      const [a, b] = await Promise.all(['#ab-label-a', '#ab-label-b'].map((s) => page.$eval(s, (e) => e.textContent)));
      assert.notEqual(a, b);
      for (const l of [a, b]) assert.match(l, /kink ≤ [\d.]+°, divergence ≤ [\d.]+ mm · [\d,.]+/);
      await page.waitForTimeout(300);
      const half = await page.$eval('#canvas-b', (c) => c.getBoundingClientRect().width);
      assert.ok(half > 300, 'B takes half the view');
      const bShot = await (await page.$('#canvas-b')).screenshot({ path: path.join(ARTIFACTS, `present-ab-b-${backend}.png`) });
      assert.ok(bShot.length > 2000, 'B is drawn');
      await page.screenshot({ path: path.join(ARTIFACTS, `present-ab-${backend}.png`) });
      // One camera: orbiting A moves B.
      const camB = await page.evaluate(() => window.paneling._presentCameraB?.());
      const c = await page.$eval('#canvas', (e) => { const r = e.getBoundingClientRect(); return { x: r.x + r.width / 2, y: r.y + r.height / 2 }; });
      await page.mouse.move(c.x, c.y);
      await page.mouse.down();
      await page.mouse.move(c.x + 80, c.y + 10, { steps: 4 });
      await page.mouse.up();
      await page.waitForTimeout(200);
      const [camA2, camB2] = await page.evaluate(() => [window.paneling._presentCameraA(), window.paneling._presentCameraB()]);
      assert.notDeepEqual(camB2, camB, 'B followed A\'s orbit');
      assert.deepEqual(camB2, camA2, 'one camera');
      assert.equal(await page.evaluate(() => window.paneling.metrics().solver_runs), runs, 'no solver run for A/B');

      // Saved views: shift+1 saves, 1 recalls; Esc returns to the workbench.
      await page.click('#present-panel button:text("A/B")');
      await page.keyboard.press('Shift+Digit1');
      const saved = await page.evaluate(() => window.paneling._presentCameraA());
      await page.mouse.move(c.x, c.y);
      await page.mouse.down();
      await page.mouse.move(c.x - 60, c.y, { steps: 3 });
      await page.mouse.up();
      await page.keyboard.press('Digit1');
      assert.deepEqual(await page.evaluate(() => window.paneling._presentCameraA()), saved);
      await page.keyboard.press('Escape');
      assert.equal(await page.evaluate(() => document.body.classList.contains('presenting')), false);
      assert.ok(await page.isVisible('#controls'), 'the workbench is back');
      assert.deepEqual(log.errors, []);
      assert.deepEqual(cspMessages(log), [], 'nothing refused by the page\'s CSP');
      assert.deepEqual(log.foreign, []);
      await context.close();
    });

    test('a phone: touch orbit and pinch zoom move the camera', async () => {
      const context = await browser.newContext({ viewport: { width: 390, height: 844 }, hasTouch: true, isMobile: true, deviceScaleFactor: 2 });
      const page = await context.newPage();
      await page.goto(`${srv.url}?example=grid12&fresh&present${backend === 'webgl2' ? '&backend=webgl2' : ''}`);
      await waitState(page, 'done');
      await page.waitForSelector('#present-panel:not([hidden])');
      const r = await page.$eval('#canvas', (e) => { const b = e.getBoundingClientRect(); return { x: b.x + b.width / 2, y: b.y + b.height / 2, w: b.width, h: b.height }; });
      assert.ok(r.w === 390 && r.h > 300, `the view on top: ${JSON.stringify(r)}`);
      await page.screenshot({ path: path.join(ARTIFACTS, `present-phone-${backend}.png`) });
      const cam0 = await page.evaluate(() => window.paneling._presentCameraA());
      // Touch pointer events as a finger sends them (CDP touch input).
      const cdp = await context.newCDPSession(page);
      const touch = (type, pts) => cdp.send('Input.dispatchTouchEvent', { type, touchPoints: pts.map(([x, y], id) => ({ x, y, id })) });
      await touch('touchStart', [[r.x, r.y]]);
      for (let i = 1; i <= 5; i++) await touch('touchMove', [[r.x + 12 * i, r.y]]);
      await touch('touchEnd', []);
      await page.waitForTimeout(100);
      const cam1 = await page.evaluate(() => window.paneling._presentCameraA());
      assert.notDeepEqual(cam1, cam0, 'one finger orbits');
      await touch('touchStart', [[r.x - 20, r.y], [r.x + 20, r.y]]);
      for (let i = 1; i <= 5; i++) await touch('touchMove', [[r.x - 20 - 10 * i, r.y], [r.x + 20 + 10 * i, r.y]]);
      await touch('touchEnd', []);
      await page.waitForTimeout(100);
      const cam2 = await page.evaluate(() => window.paneling._presentCameraA());
      assert.notDeepEqual(cam2, cam1, 'two fingers pinch-zoom');
      await context.close();
    });
  });
}

describe('the view toolbar at 1280×720', () => {
  let browser;
  const backend = BACKENDS[BACKENDS.length - 1];
  before(async () => { browser = await launch(backend); });
  after(async () => { await browser?.close(); });

  test('every control of the view toolbar lies inside the window and the view', async () => {
    const { page, context } = await openPage(browser, srv, backend, 'example=grid12&fresh');
    await page.setViewportSize({ width: 1280, height: 720 });
    await waitState(page, 'done');
    const r = await page.$$eval('#view-tools > *', (els) => ({
      w: window.innerWidth, h: window.innerHeight, view: (({ left, right, top, bottom }) => ({ left, right, top, bottom }))(document.getElementById('view').getBoundingClientRect()),
      boxes: els.map((e) => { const b = e.getBoundingClientRect(); return { what: e.textContent.trim() || e.id, left: b.left, right: b.right, top: b.top, bottom: b.bottom }; }),
    }));
    assert.ok(r.boxes.length >= 10, `the toolbar's controls: ${r.boxes.length}`);
    for (const b of r.boxes) {
      assert.ok(b.left >= 0 && b.top >= 0 && b.right <= r.w && b.bottom <= r.h, `"${b.what}" inside the ${r.w} × ${r.h} window: ${JSON.stringify(b)}`);
      // #view clips what overflows it.
      assert.ok(b.left >= r.view.left && b.right <= r.view.right && b.bottom <= r.view.bottom, `"${b.what}" inside the view ${JSON.stringify(r.view)}: ${JSON.stringify(b)}`);
    }
    await context.close();
  });
});

describe('links to a view', () => {
  let browser;
  const backend = BACKENDS[BACKENDS.length - 1];
  before(async () => { browser = await launch(backend); });
  after(async () => { await browser?.close(); });

  test('state() opened in a fresh context shows the same frontier point, cost, colours, camera and mode', async () => {
    const { page, context } = await presenting(browser, backend);
    const target = await page.evaluate(async () => {
      const f = window.paneling.frontier();
      const p = f.points.filter((q) => q.valid).sort((a, b) => a.total_cost - b.total_cost)[0];
      await window.paneling.show(p);
      return p;
    });
    const c = await page.$eval('#canvas', (e) => { const r = e.getBoundingClientRect(); return { x: r.x + r.width / 2, y: r.y + r.height / 2 }; });
    await page.mouse.move(c.x, c.y);
    await page.mouse.down();
    await page.mouse.move(c.x + 50, c.y + 30, { steps: 3 });
    await page.mouse.up();
    await page.$eval('#color-mode', (s) => { s.value = 'mold'; s.dispatchEvent(new Event('change')); });
    const url = await page.evaluate(() => window.paneling.state());
    const cam = await page.evaluate(() => window.paneling._presentCameraA());
    assert.match(url, /example=grid12/);
    assert.match(url, /pk=/);
    assert.match(url, /present/);
    await context.close();

    const fresh = await browser.newContext({ viewport: { width: 1280, height: 720 } });
    const p2 = await fresh.newPage();
    await p2.goto(url);
    await p2.waitForFunction((t) => window.paneling?.report?.()?.total_cost === t, target.total_cost, { timeout: 120000 });
    await p2.waitForSelector('#present-panel:not([hidden])');
    // The link's camera is set once its point is shown (the page's boot then resolves).
    await p2.evaluate(() => window.paneling.ready);
    const r = await p2.evaluate(() => ({ mode: document.getElementById('color-mode').value, cam: window.paneling._presentCameraA(), thr: window.paneling.report().thresholds }));
    assert.equal(r.mode, 'mold');
    assert.equal(r.thr.kink_deg, target.kink_deg);
    for (let i = 0; i < 6; i++) assert.ok(Math.abs(r.cam[i] - cam[i]) <= 1e-5 * Math.max(1, Math.abs(cam[i])), `camera ${i}: ${r.cam[i]} vs ${cam[i]}`);
    await fresh.close();
  });
});
