// The stress test in the browser: the page solves a generated layout of
// PANELING_STRESS_PANELS (default 10 000) panels — `datasets::grid`, the layout of
// examples/stress.rs and of `paneling bench`'s nN cases, the worker's built-in example `gridN` —
// in its worker, on one backend (PANELING_STRESS_BACKEND, default webgl2), and checks that the
// tab survives it: the report is valid, no long main-thread task while the worker solves
// (long-task observer; the bound below) and evaluate() round trips keep answering within a
// second, the memory of the browser's processes stays bounded (peak proportional set size, from
// /proc), the canvas draws the result, no error is shown. Prints the load and solve seconds,
// the longest tasks and the peak memory as `# ` lines (and test-artifacts/stress-N.json).
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import { serve, launch, openPage, waitState, canvasStats, ARTIFACTS } from './helpers.mjs';

const PANELS = Number(process.env.PANELING_STRESS_PANELS ?? 10000);
const BACKEND = process.env.PANELING_STRESS_BACKEND ?? 'webgl2';
// Peak memory of all the browser's processes together (page, worker, GPU process): ~1.9 GiB
// was seen at 10 000 panels, from ~0.5 GiB before the load.
const MAX_RSS_MIB = Number(process.env.PANELING_STRESS_MAX_RSS_MIB ?? 6144);
// The longest main-thread task allowed while the worker solves. examples.test.mjs holds its
// shorter solves to 100 ms; over a solve of minutes on a shared machine the page's thread is
// now and then descheduled for longer than that (a 162 ms stall was seen in one 190 s run, and
// an evaluate() round trip as long beside it), so this run allows 250 ms and prints how many
// tasks went over 100 ms.
const MAX_TASK_MS = Number(process.env.PANELING_STRESS_MAX_TASK_MS ?? 250);
const MINUTES = 20;
const srv = await serve('/app/');
after(() => srv.close());

/// Memory (MiB) of the processes below this test's own (the browser it launched: page,
/// worker, GPU process): proportional set size (shared pages split between the processes that
/// map them) from /proc/PID/smaps_rollup, else the resident set. Null without /proc.
function browserMib() {
  if (!fs.existsSync('/proc/self/stat')) return null;
  const children = new Map();
  for (const d of fs.readdirSync('/proc')) {
    if (!/^\d+$/.test(d)) continue;
    try {
      const st = fs.readFileSync(`/proc/${d}/stat`, 'utf8');
      const ppid = Number(st.slice(st.lastIndexOf(')') + 2).split(' ')[1]);
      if (!children.has(ppid)) children.set(ppid, []);
      children.get(ppid).push(Number(d));
    } catch { /* gone */ }
  }
  const read = (p) => {
    for (const [file, key] of [[`/proc/${p}/smaps_rollup`, 'Pss'], [`/proc/${p}/status`, 'VmRSS']]) {
      try {
        const m = new RegExp(`^${key}:\\s+(\\d+)`, 'm').exec(fs.readFileSync(file, 'utf8'));
        if (m) return Number(m[1]);
      } catch { /* gone, or not readable */ }
    }
    return 0;
  };
  let kb = 0;
  const stack = [...(children.get(process.pid) ?? [])];
  while (stack.length) {
    const p = stack.pop();
    kb += read(p);
    stack.push(...(children.get(p) ?? []));
  }
  return kb / 1024;
}

