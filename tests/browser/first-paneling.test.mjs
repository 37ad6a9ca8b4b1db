// Time to the first paneling on screen for the facade example: from navigation start
// to the first frame drawn with a solution (the page's own boot: wasm start-up, renderer, worker,
// load, solve, render), median of PANELING_FIRST_RUNS (5) fresh page loads, per backend. The
// measurement is scripts/first-paneling.mjs (also runnable alone); every time is printed, and
// no load draws more frames than the surface alone and the result; nor does a page with no model
// draw its empty canvas.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import { serve, launch, openPage, waitState, smallInput, ARTIFACTS, BACKENDS } from './helpers.mjs';
import { measureFirstPaneling, describeResult } from '../../scripts/first-paneling.mjs';

const RUNS = Number(process.env.PANELING_FIRST_RUNS ?? 5);
const srv = await serve('/app/');
after(() => srv.close());

for (const backend of BACKENDS) {
  describe(`first paneling on ${backend}`, () => {
    let browser;
    before(async () => { browser = await launch(backend); });
    after(async () => { await browser?.close(); });

    test(`time to first paneling on screen (facade, median of ${RUNS})`, async () => {
      const r = await measureFirstPaneling({ browser, srv, backend, runs: RUNS });
      console.log(describeResult(r));
      fs.writeFileSync(`${ARTIFACTS}/first-paneling-${backend}.json`, JSON.stringify(r, null, 1));
      assert.equal(r.times.length, RUNS);
      assert.ok(r.median > 0);
      // The surface alone while the worker solves, then the result: every frame is a pass over
      // the whole canvas (on a software renderer a few hundred ms of CPU beside the solve).
      r.frames.forEach((f, i) => assert.ok(f >= 1 && f <= 2,
        `frames drawn by the first paneling: ${r.frames.join(', ')}; boot marks of load ${i + 1} (ms): ${JSON.stringify(r.boots[i])}`));
    });

    // The opening's count holds whichever comes first, the renderer or the model: an empty
    // canvas is not drawn (it would be the same picture), the model's surface and each result
    // are one frame each.
    test('a page with no model draws no frame; loading one draws its surface, a solve its result', async () => {
      const { page, context, log } = await openPage(browser, srv, backend, 'example=none&fresh');
      try {
        await waitState(page, 'idle,done');
        await page.waitForFunction(() => window.paneling.renderer().backend != null);
        const settle = () => page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(() => setTimeout(r, 300)))));
        const frames = () => page.evaluate(() => window.paneling.renderer().frames);
        await settle();
        assert.equal(await frames(), 0, 'frames with no model');
        await page.evaluate(async ({ surface, layout }) => {
          await window.paneling.loadFiles([new File([surface], 'patch.obj'), new File([layout], 'patch-layout.obj')]);
        }, smallInput());
        await settle();
        assert.equal(await frames(), 1, 'frames once the model is loaded');
        await page.evaluate(() => window.paneling.solve({}));
        await settle();
        assert.equal(await frames(), 2, 'frames once it is solved');
        assert.deepEqual(log.errors, []);
      } finally {
        await context.close();
      }
    });
  });
}
