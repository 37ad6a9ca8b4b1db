// The time from navigation start to the first solved paneling drawn on the
// canvas, for the facade example, over N fresh page loads (a new browser context each: no
// autosaved session, no HTTP cache) per backend; prints every time and the median as `# ` lines.
//
//   node scripts/first-paneling.mjs [--runs 5] [--backends webgpu,webgl2] [--example facade] [--revisit | --against DIR] [--json out.json]
//
// After `bash scripts/build.sh` (serves dist/, or $PANELING_DIST). tests/browser/first-paneling.test.mjs
// calls `measureFirstPaneling` below. What a load measures: the page's own `metrics().firstPaneling`,
// `performance.now()` (whose origin is the navigation start) right after the first frame that
// draws a solve result was rendered on the canvas (view.js `renderNow` → `onFrame`); the script
// then checks the canvas is not blank. Also reported: the solve in the worker (`metrics().solves[0]`)
// and the rest (first paneling − solve, per load: what the page itself adds) and the page's
// own boot marks (`metrics().boot`, ms since navigation start).
//
// `--against DIR` compares two builds side by side: the loads alternate between dist/ (or
// $PANELING_DIST) and the built site in DIR, each from its own server, so that both see the
// same machine load; it prints each build's times and medians.
//
// `--revisit` measures a returning visitor instead: per run a new browser profile (its own
// user-data directory) and a server that lets it cache for ten minutes (`Cache-Control:
// max-age=600`, as GitHub Pages sends), a first visit, a pause while V8 writes its cache of
// the wasm code it compiled, then a second visit in the same profile; both with `?fresh`, so
// the second opens the example as the first did rather than the autosaved session.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { serve, launch, launchProfile, openPage, waitState, canvasStats, DIST } from '../tests/browser/helpers.mjs';

export const median = (v) => {
  const s = [...v].sort((a, b) => a - b);
  return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
};

const sec = (ms) => (ms / 1000).toFixed(2);

/// The first paneling of `page`, navigated already: waits for it, checks the canvas is not
/// blank and that the page threw nothing (`errors`, its page errors so far; `what` names the
/// load in an error), and returns the page's metrics.
async function firstPanelingOf(page, errors, what) {
  await waitState(page, 'done,error');
  await page.waitForFunction(() => window.paneling.metrics().firstPaneling != null, null, { timeout: 60000 });
  const m = await page.evaluate(() => window.paneling.metrics());
  const px = await canvasStats(page);
  if (!(px.colours > 20 && px.variance > 20)) throw new Error(`${what}: the canvas is blank after the first paneling: ${JSON.stringify(px)}`);
  if (errors.length) throw new Error(`${what}: page errors: ${errors.join('; ')}`);
  return m;
}

/// The result of one backend's loads: their times, solves and frames, and the medians.
function summary(backend, example, { times, solves, boots, frames }) {
  const overheads = times.map((t, i) => t - solves[i]);
  return { backend, example, times, solves, overheads, boots, frames, median: median(times), medianSolve: median(solves), medianOverhead: median(overheads) };
}

/// One backend: `runs` fresh loads of `?example=…` in `browser` (launched for `backend`).
/// Returns its `summary`: the loads' times, solves, overheads, boot marks and frames, and the
/// medians.
export async function measureFirstPaneling({ browser, srv, backend, runs = 5, example = 'facade' }) {
  const loads = { times: [], solves: [], boots: [], frames: [] };
  for (let i = 0; i < runs; i++) {
    const { page, context, log } = await openPage(browser, srv, backend, example === 'facade' ? '' : `example=${example}`);
    try {
      const m = await firstPanelingOf(page, log.errors, `${backend} load ${i + 1}`);
      loads.times.push(m.firstPaneling);
      loads.solves.push(m.solves[0]);
      loads.boots.push(m.boot ?? null);
      // Counted as the first paneling is drawn: a frame after it (a resize, say) is not the
      // opening's.
      loads.frames.push(m.firstPanelingFrames);
    } finally {
      await context.close();
    }
  }
  return summary(backend, example, loads);
}

/// `runs` loads of each of `dists` per backend, alternating (dist 1, dist 2, dist 1, …), each
/// dist from its own server. Returns one measureFirstPaneling-like result per backend and dist.
export async function measureAgainst({ dists, backend, runs = 5, example = 'facade' }) {
  const servers = await Promise.all(dists.map((root) => serve('/app/', { root })));
  const browser = await launch(backend);
  const per = dists.map(() => ({ times: [], solves: [], boots: [], frames: [] }));
  try {
    for (let i = 0; i < runs; i++) {
      for (const [k, srv] of servers.entries()) {
        const r = await measureFirstPaneling({ browser, srv, backend, runs: 1, example });
        for (const key of Object.keys(per[k])) per[k][key].push(...r[key]);
      }
    }
  } finally {
    await browser.close();
    await Promise.all(servers.map((s) => s.close()));
  }
  return per.map((loads, k) => ({ dist: dists[k], ...summary(backend, example, loads) }));
}

