// What V8 and the page's threads do while the page opens a model, from a Chrome trace of each
// fresh load of `?example=…&workers=N` in headless Chromium, from navigation to the first
// paneling on screen: the CPU seconds of the solver workers' tasks, of V8's optimising compiler
// tiering the wasm up (`wasm.TopTierCompilation`, on background threads), of its baseline
// compiler on each function's first call (`wasm.CompileLazy`, on the calling thread), of the
// page's main thread, and how long the main thread's tasks were off the CPU (wall time beyond
// their CPU time, in tasks off it over 0.1 s and longer than on it: a synchronous wait on
// another process, or both cores taken by other threads), with the longest of them and what
// posted it. `page-cpu.mjs` reads the same threads from /proc without a trace (and so without
// its overhead); this says what V8's share of them is. Prints `# ` lines; medians over --runs
// loads.
//
//   node scripts/page-trace.mjs [--example facade] [--workers 2] [--backend webgl2|webgpu] [--runs 3]
//
// After `bash scripts/build.sh` (serves dist/, or $PANELING_DIST).
import { waitState } from '../tests/browser/helpers.mjs';
import { median } from './first-paneling.mjs';
import { parse, eachLoad } from './page-cpu.mjs';

// RunTask (every task of a thread, with its CPU time) is in devtools.timeline's hidden category;
// toplevel's ThreadControllerImpl::RunTask names the code that posted the task.
const CATEGORIES = ['disabled-by-default-devtools.timeline', 'toplevel', 'v8.wasm'];

/// Seconds per part of one trace (complete events only; `tdur` is the thread's CPU time).
export function summarise(events) {
  const thread = new Map();
  const proc = new Map();
  for (const e of events) {
    if (e.ph !== 'M') continue;
    if (e.name === 'thread_name') thread.set(`${e.pid}/${e.tid}`, e.args.name);
    if (e.name === 'process_name') proc.set(e.pid, e.args.name);
  }
  const where = (e) => [proc.get(e.pid) ?? '', thread.get(`${e.pid}/${e.tid}`) ?? ''];
  const s = { workers: 0, topTier: 0, topTierUnits: 0, lazy: 0, main: 0, stall: null, waited: 0 };
  for (const e of events) {
    if (e.ph !== 'X' || !(e.dur > 0)) continue;
    const [p, t] = where(e);
    const cpu = (e.tdur ?? 0) / 1e6;
    if (p !== 'Renderer') continue;
    if (e.name === 'wasm.TopTierCompilation') { s.topTier += cpu; s.topTierUnits++; }
    if (e.name === 'wasm.CompileLazy') s.lazy += cpu;
    if (e.name !== 'RunTask') continue;
    if (t.startsWith('DedicatedWorker')) s.workers += cpu;
    if (t === 'CrRendererMain') {
      s.main += cpu;
      const wait = e.dur / 1e6 - cpu;
      if (!(wait > cpu && wait > 0.1)) continue;
      s.waited += wait;
      if (!s.stall || wait > s.stall.wait) s.stall = { wait, cpu, e };
    }
  }
  if (s.stall) {
    // What posted it: the ThreadControllerImpl::RunTask that starts with it.
    const t = s.stall.e;
    const a = events.find((e) => e.ph === 'X' && e.name === 'ThreadControllerImpl::RunTask' && e.pid === t.pid && e.tid === t.tid && e.ts >= t.ts && e.ts <= t.ts + 1000)?.args;
    s.stall.origin = a?.src_func ? `${a.src_file.split('/').pop()} ${a.src_func}` : 'a task';
  }
  return s;
}

async function once({ page, browser, url }) {
  await browser.startTracing(page, { categories: CATEGORIES });
  await page.goto(url);
  await waitState(page, 'done,error');
  await page.waitForFunction(() => window.paneling.metrics().firstPaneling != null, null, { timeout: 180000 });
  const wall = (await page.evaluate(() => window.paneling.metrics().firstPaneling)) / 1000;
  const trace = JSON.parse((await browser.stopTracing()).toString());
  return { wall, ...summarise(trace.traceEvents ?? trace) };
}

const f2 = (x) => x.toFixed(2);

async function main() {
  const o = parse(process.argv.slice(2), 'page-trace.mjs');
  const runs = await eachLoad(o, once, (x, r) => {
    const stall = x.stall ? `; the main thread's tasks off the CPU ${f2(x.waited)} s (those off it longer than on it, over 0.1 s each), the longest ${f2(x.stall.wait)} s (${x.stall.origin}, ${f2(x.stall.cpu)} CPU s)` : '';
    return `# ${o.example}, ${o.workers} worker(s), ${o.backend}, load ${r + 1} (traced): first paneling ${f2(x.wall)} s; CPU s: solver workers' tasks ${f2(x.workers)}, V8 tiering the wasm up ${f2(x.topTier)} (${x.topTierUnits} batches), V8's baseline compiles on first calls ${f2(x.lazy)}, page main thread ${f2(x.main)}${stall}`;
  });
  const m = (k) => f2(median(runs.map((x) => x[k])));
  console.log(`# medians of ${runs.length} (traced): first paneling ${m('wall')} s; CPU s: solver workers' tasks ${m('workers')}, V8 tiering the wasm up ${m('topTier')}, V8's baseline compiles ${m('lazy')}, page main thread ${m('main')} (its tasks off the CPU ${m('waited')} s more)`);
}

if (import.meta.url === `file://${process.argv[1]}`) main().catch((e) => { console.error(e.message ?? e); process.exit(1); });
