// The built-in examples on both backends: each loads and solves in the worker with the main
// thread free (long-task observer), the stats are shown, the canvas is not blank, the backend
// is reported, a cancel in the middle of a real solve keeps the last result, and no request
// leaves the origin.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { serve, launch, openPage, waitState, canvasStats, ARTIFACTS, BACKENDS } from './helpers.mjs';

const EXAMPLES = (process.env.PANELING_EXAMPLES ?? 'facade,tower,library').split(',');
const srv = await serve('/app/');
after(() => srv.close());

/// Solves with a long-task observer on. Returns the longest main-thread task while the worker
/// solved (tasks over before its reply arrived: `lastSolvedAt`, set in the task that received
/// it), the longest one showing the result (that task and the later ones until the tables and
/// plots are drawn: parse, upload, frame, tables) and the longest one after (the browser
/// drawing the first frame), with every long task for the log when one is too long.
function observedSolve(page, options) {
  return page.evaluate(async (o) => {
    // Let the frames of the load (the surface alone) be drawn first: they are not the solve.
    await new Promise((res) => requestAnimationFrame(() => setTimeout(res, 500)));
    const long = [];
    const obs = new PerformanceObserver((l) => long.push(...l.getEntries().map((e) => ({ start: e.startTime, ms: e.duration }))));
    obs.observe({ type: 'longtask' });
    const t0 = performance.now();
    const summary = await window.paneling.solve(o);
    const m = window.paneling.metrics();
    const solved = m.lastSolvedAt, shown = m.lastShownAt;
    await new Promise((res) => requestAnimationFrame(() => setTimeout(res, 200)));
    obs.disconnect();
    const max = (l) => Math.max(0, ...l.map((e) => e.ms));
    return {
      summary, ms: shown - t0,
      during: max(long.filter((e) => e.start >= t0 && e.start + e.ms < solved)),
      showing: max(long.filter((e) => e.start + e.ms >= solved && e.start < shown)),
      frame: max(long.filter((e) => e.start >= shown)),
      long: long.map((e) => ({ start: Math.round(e.start - t0), ms: Math.round(e.ms) })), solvedAt: Math.round(solved - t0),
    };
  }, options);
}

