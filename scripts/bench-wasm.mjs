// The wasm half of the benchmark: loads the web worker's wasm (wasm-bindgen --target web output
// of `bash scripts/build.sh`, in dist/pkg) in Node, solves the built-in datasets through the
// same Session API the page's worker uses, and prints the median of the report's stage seconds.
// With the CSV of `paneling bench --csv` (--native) it also prints the wasm/native ratio per
// stage. On a shared machine whose load drifts, --paired BIN runs `BIN bench --only CASE --runs 1`
// before each wasm run instead (native and wasm runs interleaved), and takes the ratio of those.
//
//   node scripts/bench-wasm.mjs [--runs N] [--all] [--only facade,library] [--pkg dist/pkg]
//                               [--native native.csv | --paired target/release/paneling] [--csv wasm.csv]
//
// Default: facade only, 5 runs. --all: facade, tower and library.

import { readFileSync, writeFileSync, existsSync, rmSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { resolve, join } from 'node:path';
import { pathToFileURL } from 'node:url';
import os from 'node:os';

const STAGES = ['load', 'fit', 'register', 'judge', 'discrete', 'refit', 'continuous', 'guarantee', 'verify', 'total'];
const DATASETS = ['facade', 'tower', 'library'];

function fail(msg) {
  console.error(`error: ${msg}`);
  process.exit(2);
}

function parseArgs(argv) {
  const a = { runs: 5, only: ['facade'], pkg: 'dist/pkg', native: null, paired: null, csv: null };
  for (let i = 0; i < argv.length; i++) {
    const k = argv[i];
    const value = () => {
      if (i + 1 >= argv.length) fail(`${k} needs a value`);
      return argv[++i];
    };
    switch (k) {
      case '--runs': {
        const v = value();
        a.runs = Number(v);
        if (!Number.isInteger(a.runs) || a.runs < 1) fail(`--runs must be a whole number ≥ 1, got ${v}`);
        break;
      }
      case '--all': a.only = [...DATASETS]; break;
      case '--only': {
        a.only = [...new Set(value().split(',').map((s) => s.trim()).filter(Boolean))];
        const bad = a.only.filter((n) => !DATASETS.includes(n));
        if (bad.length || !a.only.length) fail(`--only takes datasets among ${DATASETS.join(', ')}; got ${bad.join(', ') || 'none'}`);
        break;
      }
      case '--pkg': a.pkg = value(); break;
      case '--native': a.native = value(); break;
      case '--paired': a.paired = value(); break;
      case '--csv': a.csv = value(); break;
      case '-h': case '--help':
        console.log('usage: node scripts/bench-wasm.mjs [--runs N] [--all] [--only facade,library] [--pkg dist/pkg] [--native native.csv | --paired target/release/paneling] [--csv wasm.csv]');
        process.exit(0);
      default: fail(`unknown argument ${k} (see --help)`);
    }
  }
  return a;
}

const median = (v) => {
  const s = [...v].sort((x, y) => x - y);
  const n = s.length;
  return n % 2 ? s[(n - 1) / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
};

const fmt = (x) => (x >= 100 ? x.toFixed(0) : x >= 10 ? x.toFixed(1) : x >= 0.01 ? x.toFixed(2) : x.toFixed(3));

/** case → stage → median seconds, from the native bench CSV. */
function readNative(path) {
  if (!existsSync(path)) fail(`${path}: no such file (write it with: paneling bench --csv ${path})`);
  const lines = readFileSync(path, 'utf8').trim().split('\n');
  const head = lines[0].split(',');
  const col = (name) => {
    const i = head.indexOf(name);
    if (i < 0) fail(`${path}: no column ${name} (expected the CSV of paneling bench --csv)`);
    return i;
  };
  const [c, s, m] = [col('case'), col('stage'), col('median_s')];
  const out = {};
  for (const [n, line] of lines.slice(1).entries()) {
    const f = line.split(',');
    const v = Number(f[m]);
    if (f.length !== head.length || !Number.isFinite(v)) fail(`${path}:${n + 2}: malformed row ${JSON.stringify(line)}`);
    (out[f[c]] ??= {})[f[s]] = v;
  }
  return out;
}

const args = parseArgs(process.argv.slice(2));
const js = resolve(args.pkg, 'paneling_worker.js');
const wasm = resolve(args.pkg, 'paneling_worker_bg.wasm');
if (!existsSync(js) || !existsSync(wasm)) fail(`${args.pkg}: no paneling_worker.js / paneling_worker_bg.wasm (build them with: bash scripts/build.sh)`);
if (args.native && args.paired) fail('give --native or --paired, not both');
if (args.paired && !existsSync(args.paired)) fail(`${args.paired}: no such binary (cargo build --release --features cli)`);
const native = args.native ? readNative(args.native) : args.paired ? {} : null;
const pairedRuns = {};

/** One native run of `name` by the paired binary: stage → seconds. */
function nativeRun(name) {
  const tmp = join(os.tmpdir(), `paneling-bench-paired-${process.pid}.csv`);
  try {
    execFileSync(args.paired, ['bench', '--only', name, '--runs', '1', '--csv', tmp], { stdio: ['ignore', 'ignore', 'inherit'] });
  } catch (e) {
    fail(`${args.paired} bench --only ${name} failed: ${e.message}`);
  }
  const r = readNative(tmp)[name];
  rmSync(tmp, { force: true });
  return r;
}

const mod = await import(pathToFileURL(js).href);
mod.initSync({ module: readFileSync(wasm) });

console.log(`machine: ${os.cpus()[0]?.model ?? 'unknown CPU'}, ${os.availableParallelism?.() ?? os.cpus().length} cores; Node ${process.version}; wasm ${wasm}`);
console.log(`runs: ${args.runs} per case (one thread: the worker)${args.paired ? `, each after one native run of ${args.paired} (paired)` : ''}; medians in seconds`);

const results = [];
for (const name of args.only) {
  const session = new mod.Session();
  const summary = JSON.parse(session.load_example(name));
  console.error(`bench-wasm ${name}: ${summary.layout_faces} panels, ${args.runs} run(s)`);
  const runs = [];
  for (let k = 0; k < args.runs; k++) {
    if (args.paired) (pairedRuns[name] ??= []).push(nativeRun(name));
    // A fresh load before every run after the first: the Session re-uses its problem (F's
    // samples) for a solve of the same input, which a native run builds every time.
    if (k > 0) session.load_example(name);
    let out;
    try {
      out = session.solve('{}', () => {});
    } catch (e) {
      const p = mod.last_panic?.();
      fail(`${name}: solve failed: ${e.message}${p ? ` (panic: ${p})` : ''}`);
    }
    const report = JSON.parse(out.slim);
    const seconds = report.seconds;
    console.error(`  run ${k + 1}/${args.runs}: total ${seconds.total.toFixed(3)} s (cost ${report.total_cost.toFixed(2)}, ${report.molds.length} molds, valid ${report.valid})`);
    runs.push(seconds);
  }
  session.free?.();
  const stat = {};
  for (const st of STAGES) {
    const v = runs.map((r) => r[st] ?? 0);
    stat[st] = { median: median(v), min: Math.min(...v), max: Math.max(...v) };
  }
  results.push({ name, panels: summary.layout_faces, runs: runs.length, stat });
  if (args.paired) {
    native[name] = {};
    for (const st of STAGES) native[name][st] = median(pairedRuns[name].map((r) => r[st] ?? 0));
  }
}

const row = (cells) => `| ${cells.join(' | ')} |`;
console.log('');
console.log(row(['case', 'panels', 'runs', ...STAGES]));
console.log(`|---|---:|---:|${'---:|'.repeat(STAGES.length)}`);
for (const r of results) console.log(row([`${r.name} (wasm)`, r.panels, r.runs, ...STAGES.map((s) => fmt(r.stat[s].median))]));
if (native) {
  for (const r of results) {
    const n = native[r.name];
    if (!n) {
      console.log(row([`${r.name} (native)`, r.panels, '', ...STAGES.map(() => '–')]));
      continue;
    }
    console.log(row([`${r.name} (native)`, r.panels, '', ...STAGES.map((s) => (s in n ? fmt(n[s]) : '–'))]));
    console.log(row([`${r.name} wasm/native`, '', '', ...STAGES.map((s) => (n[s] > 0 ? `${(r.stat[s].median / n[s]).toFixed(2)}×` : '–'))]));
  }
  const missing = results.filter((r) => !native[r.name]).map((r) => r.name);
  if (missing.length) console.log(`\nno native row for ${missing.join(', ')} in ${args.native} (run paneling bench --only ${missing.join(',')} --csv ...)`);
}
if (args.csv) {
  let csv = 'case,panels,stage,median_s,min_s,max_s,runs\n';
  for (const r of results) for (const s of STAGES) {
    const x = r.stat[s];
    csv += `${r.name},${r.panels},${s},${x.median.toFixed(6)},${x.min.toFixed(6)},${x.max.toFixed(6)},${r.runs}\n`;
  }
  writeFileSync(args.csv, csv);
  console.error(`csv: ${args.csv}`);
}
