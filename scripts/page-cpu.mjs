// Where the CPU goes while the page opens a model, in headless Chromium (Linux: it reads the
// browser's threads in /proc). Per fresh page load of `?example=…&workers=N`: the CPU seconds
// from navigation to the first paneling on screen of the solver workers, V8's background
// compiler threads, the page's main thread, the GPU process (which rasterises on the CPU here:
// SwiftShader) and the rest, against the wall time × cores; then, once the page has settled,
// the GPU process's CPU per frame of the shown result (five frames drawn one after another,
// until the GPU process is idle again), and the CPU seconds per group of a warm re-solve
// after a kink change (kink × 1.5), from `solve()` to its result on screen (the page's
// `paneling:shown`, sent once the frame is drawn: handed to the GPU process), and how long after
// that the GPU process went on using the CPU (its last tick, read every 10 ms: the rasterising
// of that frame, in software here). With `--up`, per fresh page opened with no model instead:
// the example loaded, the page settled, then the CPU seconds per group of one solve of it, from
// `solve()` to its result on screen (as bench-split.mjs's "once the page is up"). Prints `# `
// lines; medians over --runs loads.
//
//   node scripts/page-cpu.mjs [--example facade] [--workers 2] [--backend webgl2|webgpu] [--runs 3] [--up]
//
// After `bash scripts/build.sh` (serves dist/, or $PANELING_DIST).
import fs from 'node:fs';
import os from 'node:os';
import { serve, launch, waitState } from '../tests/browser/helpers.mjs';
import { median } from './first-paneling.mjs';

const HZ = 100; // USER_HZ: /proc's clock ticks per second on Linux

/// The options of this script and of `page-trace.mjs` (`script`: the name in the usage line).
export function parse(argv, script = 'page-cpu.mjs') {
  const o = { example: 'facade', workers: 2, backend: 'webgl2', runs: 3, up: false };
  for (let i = 0; i < argv.length; i++) {
    const v = () => { if (i + 1 >= argv.length) throw new Error(`${argv[i]} needs a value`); return argv[++i]; };
    switch (argv[i]) {
      case '--example': o.example = v(); break;
      case '--workers': o.workers = Number(v()); break;
      case '--backend': o.backend = v(); break;
      case '--runs': o.runs = Number(v()); break;
      case '--up': if (script !== 'page-cpu.mjs') throw new Error('--up is page-cpu.mjs\'s'); o.up = true; break;
      default: throw new Error(`unknown argument ${argv[i]}\nusage: node scripts/${script} [--example facade] [--workers 2] [--backend webgl2|webgpu] [--runs 3]${script === 'page-cpu.mjs' ? ' [--up]' : ''}`);
    }
  }
  if (!['webgl2', 'webgpu'].includes(o.backend)) throw new Error('--backend must be webgl2 or webgpu');
  if (!(Number.isInteger(o.runs) && o.runs >= 1) || !(Number.isInteger(o.workers) && o.workers >= 1)) throw new Error('--runs and --workers must be whole numbers ≥ 1');
  return o;
}

/// CPU ticks of every thread of every Chromium process, by `group/tid`.
function threads() {
  const out = new Map();
  for (const pid of fs.readdirSync('/proc').filter((d) => /^\d+$/.test(d))) {
    let cmd;
    try { cmd = fs.readFileSync(`/proc/${pid}/cmdline`, 'utf8'); } catch { continue; }
    if (!/chrom/i.test(cmd)) continue;
    const type = (cmd.match(/--type=([a-z-]+)/) ?? [null, 'browser'])[1];
    let tids;
    try { tids = fs.readdirSync(`/proc/${pid}/task`); } catch { continue; }
    for (const tid of tids) {
      let stat;
      try { stat = fs.readFileSync(`/proc/${pid}/task/${tid}/stat`, 'utf8'); } catch { continue; }
      const name = stat.slice(stat.indexOf('(') + 1, stat.lastIndexOf(')'));
      const f = stat.slice(stat.lastIndexOf(')') + 2).split(' ');
      out.set(`${group(type, name, pid === tid)}/${tid}`, Number(f[11]) + Number(f[12]));
    }
  }
  return out;
}

/// What a thread is: the solver workers, V8's background compilers, the page's main thread,
/// the GPU process, or the rest.
function group(type, name, main) {
  if (type === 'renderer' && name === 'DedicatedWorker') return 'solver workers';
  if (type === 'renderer' && name.startsWith('ThreadPool')) return 'renderer background (V8 compilers)';
  if (type === 'renderer' && main) return 'page main thread';
  if (type === 'gpu-process') return 'GPU process';
  return 'other';
}

