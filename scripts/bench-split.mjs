// One solve over the page's workers, measured in headless Chromium: for each example and worker
// count (?workers=N), fresh page loads in rounds that alternate the counts (so that the
// machine's load drifts over all of them alike). Per load: the first paneling on screen
// (`metrics().firstPaneling`, ms since navigation start), the opening solve in the worker and
// its report's stage seconds, then, once the page has settled (the opening's frame drawn and
// half a second passed, as when a user moves the slider), a warm re-solve after a kink change
// (kink × 1.5) timed from `solve()` to its result on screen (the page's `paneling:shown`, after
// the frame and tables).
// Then, in another fresh page that has started with no model (`?example=none`), the example
// loaded and solved once the page is up: the solve in the worker and on screen, without the
// page's own start beside it (its renderer, shader compiles and first frames share the cores
// with an opening solve). Prints every run and the medians as `# ` lines, and the ratio of each
// worker count's median solve to the first count's; and per solve the seconds of its map stages
// (split over the workers) against the rest, which stays in the solving worker (the solve's
// sequential share: judging, the discrete and continuous steps, the guarantee, the evaluations
// and the render geometry), in all and per stage.
//
//   node scripts/bench-split.mjs [--examples facade,library] [--workers 1,2] [--runs 5] [--backend webgl2|webgpu] [--json out.json]
//
// After `bash scripts/build.sh` (serves dist/, or $PANELING_DIST).
import fs from 'node:fs';
import { serve, launch, openPage, waitState } from '../tests/browser/helpers.mjs';
import { median } from './first-paneling.mjs';

const STAGES = ['load', 'fit', 'register', 'judge', 'discrete', 'refit', 'continuous', 'guarantee', 'verify'];

function parse(argv) {
  const o = { examples: ['facade', 'library'], workers: [1, 2], runs: 5, backend: 'webgl2', json: null };
  const usage = 'usage: node scripts/bench-split.mjs [--examples facade,library] [--workers 1,2] [--runs 5] [--backend webgl2|webgpu] [--json out.json]';
  for (let i = 0; i < argv.length; i++) {
    const v = () => { if (i + 1 >= argv.length) throw new Error(`${argv[i]} needs a value\n${usage}`); return argv[++i]; };
    switch (argv[i]) {
      case '--examples': o.examples = v().split(','); break;
      case '--workers': o.workers = v().split(',').map(Number); break;
      case '--runs': o.runs = Number(v()); break;
      case '--backend': o.backend = v(); break;
      case '--json': o.json = v(); break;
      default: throw new Error(`unknown argument ${argv[i]}\n${usage}`);
    }
  }
  if (!(Number.isInteger(o.runs) && o.runs >= 1)) throw new Error('--runs must be a whole number ≥ 1');
  if (o.workers.some((w) => !(Number.isInteger(w) && w >= 1))) throw new Error('--workers must be whole numbers ≥ 1');
  if (!['webgl2', 'webgpu'].includes(o.backend)) throw new Error('--backend must be webgl2 or webgpu');
  return o;
}

/// `solve(options)` in `page`, timed to its result on screen: the page's 'paneling:shown', sent
/// once the result's frame and its tables are drawn (the autosave that follows is not waited
/// for). Returns {ms, worker (the solve in the worker), map and mapStages (its map stages'
/// seconds over every worker, in all and per stage), seconds (its stages), cost}.
function timedSolve(page, options) {
  return page.evaluate(async (o) => {
    const t0 = performance.now();
    let shown = null;
    document.addEventListener('paneling:shown', () => { shown ??= performance.now() - t0; }, { once: true });
    await window.paneling.solve(o);
    const rep = window.paneling.report();
    const m = window.paneling.metrics();
    return { ms: shown ?? performance.now() - t0, worker: m.solves.at(-1), map: m.split.at(-1)?.map_s * 1000, mapStages: m.split.at(-1)?.stages ?? {}, seconds: rep.seconds, cost: rep.total_cost };
  }, options);
}

/// Until the page has drawn its last frame and half a second has passed (its autosave and the
/// software rasteriser done).
const settle = (page) => page.evaluate(() => new Promise((res) => requestAnimationFrame(() => setTimeout(res, 500))));

/// One fresh load of `example` on `workers` workers.
async function once(browser, srv, backend, example, workers) {
  const { page, context, log } = await openPage(browser, srv, backend, `example=${example}&fresh&workers=${workers}`);
  try {
    await waitState(page, 'done,error');
    await page.waitForFunction(() => window.paneling.metrics().firstPaneling != null, null, { timeout: 120000 });
    const first = await page.evaluate(() => {
      const m = window.paneling.metrics();
      return { firstPaneling: m.firstPaneling, solve: m.solves[0], map: m.split[0]?.map_s * 1000, mapStages: m.split[0]?.stages ?? {}, workers: m.workers, shards: m.shards, seconds: window.paneling.report().seconds, cost: window.paneling.report().total_cost, kink: window.paneling.report().thresholds.kink_deg };
    });
    if (first.workers !== workers) throw new Error(`asked for ${workers} workers, the page runs ${first.workers}`);
    // The warm re-solve once the opening has settled, as when a user moves the kink slider: its
    // frame rasterised and the autosave written (the software rasteriser would otherwise still
    // be drawing the opening's result on one of the two cores).
    await settle(page);
    const warm = await timedSolve(page, { kink_deg: first.kink * 1.5 });
    if (log.errors.length) throw new Error(`page errors: ${log.errors.join('; ')}`);
    return { ...first, warm, up: await onceUp(browser, srv, backend, example, workers) };
  } finally {
    await context.close();
  }
}

