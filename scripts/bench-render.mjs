#!/usr/bin/env node
// The renderer's frame time on the facade example, per backend, with 4× MSAA and with one
// sample: `node scripts/bench-render.mjs [--backends webgpu,webgl2] [--seconds 3] [--example facade]
// [--json out.json]` (after `npm run build`). Frames are drawn one per animation frame (each
// one a full redraw through View.renderNow), so the figure is what the browser presents: the
// milliseconds between frames (median and 90th percentile) and frames per second. Not asserted
// anywhere; docs/performance.md ("Rendering") quotes it.
import fs from 'node:fs';
import os from 'node:os';
import { serve, launch, openPage, waitState } from '../tests/browser/helpers.mjs';

const args = process.argv.slice(2);
const opt = (name, dflt) => {
  const i = args.indexOf(`--${name}`);
  return i >= 0 ? args[i + 1] : dflt;
};
const backends = opt('backends', 'webgpu,webgl2').split(',');
const seconds = Number(opt('seconds', '4'));
const example = opt('example', 'facade');
const jsonOut = opt('json', null);

const srv = await serve('/app/');
const rows = [];
try {
  for (const backend of backends) {
    const browser = await launch(backend);
    try {
      const { page, context } = await openPage(browser, srv, backend, `example=${example}&fresh`);
      await waitState(page, 'done');
      for (const samples of [4, 1]) {
        for (const mode of ['type', 'zebra']) {
          const r = await page.evaluate(async ({ samples, mode, seconds }) => {
            const view = window.paneling._view();
            view.setMsaa(samples);
            view.setMode(mode);
            view.setMaterial('auto');
            const [w, h] = [view.canvas.width, view.canvas.height];
            // Warm up: the first frames after a sample-count change build the pipelines.
            for (let i = 0; i < 3; i++) {
              view.renderNow();
              await new Promise((r) => requestAnimationFrame(() => r()));
            }
            const times = [];
            await new Promise((done) => {
              const t0 = performance.now();
              let last = t0;
              const tick = (t) => {
                view.renderNow();
                times.push(t - last);
                last = t;
                if (t - t0 < seconds * 1000) requestAnimationFrame(tick);
                else done();
              };
              requestAnimationFrame((t) => { last = t; requestAnimationFrame(tick); });
            });
            times.sort((a, b) => a - b);
            const q = (p) => times[Math.min(times.length - 1, Math.floor(p * times.length))];
            return { granted: view.samples, frames: times.length, median: q(0.5), p90: q(0.9), fps: 1000 / (times.reduce((s, x) => s + x, 0) / times.length), size: `${w}×${h}`, material: view.materialShown };
          }, { samples, mode, seconds });
          const row = { backend, samples: r.granted, mode, load: os.loadavg()[0], ...r };
          rows.push(row);
          console.log(`${backend.padEnd(6)} ${example} ${r.size} ${mode.padEnd(5)} (${r.material}) MSAA ${r.granted}×: frame ${r.median.toFixed(1)} ms median, ${r.p90.toFixed(1)} ms p90, ${r.fps.toFixed(1)} fps over ${r.frames} frames (load average ${os.loadavg()[0].toFixed(1)} on ${os.cpus().length} cores)`);
        }
      }
      await context.close();
    } finally {
      await browser.close();
    }
  }
} finally {
  await srv.close();
}
if (jsonOut) fs.writeFileSync(jsonOut, JSON.stringify(rows, null, 2));
