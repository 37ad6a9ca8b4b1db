// Time to the first paneling on screen for the facade example: from navigation start to the
// first frame drawn with a solution (the page's own boot: wasm start-up, renderer, worker,
// load, solve, render), median of PANELING_FIRST_RUNS (5) fresh page loads, per backend.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import { serve, launch, openPage, waitState, ARTIFACTS, BACKENDS } from './helpers.mjs';

const RUNS = Number(process.env.PANELING_FIRST_RUNS ?? 5);
const srv = await serve('/app/');
after(() => srv.close());
const median = (v) => { const s = [...v].sort((a, b) => a - b); return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2; };

for (const backend of BACKENDS) {
  describe(`first paneling on ${backend}`, () => {
    let browser;
    before(async () => { browser = await launch(backend); });
    after(async () => { await browser?.close(); });

    test(`time to first paneling on screen (facade, median of ${RUNS})`, async () => {
      const times = [], solves = [];
      for (let i = 0; i < RUNS; i++) {
        const { page, context } = await openPage(browser, srv, backend);
        await waitState(page, 'done');
        await page.waitForFunction(() => window.paneling.metrics().firstPaneling != null);
        const m = await page.evaluate(() => window.paneling.metrics());
        times.push(m.firstPaneling);
        solves.push(m.solves[0]);
        await context.close();
      }
      const med = median(times);
      console.log(`# ${backend}: time to first paneling (facade): median ${(med / 1000).toFixed(2)} s over ${RUNS} loads ` +
        `[${times.map((t) => (t / 1000).toFixed(2)).join(', ')}]; of which solving in the worker: median ${(median(solves) / 1000).toFixed(2)} s`);
      fs.writeFileSync(`${ARTIFACTS}/first-paneling-${backend}.json`, JSON.stringify({ backend, times, solves, median: med }, null, 1));
      assert.ok(med > 0);
    });
  });
}