/// `example` loaded into a fresh page that has started with no model, and solved: the solve in
/// the worker and until its result is on screen (`paneling:shown`).
async function onceUp(browser, srv, backend, example, workers) {
  const { page, context, log } = await openPage(browser, srv, backend, `example=none&fresh&workers=${workers}`);
  try {
    await waitState(page, 'idle');
    await page.evaluate((n) => window.paneling.loadExample(n), example);
    // The load's frame (the surface alone) first: it is not the solve.
    await settle(page);
    const r = await timedSolve(page, {});
    if (log.errors.length) throw new Error(`page errors: ${log.errors.join('; ')}`);
    return r;
  } finally {
    await context.close();
  }
}

const s = (ms) => (ms / 1000).toFixed(2);

async function main() {
  const o = parse(process.argv.slice(2));
  const srv = await serve('/app/');
  const browser = await launch(o.backend);
  console.log(`# backend: ${o.backend}`);
  const results = {};
  try {
    for (const example of o.examples) {
      results[example] = Object.fromEntries(o.workers.map((w) => [w, []]));
      for (let r = 0; r < o.runs; r++) {
        for (const w of o.workers) {
          const x = await once(browser, srv, o.backend, example, w);
          results[example][w].push(x);
          console.log(`# ${example}, ${w} worker(s), run ${r + 1}: first paneling ${s(x.firstPaneling)} s, solve ${s(x.solve)} s (map stages ${s(x.map)} s; cost ${x.cost.toFixed(1)}), warm re-solve ${s(x.warm.ms)} s on screen (${s(x.warm.worker)} s in the worker); once the page is up: solve ${s(x.up.worker)} s (map stages ${s(x.up.map)} s), on screen ${s(x.up.ms)} s (cost ${x.up.cost.toFixed(1)})${w > 1 ? `; opening solve's chunks: ${x.shards.jobs} sent, ${x.shards.retries} taken back, ${x.shards.here} run by the solving worker` : ''}`);
        }
      }
      const base = median(results[example][o.workers[0]].map((x) => x.solve));
      const baseUp = median(results[example][o.workers[0]].map((x) => x.up.worker));
      for (const w of o.workers) {
        const xs = results[example][w];
        // Per stage its seconds and, in brackets, those of its map stages (over every worker).
        const stageLine = (solve) => STAGES.map((k) => {
          const map = median(xs.map((x) => solve(x).mapStages?.[k] ?? 0));
          return `${k} ${median(xs.map((x) => solve(x).seconds[k] ?? 0)).toFixed(2)}${map > 0 ? ` (${map.toFixed(2)})` : ''}`;
        }).join(', ');
        const stages = stageLine((x) => x);
        const warmStages = stageLine((x) => x.warm);
        const upStages = stageLine((x) => x.up);
        const solve = median(xs.map((x) => x.solve));
        console.log(`# ${example}, ${w} worker(s), medians of ${xs.length}: first paneling ${s(median(xs.map((x) => x.firstPaneling)))} s; solve ${s(solve)} s (${(solve / base).toFixed(2)}× ${o.workers[0]} worker(s)); warm re-solve ${s(median(xs.map((x) => x.warm.ms)))} s on screen, ${s(median(xs.map((x) => x.warm.worker)))} s in the worker`);
        const up = median(xs.map((x) => x.up.worker));
        console.log(`#   once the page is up: solve ${s(up)} s (${(up / baseUp).toFixed(2)}× ${o.workers[0]} worker(s)), on screen ${s(median(xs.map((x) => x.up.ms)))} s`);
        // A solve's map stages / what stays in the solving worker (the solve less its map stages).
        const split = (worker, map) => `${s(median(xs.map(map)))} / ${s(median(xs.map((x) => worker(x) - map(x))))}`;
        console.log(`#   map stages (over every worker) / the rest, in the solving worker (s): opening ${split((x) => x.solve, (x) => x.map)}, once the page is up ${split((x) => x.up.worker, (x) => x.up.map)}, warm re-solve ${split((x) => x.warm.worker, (x) => x.warm.map)}`);
        console.log(`#   stages (s; their map stages in brackets): ${stages}`);
        console.log(`#   warm stages (s): ${warmStages}`);
        console.log(`#   once the page is up, stages (s): ${upStages}`);
      }
    }
  } finally {
    await browser.close();
    await srv.close();
  }
  if (o.json) fs.writeFileSync(o.json, JSON.stringify(results, null, 1));
}

main().catch((e) => { console.error(e.message ?? e); process.exit(1); });
