// One solve over the page's workers (www/shards.js, src/web/shards.rs): facade solved with
// ?workers=1 and ?workers=2 gives the same report, cold and then cold again at another
// divergence; a helper stopped while it runs its shard (as a crash would) is respawned, runs
// the shard again, and the solve ends with the same report. WebGL2 only: the solver does not
// depend on the backend.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { serve, launch, openPage, waitState } from './helpers.mjs';

const srv = await serve('/app/');
after(() => srv.close());

const canonical = (report) => JSON.stringify(report, (k, v) => (k === 'seconds' ? undefined : v));

describe('one solve over the page\'s workers', () => {
  let browser;
  before(async () => { browser = await launch('webgl2'); });
  after(async () => { await browser?.close(); });

  /// Facade on `workers` workers: the opening solve's report, then a solve at divergence 4 mm
  /// (`kill`: helper 0 stopped while it runs a shard of it) and the page's metrics.
  async function run(workers, kill = false) {
    const { page, context, log } = await openPage(browser, srv, 'webgl2', `example=facade&fresh&workers=${workers}`);
    await waitState(page, 'done');
    const first = await page.evaluate(() => window.paneling.report());
    const second = await page.evaluate(async (kill) => {
      const p = window.paneling.solve({ divergence_mm: 4 });
      let killed = false;
      if (kill) {
        await new Promise((resolve, reject) => {
          const t = setInterval(() => {
            if (window.paneling.metrics().shards.running > 0) { clearInterval(t); killed = true; window.paneling._killHelper(0); resolve(); }
          }, 2);
          p.then(() => { clearInterval(t); resolve(); }, reject);
        });
      }
      await p;
      return { report: window.paneling.report(), metrics: window.paneling.metrics(), killed };
    }, kill);
    await context.close();
    assert.deepEqual(log.errors, []);
    return { first, ...second };
  }

  test('1 and 2 workers give the same reports; a helper stopped mid-solve changes nothing', async () => {
    const one = await run(1);
    assert.equal(one.metrics.workers, 1);
    assert.equal(one.metrics.shards.jobs, 0, 'one worker sends no shards');
    const two = await run(2);
    assert.equal(two.metrics.workers, 2);
    assert.ok(two.metrics.shards.jobs >= 6, `the solves were split (${JSON.stringify(two.metrics.shards)})`);
    assert.equal(canonical(two.first), canonical(one.first), 'opening solve: 2 workers = 1');
    assert.equal(canonical(two.report), canonical(one.report), 'divergence 4 mm: 2 workers = 1');
    assert.equal(one.report.thresholds.divergence_mm, 4);
    // Each solve names its map stages' seconds per stage of the report, summing to the whole.
    for (const split of [...one.metrics.split, ...two.metrics.split]) {
      const stages = Object.entries(split.stages);
      assert.ok(['fit', 'register', 'refit'].every((k) => split.stages[k] > 0), `map stages per stage: ${JSON.stringify(split)}`);
      assert.ok(stages.every(([k]) => k in one.report.seconds), `stage names are the report's: ${JSON.stringify(split)}`);
      assert.ok(Math.abs(stages.reduce((t, [, v]) => t + v, 0) - split.map_s) < 1e-9, `they sum to map_s: ${JSON.stringify(split)}`);
    }
    const killed = await run(2, true);
    assert.ok(killed.killed, 'a helper was stopped while it ran a shard');
    assert.ok(killed.metrics.shards.retries >= 1, `its shard ran again (${JSON.stringify(killed.metrics.shards)})`);
    assert.equal(canonical(killed.report), canonical(one.report), 'the solve with a stopped helper = 1 worker');
    assert.equal(killed.report.valid, true);
  });
});