/// The first paneling of one visit in `context` (checked as measureFirstPaneling's loads).
async function visit(context, srv, backend, example, what) {
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  try {
    const q = new URLSearchParams({ example, fresh: '' });
    if (backend === 'webgl2') q.set('backend', 'webgl2');
    await page.goto(`${srv.url}?${q}`);
    const m = await firstPanelingOf(page, errors, `${backend} ${what}`);
    return { time: m.firstPaneling, solve: m.solves[0] };
  } finally {
    await page.close();
  }
}

/// Per run, a first and a second visit in a new profile (see `--revisit` above). Returns
/// {backend, example, first, later, medianFirst, medianLater} (first/later: {time, solve} per run).
export async function measureRevisit({ backend, runs = 5, example = 'facade' }) {
  const srv = await serve('/app/', { cache: 'max-age=600' });
  const first = [], later = [];
  try {
    for (let i = 0; i < runs; i++) {
      const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'paneling-profile-'));
      const context = await launchProfile(backend, dir);
      try {
        first.push(await visit(context, srv, backend, example, `run ${i + 1}, first visit`));
        // V8 writes the code cache a while after the tier-up settles.
        await new Promise((r) => setTimeout(r, 3000));
        later.push(await visit(context, srv, backend, example, `run ${i + 1}, second visit`));
      } finally {
        await context.close();
        fs.rmSync(dir, { recursive: true, force: true });
      }
    }
  } finally {
    await srv.close();
  }
  return { backend, example, first, later, medianFirst: median(first.map((v) => v.time)), medianLater: median(later.map((v) => v.time)) };
}

/// The `# ` line of a --revisit result.
export function describeRevisit(r) {
  const list = (a) => a.map((v) => sec(v.time)).join(', ');
  return `# ${r.backend}: first paneling (${r.example}) on a first visit: median ${sec(r.medianFirst)} s [${list(r.first)}]; ` +
    `on a second visit in the same profile (cached, max-age=600): median ${sec(r.medianLater)} s [${list(r.later)}]; ` +
    `solving in the worker ${sec(median(r.first.map((v) => v.solve)))} → ${sec(median(r.later.map((v) => v.solve)))} s; ${r.first.length} runs`;
}

/// The `# ` line of one backend's result.
export function describeResult(r) {
  return `# ${r.backend}: time to first paneling (${r.example}): median ${sec(r.median)} s over ${r.times.length} loads ` +
    `[${r.times.map(sec).join(', ')}]; of which solving in the worker: median ${sec(r.medianSolve)} s [${r.solves.map(sec).join(', ')}]; ` +
    `the rest (page start-up, load, transfer, drawing): median ${sec(r.medianOverhead)} s; frames drawn by then [${r.frames.join(', ')}]`;
}

async function main() {
  const args = process.argv.slice(2);
  const opt = { runs: 5, backends: ['webgpu', 'webgl2'], example: 'facade', json: null, revisit: false, against: null };
  for (let i = 0; i < args.length; i++) {
    const v = () => { if (i + 1 >= args.length) throw new Error(`${args[i]} needs a value`); return args[++i]; };
    switch (args[i]) {
      case '--runs': opt.runs = Number(v()); break;
      case '--backends': opt.backends = v().split(','); break;
      case '--example': opt.example = v(); break;
      case '--json': opt.json = v(); break;
      case '--revisit': opt.revisit = true; break;
      case '--against': opt.against = path.resolve(v()); break;
      default: console.error(`unknown argument ${args[i]}\nusage: node scripts/first-paneling.mjs [--runs 5] [--backends webgpu,webgl2] [--example facade] [--revisit | --against DIR] [--json out.json]`); process.exit(2);
    }
  }
  if (!(Number.isInteger(opt.runs) && opt.runs >= 1)) throw new Error('--runs must be a whole number ≥ 1');
  if (opt.against) {
    if (!fs.existsSync(path.join(opt.against, 'index.html'))) throw new Error(`--against ${opt.against}: no built site there (index.html is missing)`);
    const results = [];
    for (const backend of opt.backends) {
      for (const r of await measureAgainst({ dists: [DIST, opt.against], backend, runs: opt.runs, example: opt.example })) {
        console.log(describeResult(r).replace('# ', `# ${r.dist}: `));
        results.push(r);
      }
    }
    if (opt.json) fs.writeFileSync(opt.json, JSON.stringify(results, null, 1));
    return;
  }
  if (opt.revisit) {
    const results = [];
    for (const backend of opt.backends) {
      const r = await measureRevisit({ backend, runs: opt.runs, example: opt.example });
      console.log(describeRevisit(r));
      results.push(r);
    }
    if (opt.json) fs.writeFileSync(opt.json, JSON.stringify(results, null, 1));
    return;
  }
  const srv = await serve('/app/');
  const results = [];
  try {
    for (const backend of opt.backends) {
      const browser = await launch(backend);
      try {
        const r = await measureFirstPaneling({ browser, srv, backend, runs: opt.runs, example: opt.example });
        console.log(describeResult(r));
        results.push(r);
      } finally {
        await browser.close();
      }
    }
  } finally {
    await srv.close();
  }
  if (opt.json) fs.writeFileSync(opt.json, JSON.stringify(results, null, 1));
}

if (import.meta.url === pathToFileURL(process.argv[1]).href) {
  main().catch((e) => { console.error(e); process.exit(1); });
}