/// Seconds per group between two `threads()` snapshots.
function spent(a, b) {
  const by = {};
  for (const [k, v] of b) {
    const g = k.slice(0, k.lastIndexOf('/'));
    by[g] = (by[g] ?? 0) + (v - (a.get(k) ?? 0)) / HZ;
  }
  return by;
}

const gpuSeconds = () => spent(new Map(), threads())['GPU process'] ?? 0;

/// The loads of this script and of `page-trace.mjs`: on each of `o.runs` fresh pages (a new
/// context, on `about:blank` first), `measure({ page, browser, url })` with `url` the page's
/// fresh opening of `o.example` with `o.workers` workers on `o.backend`; prints `line(x, r)` for
/// each load's result `x`. Returns the results.
export async function eachLoad(o, measure, line) {
  const q = new URLSearchParams({ example: o.up ? 'none' : o.example, fresh: '', workers: String(o.workers) });
  if (o.backend === 'webgl2') q.set('backend', 'webgl2');
  const srv = await serve('/app/');
  const browser = await launch(o.backend);
  const url = `${srv.url}?${q}`;
  const runs = [];
  try {
    for (let r = 0; r < o.runs; r++) {
      const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
      try {
        const page = await context.newPage();
        await page.goto('about:blank');
        const x = await measure({ page, browser, url });
        runs.push(x);
        console.log(line(x, r));
      } finally {
        await context.close();
      }
    }
  } finally {
    await browser.close();
    await srv.close();
  }
  return runs;
}

async function once({ page, url }) {
  const a = threads();
  await page.goto(url);
  await waitState(page, 'done,error');
  await page.waitForFunction(() => window.paneling.metrics().firstPaneling != null, null, { timeout: 120000 });
  const b = threads();
  const wall = (await page.evaluate(() => window.paneling.metrics().firstPaneling)) / 1000;
  // Settle, then five frames of the result, and wait until the GPU process is idle.
  await page.waitForTimeout(2000);
  const g0 = gpuSeconds();
  await page.evaluate(async () => {
    for (let i = 0; i < 5; i++) {
      window.paneling._view().renderNow();
      await new Promise((r) => requestAnimationFrame(r));
    }
  });
  let last = gpuSeconds();
  for (;;) {
    await page.waitForTimeout(250);
    const now = gpuSeconds();
    if (now - last < 0.01) break;
    last = now;
  }
  const canvas = await page.evaluate(() => { const c = window.paneling._view().canvas; return `${c.width}×${c.height}`; });
  // The warm re-solve, on the settled page.
  await page.waitForTimeout(500);
  const kink = await page.evaluate(() => window.paneling.report().thresholds.kink_deg);
  const w0 = threads();
  // The GPU process's CPU time every 10 ms meanwhile, until it has been idle for 300 ms after
  // the solve: the last tick it gained is when it finished rasterising the result's frame.
  let gpu = gpuSeconds();
  let lastBusy = null; // when the GPU process last gained CPU time
  let polling = true;
  const poll = (async () => {
    const start = Date.now();
    while (polling || Date.now() - (lastBusy ?? start) < 300) {
      await new Promise((r) => setTimeout(r, 10));
      const now = gpuSeconds();
      if (now > gpu) lastBusy = Date.now();
      gpu = now;
    }
  })();
  const warmRun = await page.evaluate(async (k) => {
    const t0 = performance.now();
    let shown = null;
    document.addEventListener('paneling:shown', () => { shown ??= performance.now(); }, { once: true });
    await window.paneling.solve({ kink_deg: k });
    shown ??= performance.now();
    return { wall: (shown - t0) / 1000, shownAt: performance.timeOrigin + shown };
  }, kink * 1.5);
  const w1 = threads();
  polling = false;
  await poll;
  const rasterAfter = lastBusy ? Math.max(0, lastBusy - warmRun.shownAt) / 1000 : 0;
  return { wall, cpu: spent(a, b), frame: (last - g0) / 5, canvas, warmWall: warmRun.wall, rasterAfter, warm: spent(w0, w1) };
}

