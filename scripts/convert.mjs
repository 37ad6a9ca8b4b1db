#!/usr/bin/env node
// Rhino files without a browser (SPEC section 10), through the page's own module (www/rhino.js):
//   npm run convert -- IN.3dm --out PROJECT.paneling.json [--kink-deg K] [--divergence-mm D] [--deviation-mm M]
//   npm run convert -- REPORT.json --project PROJECT.paneling.json --out PANELS.3dm [--panels-obj PANELS.obj]
// The `.3dm` export needs the panel meshes the solver built (SPEC section 6's panels OBJ: every
// vertex on its panel's mold surface). Given --panels-obj, those are used; otherwise the project
// is solved again with the report's settings by the solver's wasm build in dist/pkg (the page's
// worker, `npm run build`) or, without it, the native CLI target/release/paneling, and the result
// must be the report's paneling (same molds and panels) or the conversion stops.
// Exit status: 0 done, 1 bad input (the message names the file and the object), 2 usage error.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { execFileSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { projectFrom3dm, reportTo3dm, isRhinoFile } from '../www/rhino.js';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const USAGE = `usage:
  npm run convert -- IN.3dm --out PROJECT.paneling.json [--kink-deg K] [--divergence-mm D] [--deviation-mm M]
  npm run convert -- REPORT.json --project PROJECT.paneling.json --out PANELS.3dm [--panels-obj PANELS.obj]`;

class Usage extends Error {}

function parseArgs(argv) {
  const o = { inputs: [] };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (!a.startsWith('--')) { o.inputs.push(a); continue; }
    const k = a.slice(2);
    if (!['out', 'project', 'panels-obj', 'kink-deg', 'divergence-mm', 'deviation-mm'].includes(k)) throw new Usage(`unknown option ${a}`);
    if (i + 1 >= argv.length) throw new Usage(`${a} needs a value`);
    o[k] = argv[++i];
  }
  if (o.inputs.length !== 1) throw new Usage(`give one input file (got ${o.inputs.length})`);
  if (!o.out) throw new Usage('--out is required');
  for (const k of ['kink-deg', 'divergence-mm', 'deviation-mm']) {
    if (o[k] != null && !(Number(o[k]) > 0)) throw new Usage(`--${k} must be a positive number, got ${o[k]}`);
  }
  return o;
}

const read = (f) => {
  try { return fs.readFileSync(f); } catch (e) { throw new Error(`${f}: cannot read (${e.code ?? e.message})`); }
};

function readJson(f) {
  try { return JSON.parse(read(f).toString('utf8')); } catch (e) { throw e.message.startsWith(f) ? e : new Error(`${f}: not JSON (${e.message})`); }
}

/// Writes `data` to `file` whole (a temporary file renamed into place).
function writeAtomic(file, data) {
  const tmp = `${file}.tmp-${process.pid}`;
  fs.writeFileSync(tmp, data);
  fs.renameSync(tmp, file);
}

/// The options that reproduce `report`'s solve.
function solveOptions(report) {
  const t = report.thresholds ?? {};
  return { kink_deg: t.kink_deg, divergence_mm: t.divergence_mm, deviation_mm: t.deviation_mm, sharp_auto_deg: t.sharp_auto_deg ?? null, costs: report.cost_table, seam_samples: report.seam_samples };
}

/// The first difference between two reports' panelings (molds and panels), or null.
function differs(a, b) {
  if (a.molds.length !== b.molds.length) return `${a.molds.length} molds here, ${b.molds.length} in the report`;
  if (a.panels.length !== b.panels.length) return `${a.panels.length} panels here, ${b.panels.length} in the report`;
  const close = (x, y) => Math.abs(x - y) <= 1e-9 * Math.max(1, Math.abs(x), Math.abs(y));
  for (let i = 0; i < a.molds.length; i++) {
    const [m, n] = [a.molds[i], b.molds[i]];
    if (m.type !== n.type) return `mold ${i} is a ${m.type} here, a ${n.type} in the report`;
    for (const k of Object.keys(n.params ?? {})) if (!close(m.params[k], n.params[k])) return `mold ${i}'s ${k} is ${m.params[k]} here, ${n.params[k]} in the report`;
  }
  for (let i = 0; i < a.panels.length; i++) {
    const [p, q] = [a.panels[i], b.panels[i]];
    if (p.type !== q.type || p.mold !== q.mold || p.segment !== q.segment) return `panel ${i} is segment ${p.segment}, mold ${p.mold} (${p.type}) here, segment ${q.segment}, mold ${q.mold} (${q.type}) in the report`;
  }
  return null;
}