for (const backend of BACKENDS) {
  describe(`examples on ${backend}`, () => {
    let browser;
    before(async () => { browser = await launch(backend); });
    after(async () => { await browser?.close(); });

    test('each example loads and solves in the worker without blocking the page; cancel keeps the result', async () => {
      const { page, log, context } = await openPage(browser, srv, backend, 'example=none');
      await waitState(page, 'idle');
      const failed = [];
      page.on('response', (r) => { if (r.status() >= 400) failed.push(`${r.status()} ${r.url()}`); });
      for (const name of EXAMPLES) {
        const input = await page.evaluate((n) => window.paneling.loadExample(n), name);
        assert.equal(input.name, name);
        assert.ok(input.surface_triangles > 0 && input.layout_faces > 0, `input summary of ${name}`);
        const r = await observedSolve(page, {});
        console.log(`# ${backend} ${name}: solved in ${(r.ms / 1000).toFixed(1)} s, cost ${r.summary.total_cost.toFixed(1)}, valid ${r.summary.valid}; ` +
          `longest main-thread task during the solve ${r.during.toFixed(0)} ms, showing the result ${r.showing.toFixed(0)} ms; first frame after it (browser paint/commit) ${r.frame.toFixed(0)} ms`);
        const tasks = `long tasks (ms after the solve began): ${JSON.stringify(r.long)}, reply at ${r.solvedAt}`;
        assert.ok(r.during <= 100, `a ${r.during} ms long task during the ${name} solve; ${tasks}`);
        // Showing splits its work into tasks (view, stats, each plot); at these sizes each stays
        // short even on a slow software renderer (the 10 000-panel stress test bounds the rest).
        assert.ok(r.showing <= 250, `a ${r.showing} ms long task showing the ${name} result; ${tasks}`);
        for (const k of ['summary', 'total_cost', 'all_custom_cost', 'savings', 'valid']) assert.ok(k in r.summary, `summary has ${k}`);
        assert.equal(await page.$eval('#status', (e) => e.dataset.state), 'done');
        const rep = await page.evaluate(() => window.paneling.report());
        const workerMs = (await page.evaluate(() => window.paneling.metrics().solves)).at(-1);
        const after = (await page.evaluate(() => window.paneling.metrics().after)).at(-1);
        const afterText = (a) => (a ? `; after the solver: render geometry ${a.geometry.toFixed(3)} s (seam samples ${a.geometry_seams?.toFixed(3)}, panel meshes ${a.geometry_panels?.toFixed(3)}, surface ${a.geometry_surface?.toFixed(3)}; ${a.geometry_reused_panels} panels' deviations re-used), report JSON ${a.serialise.toFixed(3)} s, typed arrays ${a.typed_arrays.toFixed(3)} s` : '');
        console.log(`# ${backend} ${name}: the worker's solve ${(workerMs / 1000).toFixed(2)} s, of which the solver's stages ${rep.seconds.total.toFixed(2)} s ` +
          `(${Object.entries(rep.seconds).filter(([k]) => k !== 'total').map(([k, v]) => `${k} ${v.toFixed(2)}`).join(', ')})${afterText(after)}`);
        assert.ok(after && after.geometry >= 0 && after.serialise >= 0, 'the worker reports its time after the solver');
        assert.equal(rep.format, 'paneling-report');
        assert.equal(rep.panels.length, input.layout_faces);
        assert.equal(rep.total_cost, r.summary.total_cost);
        const stats = await page.$eval('#stats', (t) => t.textContent);
        assert.match(stats, /total cost/);
        assert.ok(stats.includes(rep.total_cost.toFixed(2)), 'the stats show the total cost');
        const px = await canvasStats(page, `${ARTIFACTS}/${backend}-${name}.png`);
        assert.ok(px.colours > 20 && px.variance > 20, `canvas not blank for ${name}: ${JSON.stringify(px)}`);
        await page.screenshot({ path: `${ARTIFACTS}/${backend}-${name}-page.png` });

        if (name === EXAMPLES[0]) {
          // A kink slider change re-solves warm (the worker keeps the fits and registrations):
          // its target is ≤ 1 s on facade.
          const w = await observedSolve(page, { kink_deg: 1.5 });
          const warmMs = (await page.evaluate(() => window.paneling.metrics().solves)).at(-1);
          const warmSec = await page.evaluate(() => window.paneling.report().seconds);
          const warmAfter = (await page.evaluate(() => window.paneling.metrics().after)).at(-1);
          const stages = Object.entries(warmSec).filter(([k]) => k !== 'total').map(([k, v]) => `${k} ${v.toFixed(2)}`).join(', ');
          console.log(`# ${backend} ${name}: warm re-solve at kink 1.5° in ${(warmMs / 1000).toFixed(2)} s in the worker (the solver's stages ${warmSec.total.toFixed(2)} s: ${stages}), ` +
            `${(w.ms / 1000).toFixed(2)} s to the result on screen, cost ${w.summary.total_cost.toFixed(1)}, valid ${w.summary.valid}${afterText(warmAfter)}`);
          assert.ok(w.during <= 100, `a ${w.during} ms long task during the warm re-solve`);
          assert.ok(w.summary.valid, 'the warm re-solve is valid');
          // Cancel a real solve once it has reported progress: the previous result stays.
          const c = await page.evaluate(async () => {
            const before = window.paneling.report().total_cost;
            let progressed;
            const seen = new Promise((res) => { progressed = res; });
            const obs = new MutationObserver(() => { if (Number(document.getElementById('status-progress').value) > 0) progressed(); });
            obs.observe(document.getElementById('status'), { subtree: true, attributes: true, childList: true, characterData: true });
            const p = window.paneling.solve({ kink_deg: 2.7 }).then(() => 'resolved', (e) => `rejected: ${e.message}`);
            await Promise.race([seen, new Promise((res) => setTimeout(res, 5000))]);
            obs.disconnect();
            const during = document.getElementById('status').dataset.state;
            window.paneling.cancel();
            return { outcome: await p, during, after: document.getElementById('status').dataset.state, before, kept: window.paneling.report().total_cost };
          });
          assert.equal(c.during, 'solving');
          assert.match(c.outcome, /^rejected: cancelled/);
          assert.equal(c.after, 'done');
          assert.equal(c.kept, c.before, 'the last result stays');
          const px2 = await canvasStats(page);
          assert.ok(px2.variance > 20, 'the last result is still drawn');
        }
      }
      const rr = await page.evaluate(() => window.paneling.renderer());
      assert.equal(rr.backend, backend);
      assert.ok(rr.frames > 0);
      assert.equal(await page.$eval('#backend', (e) => e.dataset.backend), backend);
      assert.deepEqual(log.foreign, [], 'no request leaves the origin');
      assert.deepEqual(failed, [], 'no failed requests');
      assert.deepEqual(log.errors, [], 'no page errors');
      await context.close();
    });
  });
}
