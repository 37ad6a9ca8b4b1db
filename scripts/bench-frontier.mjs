// The page's frontier benchmark: the frontier of an example (default `library`) on SPEC section 8's
// grid (kink 0.5, 1, 2, 4 × divergence 3, 10: 8 points) computed in the page's workers, with
// one worker (`?workers=1`) and with one per core, in rounds that alternate the two so both see
// the same machine load; prints every run and the medians side by side as `# ` lines.
//
//   node scripts/bench-frontier.mjs [--runs 3] [--example library] [--backend webgl2] [--json out.json]
//
// After `bash scripts/build.sh` (serves dist/, or $PANELING_DIST). A run's time is the page's
// own (`metrics().frontiers`: from the click to the merged frontier: the points' cold solves in
// the workers, each worker's load of the model, the merge); the model is loaded once per page.
import fs from 'node:fs';
import { serve, launch, openPage, waitState } from '../tests/browser/helpers.mjs';

const args = process.argv.slice(2);
const arg = (name, def) => { const i = args.indexOf(`--${name}`); return i >= 0 ? args[i + 1] : def; };
const runs = Number(arg('runs', 3));
const example = arg('example', 'library');
const backend = arg('backend', 'webgl2');
const json = arg('json', null);
const GRID = { kink_deg: [0.5, 1, 2, 4], divergence_mm: [3, 10] };
const median = (v) => { const s = [...v].sort((a, b) => a - b); return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2; };

const srv = await serve('/app/');
const browser = await launch(backend);
const results = { one: [], all: [] };
let cores = null;
try {
  for (let r = 0; r < runs; r++) {
    for (const which of ['one', 'all']) {
      const { page, context, log } = await openPage(browser, srv, backend, `example=none&fresh${which === 'one' ? '&workers=1' : ''}`);
      await waitState(page, 'idle,done');
      await page.evaluate((e) => window.paneling.loadExample(e), example);
      cores ??= await page.evaluate(() => navigator.hardwareConcurrency);
      const f = await page.evaluate((g) => window.paneling.frontier(g), GRID);
      const m = await page.evaluate(() => window.paneling.metrics().frontiers.at(-1));
      if (f.partial || f.points.length !== 8 || !f.points.every((p) => p.valid)) throw new Error(`${which}: frontier not whole and valid`);
      if (log.errors.length) throw new Error(`page errors: ${log.errors.join('; ')}`);
      results[which].push(m.seconds);
      console.log(`round ${r + 1}/${runs}: ${m.workers} worker(s): ${m.seconds.toFixed(1)} s (costs ${f.points.map((p) => p.total_cost.toFixed(1)).join(', ')})`);
      await context.close();
    }
  }
} finally {
  await browser.close();
  await srv.close();
}
const [a, b] = [median(results.one), median(results.all)];
console.log(`# ${example} frontier (8 points) in the page, ${backend}, ${runs} round(s), hardwareConcurrency ${cores}: ` +
  `1 worker median ${a.toFixed(1)} s, one per core median ${b.toFixed(1)} s, speed-up ${(a / b).toFixed(2)}x`);
if (json) fs.writeFileSync(json, JSON.stringify({ example, backend, cores, runs: results }, null, 1));