/// The panels OBJ of `project` solved with `report`'s settings (wasm from dist/, else native).
function panelsBySolving(projectFile, projectBytes, report) {
  const opts = solveOptions(report);
  const pkg = path.join(root, 'dist/pkg');
  const bin = path.join(root, 'target/release/paneling');
  let solved, obj;
  if (fs.existsSync(path.join(pkg, 'paneling_worker_bg.wasm'))) {
    return import(path.join(pkg, 'paneling_worker.js')).then((wasm) => {
      wasm.initSync({ module: fs.readFileSync(path.join(pkg, 'paneling_worker_bg.wasm')) });
      const s = new wasm.Session();
      try {
        s.add_file(path.basename(projectFile).replace(/(\.json)?$/i, '.json'), projectBytes);
        s.load_files(undefined, undefined);
        const r = s.solve(JSON.stringify(opts), () => {});
        solved = JSON.parse(new TextDecoder().decode(r.report));
        obj = s.export('panels-obj', JSON.stringify(opts));
      } finally {
        s.free();
      }
      return { solved, obj, by: 'the solver (wasm, dist/pkg)' };
    });
  }
  if (fs.existsSync(bin)) {
    const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'paneling-convert-'));
    try {
      fs.writeFileSync(path.join(dir, 'costs.json'), JSON.stringify(opts.costs));
      const args = ['solve', projectFile, '--kink-deg', String(opts.kink_deg), '--divergence-mm', String(opts.divergence_mm),
        '--deviation-mm', String(opts.deviation_mm), '--costs', path.join(dir, 'costs.json'), '--out', path.join(dir, 'r.json'), '--panels-obj', path.join(dir, 'p.obj')];
      if (opts.seam_samples) args.push('--seam-samples', String(opts.seam_samples));
      if (opts.sharp_auto_deg != null) args.push('--sharp-auto-deg', String(opts.sharp_auto_deg));
      execFileSync(bin, args, { stdio: ['ignore', 'ignore', 'pipe'] });
      solved = JSON.parse(fs.readFileSync(path.join(dir, 'r.json'), 'utf8'));
      obj = fs.readFileSync(path.join(dir, 'p.obj'), 'utf8');
      return Promise.resolve({ solved, obj, by: 'the native CLI (target/release/paneling)' });
    } catch (e) {
      throw new Error(`${projectFile}: the solver failed: ${e.stderr?.toString().trim() || e.message}`);
    } finally {
      fs.rmSync(dir, { recursive: true, force: true });
    }
  }
  throw new Error('the .3dm needs the panel meshes: pass --panels-obj PANELS.obj (from the same solve), or build the solver (`npm run build` or `cargo build --release --features cli`) to solve again');
}

async function main() {
  const o = parseArgs(process.argv.slice(2));
  const input = o.inputs[0];
  if (isRhinoFile(input)) {
    if (o.project || o['panels-obj']) throw new Usage('--project and --panels-obj belong to the REPORT.json → .3dm direction');
    const options = { kink_deg: o['kink-deg'], divergence_mm: o['divergence-mm'], deviation_mm: o['deviation-mm'] };
    const { project, message } = await projectFrom3dm(path.basename(input), read(input), options);
    writeAtomic(o.out, JSON.stringify(project));
    console.error(message);
    console.error(`wrote ${o.out}`);
    return;
  }
  if (!o.project) throw new Usage('REPORT.json → .3dm needs --project PROJECT.paneling.json');
  if (!isRhinoFile(o.out)) throw new Usage(`the output of a report is a .3dm file (got ${o.out})`);
  const report = readJson(input);
  if (report.format !== 'paneling-report') throw new Error(`${input}: not a paneling report (format ${JSON.stringify(report.format)})`);
  const projectBytes = read(o.project);
  const project = readJson(o.project);
  if ((project.units ?? 'm') !== (report.units ?? 'm')) throw new Error(`${input}: the report is in ${report.units}, the project ${o.project} in ${project.units ?? 'm'}`);
  let obj;
  if (o['panels-obj']) {
    obj = read(o['panels-obj']).toString('utf8');
  } else {
    const r = await panelsBySolving(o.project, projectBytes, report);
    const d = differs(r.solved, report);
    if (d) throw new Error(`${input}: solving ${o.project} again with the report's settings gives another paneling (${d}): pass --panels-obj PANELS.obj from the solve that wrote the report`);
    console.error(`panel meshes from ${r.by}, which solved ${o.project} again to the report's paneling`);
    obj = r.obj;
  }
  writeAtomic(o.out, await reportTo3dm(report, obj));
  console.error(`wrote ${o.out}: ${report.panels.length} panels, ${report.molds.length} molds, ${(report.seams ?? []).length} seams (${report.units ?? 'm'})`);
}

main().catch((e) => {
  if (e instanceof Usage) {
    console.error(`convert: ${e.message}\n${USAGE}`);
    process.exit(2);
  }
  console.error(`convert: ${e.message}`);
  process.exit(1);
});
