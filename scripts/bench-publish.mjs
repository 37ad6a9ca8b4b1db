// The published demo's budgets: the zipped size of a site and the time from
// navigation start to the first frame drawn with its paneling (`metrics().firstPaneling`) in
// headless Chromium, over N fresh loads (a new browser context each: no cache), served under a
// sub-path; checks that no load ran the solver, none sent a request off the origin and each
// drew its site's opening frame (opening.bin) first. Prints every time, the median and the
// size as `# ` lines.
//
//   node scripts/bench-publish.mjs [--example library] [--kink-deg 1,2,4] [--divergence-mm 3]
//        [--runs 5] [--backend webgl2|webgpu] [--site DIR] [--json out.json]
//
// After `npm run build` and `cargo build --release`: writes the example's project with
// `paneling example`, publishes it with scripts/publish.mjs (the native frontier) into a
// temporary folder (or measures the published folder `--site DIR` as it is).
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { zipSync } from 'fflate';
import { serve, launch, openPage, canvasStats } from '../tests/browser/helpers.mjs';
import { median } from './first-paneling.mjs';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const arg = (name, dflt) => { const i = process.argv.indexOf(`--${name}`); return i > 0 ? process.argv[i + 1] : dflt; };
const example = arg('example', 'library');
const runs = Number(arg('runs', '5'));
const backend = arg('backend', 'webgl2');
const cli = path.join(root, 'target/release/paneling');

function run(cmd, args) {
  process.stderr.write(`# ${cmd} ${args.join(' ')}\n`);
  const r = spawnSync(cmd, args, { stdio: ['ignore', 'inherit', 'inherit'] });
  if (r.status !== 0) throw new Error(`${cmd} failed (exit ${r.status})`);
}

/// Every file under `dir` as {relative path: bytes}.
function readTree(dir, base = dir, out = {}) {
  for (const e of fs.readdirSync(dir, { withFileTypes: true })) {
    const p = path.join(dir, e.name);
    if (e.isDirectory()) readTree(p, base, out);
    else out[path.relative(base, p).split(path.sep).join('/')] = new Uint8Array(fs.readFileSync(p));
  }
  return out;
}

let site = arg('site', null);
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'paneling-bench-publish-'));
try {
  if (!site) {
    const t0 = Date.now();
    run(cli, ['example', example, '--out', path.join(tmp, 'in')]);
    site = path.join(tmp, 'site');
    const args = [path.join(root, 'scripts/publish.mjs'), path.join(tmp, 'in/project.paneling.json'), '--out', site,
      '--title', `${example} (bench)`, '--kink-deg', arg('kink-deg', '1,2,4')];
    if (arg('divergence-mm', null)) args.push('--divergence-mm', arg('divergence-mm'));
    run(process.execPath, args);
    process.stderr.write(`# published ${example} in ${((Date.now() - t0) / 1000).toFixed(1)} s\n`);
  }
  const files = readTree(site);
  const zipped = zipSync(files, { level: 6 }).length;
  const frontierBytes = files['frontier.json']?.length ?? 0;
  const modelBytes = files['model.paneling.json']?.length ?? 0;
  const openingBytes = files['opening.bin']?.length ?? 0;

  const srv = await serve('/demo/published/', { root: path.resolve(site) });
  const browser = await launch(backend);
  const times = [];
  try {
    for (let i = 0; i < runs; i++) {
      const { page, context, log } = await openPage(browser, srv, backend);
      await page.waitForFunction(() => window.paneling?.metrics?.().firstPaneling != null, null, { timeout: 120000 });
      const m = await page.evaluate(() => window.paneling.metrics());
      const px = await canvasStats(page);
      if (!(px.colours > 20 && px.variance > 20)) throw new Error(`load ${i + 1}: the canvas is blank: ${JSON.stringify(px)}`);
      if (m.solver_runs !== 0) throw new Error(`load ${i + 1}: the solver ran (${m.solver_runs} runs)`);
      if (log.foreign.length) throw new Error(`load ${i + 1}: requests left the origin: ${log.foreign.join(', ')}`);
      if (m.boot.opening == null) throw new Error(`load ${i + 1}: the opening frame was not drawn (${log.console.filter((l) => /opening/.test(l)).join('; ') || 'see the page'})`);
      times.push(m.firstPaneling);
      console.log(`# load ${i + 1}: first frame with the paneling ${(m.firstPaneling / 1000).toFixed(2)} s`);
      if (i === runs - 1) {
        // Where the last load's time went: its boot marks (opening: the opening frame handed to
        // the view; evaluated: the worker's evaluation of the point shown), then the frontier's
        // check and a second point's show timed again (the model's seams are sampled by then).
        const b = await page.evaluate(async () => {
          await window.paneling.ready;
          const f = window.paneling.frontier();
          const t0 = performance.now();
          await window.paneling.loadFrontier(f);
          const t1 = performance.now();
          await window.paneling.show(f.points.find((p) => p !== window.paneling.frontier().points[0]) ?? f.points[0]);
          return { boot: window.paneling.metrics().boot, check: t1 - t0, show: performance.now() - t1 };
        });
        const marks = Object.entries(b.boot).map(([k, v]) => `${k} ${(v / 1000).toFixed(2)} s`).join(', ');
        console.log(`# last load: boot marks ${marks}; first frame ${(m.firstPaneling / 1000).toFixed(2)} s; loadFrontier again ${(b.check / 1000).toFixed(2)} s; show(another point) ${(b.show / 1000).toFixed(2)} s`);
      }
      await context.close();
    }
  } finally {
    await browser.close();
    await srv.close();
  }
  const out = { example, backend, runs, times, median_ms: median(times), zip_bytes: zipped, frontier_bytes: frontierBytes, model_bytes: modelBytes, opening_bytes: openingBytes, files: Object.keys(files).length };
  console.log(`# ${example} on ${backend}: first frame median ${(out.median_ms / 1000).toFixed(2)} s over ${runs} loads (${times.map((t) => (t / 1000).toFixed(2)).join(', ')})`);
  console.log(`# site: ${out.files} files, ${(zipped / 1e6).toFixed(2)} MB zipped (frontier.json ${(frontierBytes / 1e6).toFixed(2)} MB, model ${(modelBytes / 1e6).toFixed(2)} MB, opening.bin ${(openingBytes / 1e6).toFixed(2)} MB unzipped)`);
  if (arg('json', null)) fs.writeFileSync(arg('json'), JSON.stringify(out, null, 2));
} finally {
  fs.rmSync(tmp, { recursive: true, force: true });
}