/// `--up`: the example loaded into the page opened with no model, the page settled, then the CPU
/// seconds per group of one solve, from `solve()` to its result on screen.
async function onceUp({ page, url }, example) {
  await page.goto(url);
  await waitState(page, 'idle');
  await page.evaluate((n) => window.paneling.loadExample(n), example);
  // The load's frame (the surface alone) drawn and rasterised first: it is not the solve.
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => setTimeout(r, 1500))));
  const a = threads();
  const run = await page.evaluate(async () => {
    const t0 = performance.now();
    let shown = null;
    document.addEventListener('paneling:shown', () => { shown ??= performance.now(); }, { once: true });
    await window.paneling.solve({});
    return { wall: ((shown ?? performance.now()) - t0) / 1000, worker: window.paneling.metrics().solves.at(-1) / 1000 };
  });
  return { ...run, cpu: spent(a, threads()) };
}

async function mainUp(o, cores) {
  const runs = await eachLoad(o, (x) => onceUp(x, o.example), (x, r) => {
    const total = Object.values(x.cpu).reduce((s, v) => s + v, 0);
    return `# ${o.example} once the page is up, ${o.workers} worker(s), ${o.backend}, load ${r + 1}: solve ${x.worker.toFixed(2)} s in the worker, ${x.wall.toFixed(2)} s on screen (${(x.wall * cores).toFixed(2)} CPU s on ${cores} cores), CPU used ${total.toFixed(2)} s: ` +
      Object.entries(x.cpu).filter(([, v]) => v > 0).sort((p, q) => q[1] - p[1]).map(([k, v]) => `${k} ${v.toFixed(2)}`).join(', ');
  });
  const groups = [...new Set(runs.flatMap((x) => Object.keys(x.cpu)))];
  console.log(`# ${o.example} once the page is up, medians of ${runs.length}: solve ${median(runs.map((x) => x.worker)).toFixed(2)} s in the worker, ${median(runs.map((x) => x.wall)).toFixed(2)} s on screen; CPU s ` +
    groups.map((g) => `${g} ${median(runs.map((x) => x.cpu[g] ?? 0)).toFixed(2)}`).join(', '));
}

async function main() {
  const o = parse(process.argv.slice(2));
  if (!fs.existsSync('/proc/self/task')) throw new Error('page-cpu reads /proc: Linux only');
  const cores = os.availableParallelism?.() ?? os.cpus().length;
  if (o.up) return mainUp(o, cores);
  const runs = await eachLoad(o, once, (x, r) => {
    const total = Object.values(x.cpu).reduce((s, v) => s + v, 0);
    return `# ${o.example}, ${o.workers} worker(s), ${o.backend}, load ${r + 1}: first paneling ${x.wall.toFixed(2)} s (${(x.wall * cores).toFixed(2)} CPU s on ${cores} cores), CPU used ${total.toFixed(2)} s: ` +
      Object.entries(x.cpu).sort((p, q) => q[1] - p[1]).map(([k, v]) => `${k} ${v.toFixed(2)}`).join(', ') +
      `; then a frame of the result (${x.canvas}) costs the GPU process ${x.frame.toFixed(2)} CPU s` +
      `; a warm re-solve ${x.warmWall.toFixed(2)} s on screen (the GPU process busy ${x.rasterAfter.toFixed(2)} s after), CPU s ` + Object.entries(x.warm).filter(([, v]) => v > 0).sort((p, q) => q[1] - p[1]).map(([k, v]) => `${k} ${v.toFixed(2)}`).join(', ');
  });
  const groups = [...new Set(runs.flatMap((x) => Object.keys(x.cpu)))];
  console.log(`# medians of ${runs.length}: first paneling ${median(runs.map((x) => x.wall)).toFixed(2)} s; CPU s ` +
    groups.map((g) => `${g} ${median(runs.map((x) => x.cpu[g] ?? 0)).toFixed(2)}`).join(', ') +
    `; GPU process per frame ${median(runs.map((x) => x.frame)).toFixed(2)} CPU s`);
  const warmGroups = [...new Set(runs.flatMap((x) => Object.keys(x.warm)))];
  console.log(`# warm re-solve (kink × 1.5), medians of ${runs.length}: ${median(runs.map((x) => x.warmWall)).toFixed(2)} s on screen, the GPU process busy (rasterising its frame) ${median(runs.map((x) => x.rasterAfter)).toFixed(2)} s after that; CPU s ` +
    warmGroups.map((g) => `${g} ${median(runs.map((x) => x.warm[g] ?? 0)).toFixed(2)}`).join(', '));
}

if (import.meta.url === `file://${process.argv[1]}`) main().catch((e) => { console.error(e.message ?? e); process.exit(1); });
