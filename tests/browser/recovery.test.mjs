// No lost work, beyond app.test.mjs (cancel mid-solve; a panic is shown; a
// reload restores the session saved 600 ms earlier): a worker crash — a Rust panic, or a trap
// without one as running out of memory gives — keeps the loaded model and the last result and
// the next solve works; the session is stored by the time solve() resolves (a reload right
// after it loses nothing); a cancelled export downloads nothing, and the next one is complete.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { serve, launch, openSmall, waitState, canvasStats, BACKENDS } from './helpers.mjs';

const srv = await serve('/app/');
after(() => srv.close());

for (const backend of BACKENDS) {
  describe(`no lost work on ${backend}`, () => {
    let browser;
    before(async () => { browser = await launch(backend); });
    after(async () => { await browser?.close(); });

    for (const kind of ['panic', 'abort']) {
      test(`a worker ${kind} keeps the loaded model and the last result; the respawned worker solves it`, async () => {
        const { page, context } = await openSmall(browser, srv, backend);
        const before = await page.evaluate(() => ({ r: window.paneling.report(), info: document.getElementById('input-info').textContent }));
        const msg = await page.evaluate((k) => window.paneling._debugPanic(k).then(() => null, (e) => e.message), kind);
        assert.match(msg, /the solver crashed/);
        if (kind === 'abort') assert.match(msg, /unreachable|out of memory/);
        assert.match(await page.$eval('#errors', (e) => e.textContent), /crashed/);
        // The result and the input stay: the report, the stats, the picture.
        const kept = await page.evaluate(() => ({ r: window.paneling.report(), info: document.getElementById('input-info').textContent }));
        assert.deepEqual(kept.r, before.r);
        assert.equal(kept.info, before.info);
        assert.match(await page.$eval('#stats', (e) => e.textContent), new RegExp(`total cost${before.r.total_cost.toFixed(2)}`));
        const px = await canvasStats(page);
        assert.ok(px.variance > 20, 'the last result is still drawn');
        // The fresh worker gets the same model again (12 panels) and solves, twice.
        for (const k of [2, 1]) {
          const s = await page.evaluate((kink) => window.paneling.solve({ kink_deg: kink }), k);
          assert.ok(s.total_cost > 0);
          const r = await page.evaluate(() => window.paneling.report());
          assert.equal(r.panels.length, before.r.panels.length);
          assert.equal(r.thresholds.kink_deg, k);
        }
        await context.close();
      });
    }

    test('the session is stored when solve() resolves: a reload right after restores that result', async () => {
      const { page, context } = await openSmall(browser, srv, backend);
      const cost = await page.evaluate(async () => (await window.paneling.solve({ kink_deg: 3.5, costs: 'metal' })).total_cost);
      await page.reload(); // no wait: the debounced save used to be lost here
      await waitState(page, 'done');
      assert.match(await page.$eval('#status-text', (e) => e.textContent), /restored/);
      const r = await page.evaluate(() => window.paneling.report());
      assert.equal(r.thresholds.kink_deg, 3.5);
      assert.equal(r.cost_table.name, 'metal');
      assert.equal(r.total_cost, cost);
      await context.close();
    });

    test('a cancelled export downloads nothing and keeps the result; the next export is complete', async () => {
      const { page, context } = await openSmall(browser, srv, backend);
      // A cancelled solve respawns the main worker, which then holds no solution: the export of
      // the result shown solves it again, which gives Cancel time to stop it.
      await page.evaluate(() => window.paneling.solve({ kink_deg: 4 }));
      await page.evaluate(() => { window.paneling.solve({ kink_deg: 3 }).catch(() => {}); window.paneling.cancel(); });
      const shown = await page.evaluate(() => window.paneling.report());
      assert.equal(shown.thresholds.kink_deg, 4);
      const downloads = [];
      page.on('download', (d) => downloads.push(d.suggestedFilename()));
      const r = await page.evaluate(async () => {
        const p = window.paneling.export('panels-obj').then(() => 'resolved', (e) => `rejected: ${e.message}`);
        const during = document.getElementById('status').dataset.state;
        document.getElementById('cancel').click();
        return { outcome: await p, during, status: document.getElementById('status-text').textContent };
      });
      assert.equal(r.during, 'solving', 'the export runs with Cancel shown');
      assert.match(r.outcome, /^rejected: cancelled/);
      assert.match(r.status, /cancelled, nothing written/);
      await page.waitForTimeout(3000); // longer than the export takes
      assert.deepEqual(downloads, []);
      assert.deepEqual(await page.evaluate(() => window.paneling.report()), shown);
      // Exported again, it is whole: one object per panel, every face index in range.
      const [dl] = await Promise.all([page.waitForEvent('download'), page.click('[data-export="panels-obj"]')]);
      const text = await new Promise((resolve, reject) => {
        dl.createReadStream().then((s) => { let t = ''; s.on('data', (c) => { t += c; }); s.on('end', () => resolve(t)); s.on('error', reject); }, reject);
      });
      const lines = text.split('\n');
      assert.equal(lines.filter((l) => l.startsWith('o panel_')).length, shown.panels.length);
      const nv = lines.filter((l) => l.startsWith('v ')).length;
      for (const l of lines.filter((x) => x.startsWith('f '))) for (const i of l.split(' ').slice(1)) assert.ok(i >= 1 && i <= nv, l);
      await context.close();
    });
  });
}