describe(`stress: ${PANELS} panels on ${BACKEND}`, () => {
  let browser;
  before(async () => { browser = await launch(BACKEND); });
  after(async () => { await browser?.close(); });

  test(`a ${PANELS}-panel grid solves in the worker; the tab stays responsive and renders it`, { timeout: MINUTES * 60000 }, async () => {
    const { page, log, context } = await openPage(browser, srv, BACKEND, 'example=none');
    let crashed = false;
    page.on('crash', () => { crashed = true; });
    await waitState(page, 'idle');
    const rss0 = browserMib();

    // The solve runs inside this evaluate; the page records its long tasks and the solve window.
    const run = page.evaluate(async (name) => {
      const long = [];
      const obs = new PerformanceObserver((l) => long.push(...l.getEntries().map((e) => ({ start: e.startTime, ms: e.duration }))));
      obs.observe({ type: 'longtask' });
      const t0 = performance.now();
      const input = await window.paneling.loadExample(name);
      const t1 = performance.now();
      const summary = await window.paneling.solve({});
      const t2 = performance.now();
      const m = window.paneling.metrics();
      await new Promise((res) => requestAnimationFrame(() => setTimeout(res, 500)));
      obs.disconnect();
      // Tasks that began at or after a and ended before b.
      const within = (a, b) => long.filter((e) => e.start >= a && e.start + e.ms < b);
      const max = (a, b) => Math.max(0, ...within(a, b).map((e) => e.ms));
      // "while solving": tasks over by the time the reply had arrived (lastSolvedAt, set in the
      // task that received it); "showing the result": that task and the later ones (parse,
      // upload, frame, tables, plots, autosave).
      const solvedAt = m.lastSolvedAt ?? t2;
      return {
        input, summary, loadMs: t1 - t0, solveMs: m.solves.at(-1), wallMs: t2 - t1,
        duringLoad: max(t0, t1), duringSolve: max(t1 + 200, solvedAt),
        afterSolve: Math.max(0, ...long.filter((e) => e.start + e.ms >= solvedAt).map((e) => e.ms)),
        over100: within(t1 + 200, solvedAt).filter((e) => e.ms > 100).length, long, t0, t1, solvedAt,
        heap: performance.memory ? performance.memory.usedJSHeapSize / 2 ** 20 : null,
      };
    }, `grid${PANELS}`);

    // Meanwhile: round trips to the page, and the browser's memory, every second.
    let settled = false;
    run.finally(() => { settled = true; }).catch(() => {});
    const trips = [];
    let peakRss = rss0 ?? 0, peakHeap = 0;
    while (!settled && !crashed) {
      const t = Date.now();
      const h = await page.evaluate(() => ({ heap: performance.memory?.usedJSHeapSize ?? 0, state: document.getElementById('status').dataset.state }));
      trips.push({ ms: Date.now() - t, state: h.state });
      peakHeap = Math.max(peakHeap, h.heap / 2 ** 20);
      peakRss = Math.max(peakRss, browserMib() ?? 0);
      await new Promise((res) => setTimeout(res, 1000));
    }
    assert.ok(!crashed, 'the tab crashed');
    const r = await run;
    peakRss = Math.max(peakRss, browserMib() ?? 0);
    const solvingTrips = trips.filter((t) => t.state === 'solving').map((t) => t.ms);
    const maxTrip = Math.max(0, ...solvingTrips);

    console.log(`# stress ${BACKEND}: ${r.input.layout_faces} panels (${r.input.surface_triangles} F triangles): load ${(r.loadMs / 1000).toFixed(1)} s, ` +
      `solve in the worker ${(r.solveMs / 1000).toFixed(1)} s (${(r.wallMs / 1000).toFixed(1)} s until shown), valid ${r.summary.valid}, ` +
      `cost ${r.summary.total_cost.toFixed(1)}, savings ${(100 * r.summary.savings).toFixed(1)} %`);
    console.log(`# stress ${BACKEND}: longest main-thread task: ${r.duringLoad.toFixed(0)} ms while loading, ${r.duringSolve.toFixed(0)} ms while solving, ` +
      `${r.afterSolve.toFixed(0)} ms showing the result; tasks over 100 ms while solving: ${r.over100}; evaluate() round trips while solving: ${solvingTrips.length}, longest ${maxTrip} ms`);
    console.log(`# stress ${BACKEND}: peak memory of the browser's processes ${peakRss.toFixed(0)} MiB (${rss0?.toFixed(0)} MiB before); ` +
      `page JS heap peak ${peakHeap.toFixed(0)} MiB`);

    fs.writeFileSync(`${ARTIFACTS}/stress-${PANELS}.json`, JSON.stringify({ backend: BACKEND, ...r, trips, peakRss, rss0, peakHeap }, null, 1));
    assert.equal(r.input.layout_faces > 0.95 * PANELS && r.input.layout_faces < 1.05 * PANELS, true, `${r.input.layout_faces} panels`);
    assert.ok(r.summary.valid, 'the report is valid');
    assert.ok(r.duringSolve <= MAX_TASK_MS, `a ${r.duringSolve} ms main-thread task while the worker solved`);
    assert.ok(solvingTrips.length >= 3, `the page answered ${solvingTrips.length} round trips while solving`);
    assert.ok(maxTrip < 1000, `an evaluate() round trip took ${maxTrip} ms while solving`);
    if (rss0 != null) assert.ok(peakRss < MAX_RSS_MIB, `the browser's processes peaked at ${peakRss.toFixed(0)} MiB`);

    const rep = await page.evaluate(() => { const x = window.paneling.report(); return { valid: x.valid, panels: x.panels.length, format: x.format }; });
    assert.deepEqual(rep, { valid: true, panels: r.input.layout_faces, format: 'paneling-report' });
    assert.equal(await page.$eval('#status', (e) => e.dataset.state), 'done');
    const px = await canvasStats(page, `${ARTIFACTS}/${BACKEND}-stress-${PANELS}.png`);
    assert.ok(px.colours > 20 && px.variance > 20, `canvas not blank: ${JSON.stringify(px)}`);
    assert.equal((await page.evaluate(() => window.paneling.renderer())).backend, BACKEND);
    assert.deepEqual(log.foreign, [], 'no request leaves the origin');
    assert.deepEqual(log.errors, [], 'no page errors');
    assert.equal(await page.$$eval('#errors li', (l) => l.length), 0, 'no errors shown');
    await context.close();
  });
});
