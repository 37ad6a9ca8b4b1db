// The time from navigation start to the first solved paneling drawn on the
// canvas, for the facade example, over N fresh page loads (a new browser context each: no
// autosaved session, no HTTP cache) per backend; prints every time and the median as `# ` lines.
//
//   node scripts/first-paneling.mjs [--runs 5] [--backends webgpu,webgl2] [--example facade] [--json out.json]
//
// After `bash scripts/build.sh` (serves dist/, or $PANELING_DIST). tests/browser/first-paneling.test.mjs
// calls `measureFirstPaneling` below. What a load measures: the page's own `metrics().firstPaneling`,
// `performance.now()` (whose origin is the navigation start) right after the first frame that
// draws a solve result was rendered on the canvas (view.js `renderNow` → `onFrame`); the script
// then checks the canvas is not blank. Also reported: the solve in the worker (`metrics().solves[0]`)
// and the rest (first paneling − solve, per load: what the page itself adds) and the page's
// own boot marks (`metrics().boot`, ms since navigation start).
import fs from 'node:fs';
import { pathToFileURL } from 'node:url';
import { serve, launch, openPage, waitState, canvasStats } from '../tests/browser/helpers.mjs';

export const median = (v) => {
  const s = [...v].sort((a, b) => a - b);
  return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
};

const sec = (ms) => (ms / 1000).toFixed(2);

/// One backend: `runs` fresh loads of `?example=…` in `browser` (launched for `backend`).
/// Returns {backend, times, solves, boots, median, medianSolve}.
export async function measureFirstPaneling({ browser, srv, backend, runs = 5, example = 'facade' }) {
  const times = [], solves = [], boots = [], frames = [];
  for (let i = 0; i < runs; i++) {
    const { page, context, log } = await openPage(browser, srv, backend, example === 'facade' ? '' : `example=${example}`);
    try {
      await waitState(page, 'done,error');
      await page.waitForFunction(() => window.paneling.metrics().firstPaneling != null, null, { timeout: 60000 });
      const m = await page.evaluate(() => window.paneling.metrics());
      const px = await canvasStats(page);
      if (!(px.colours > 20 && px.variance > 20)) throw new Error(`${backend} load ${i + 1}: the canvas is blank after the first paneling: ${JSON.stringify(px)}`);
      if (log.errors.length) throw new Error(`${backend} load ${i + 1}: page errors: ${log.errors.join('; ')}`);
      times.push(m.firstPaneling);
      solves.push(m.solves[0]);
      boots.push(m.boot ?? null);
      // Counted as the first paneling is drawn: a frame after it (a resize, say) is not the
      // opening's.
      frames.push(m.firstPanelingFrames);
    } finally {
      await context.close();
    }
  }
  const overheads = times.map((t, i) => t - solves[i]);
  return { backend, example, times, solves, overheads, boots, frames, median: median(times), medianSolve: median(solves), medianOverhead: median(overheads) };
}

/// The `# ` line of one backend's result.
export function describeResult(r) {
  return `# ${r.backend}: time to first paneling (${r.example}): median ${sec(r.median)} s over ${r.times.length} loads ` +
    `[${r.times.map(sec).join(', ')}]; of which solving in the worker: median ${sec(r.medianSolve)} s [${r.solves.map(sec).join(', ')}]; ` +
    `the rest (page start-up, load, transfer, drawing): median ${sec(r.medianOverhead)} s; frames drawn by then [${r.frames.join(', ')}]`;
}

async function main() {
  const args = process.argv.slice(2);
  const opt = { runs: 5, backends: ['webgpu', 'webgl2'], example: 'facade', json: null };
  for (let i = 0; i < args.length; i++) {
    const v = () => { if (i + 1 >= args.length) throw new Error(`${args[i]} needs a value`); return args[++i]; };
    switch (args[i]) {
      case '--runs': opt.runs = Number(v()); break;
      case '--backends': opt.backends = v().split(','); break;
      case '--example': opt.example = v(); break;
      case '--json': opt.json = v(); break;
      default: console.error(`unknown argument ${args[i]}\nusage: node scripts/first-paneling.mjs [--runs 5] [--backends webgpu,webgl2] [--example facade] [--json out.json]`); process.exit(2);
    }
  }
  if (!(Number.isInteger(opt.runs) && opt.runs >= 1)) throw new Error('--runs must be a whole number ≥ 1');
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
