// How much one solve slows down while another runs beside it: the page's workers each run a
// wasm instance of their own, and on two cores a solve over two workers gains only what two
// solves side by side keep of their speed. Each round times a solve alone, then two at once:
// the worker wasm (dist/pkg, as the page's workers load it) in Node worker threads, each with a
// warm-up solve first (so that V8 has tiered the code up), and with --native BIN the same with
// two `BIN --threads 1 solve` processes. Prints every time, the medians and the ratio
// (pair / alone: 1.00 is no slowdown).
//
//   node scripts/bench-concurrency.mjs [--example facade|tower|library] [--runs 5] [--pkg dist/pkg] [--native target/release/paneling]
//
// After `bash scripts/build.sh` (and `cargo build --release --features cli` for --native).

import { Worker, isMainThread, parentPort, workerData } from 'node:worker_threads';
import { execFile } from 'node:child_process';
import { readFileSync, existsSync, mkdtempSync, rmSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import { tmpdir } from 'node:os';

const EXAMPLES = ['facade', 'tower', 'library'];

function parse(argv) {
  const o = { example: 'facade', runs: 5, pkg: 'dist/pkg', native: null };
  const usage = 'usage: node scripts/bench-concurrency.mjs [--example facade|tower|library] [--runs 5] [--pkg dist/pkg] [--native target/release/paneling]';
  for (let i = 0; i < argv.length; i++) {
    const v = () => { if (i + 1 >= argv.length) throw new Error(`${argv[i]} needs a value\n${usage}`); return argv[++i]; };
    switch (argv[i]) {
      case '--example': o.example = v(); break;
      case '--runs': o.runs = Number(v()); break;
      case '--pkg': o.pkg = v(); break;
      case '--native': o.native = v(); break;
      case '-h': case '--help': console.log(usage); process.exit(0);
      default: throw new Error(`unknown argument ${argv[i]}\n${usage}`);
    }
  }
  if (!EXAMPLES.includes(o.example)) throw new Error(`--example must be one of ${EXAMPLES.join(', ')}`);
  if (!(Number.isInteger(o.runs) && o.runs >= 1)) throw new Error('--runs must be a whole number ≥ 1');
  return o;
}

const median = (v) => {
  const s = [...v].sort((a, b) => a - b);
  return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
};

/** In a worker thread: load the wasm, solve once to warm up, then time one solve (seconds). */
async function workerMain({ pkg, example }) {
  const mod = await import(pathToFileURL(join(pkg, 'paneling_worker.js')).href);
  mod.initSync({ module: readFileSync(join(pkg, 'paneling_worker_bg.wasm')) });
  const session = new mod.Session();
  session.load_example(example);
  session.solve('{}', () => {});
  session.load_example(example);
  session.prepare();
  const t = performance.now();
  session.solve('{}', () => {});
  parentPort.postMessage((performance.now() - t) / 1000);
}

/** `n` wasm solves at once, each in a worker thread of its own: their seconds. */
function wasmAtOnce(n, pkg, example) {
  return Promise.all(Array.from({ length: n }, () => new Promise((res, rej) => {
    const w = new Worker(new URL(import.meta.url), { workerData: { pkg, example } });
    w.once('message', (s) => { res(s); w.terminate(); });
    w.once('error', rej);
  })));
}

/** `n` native single-threaded solves at once, each a process: the reports' total seconds. */
function nativeAtOnce(n, bin, project, dir) {
  return Promise.all(Array.from({ length: n }, (_, k) => new Promise((res, rej) => {
    const out = join(dir, `report-${k}.json`);
    execFile(bin, ['--threads', '1', 'solve', project, '--out', out], (e) => {
      if (e) return rej(e);
      res(JSON.parse(readFileSync(out, 'utf8')).seconds.total);
    });
  })));
}

async function main() {
  const o = parse(process.argv.slice(2));
  const pkg = resolve(o.pkg);
  if (!existsSync(join(pkg, 'paneling_worker_bg.wasm'))) throw new Error(`${pkg}: no worker wasm (run bash scripts/build.sh)`);
  let dir = null, project = null;
  if (o.native) {
    dir = mkdtempSync(join(tmpdir(), 'paneling-concurrency-'));
    await new Promise((res, rej) => execFile(o.native, ['example', o.example, '--out', dir], (e) => (e ? rej(e) : res())));
    project = join(dir, 'project.paneling.json');
  }
  const kinds = [['wasm', (n) => wasmAtOnce(n, pkg, o.example)]];
  if (o.native) kinds.push(['native', (n) => nativeAtOnce(n, o.native, project, dir)]);
  const got = Object.fromEntries(kinds.map(([k]) => [k, { alone: [], pair: [] }]));
  const f = (x) => x.toFixed(2);
  for (let r = 1; r <= o.runs; r++) {
    for (const [kind, atOnce] of kinds) {
      const [alone] = await atOnce(1);
      const pair = await atOnce(2);
      got[kind].alone.push(alone);
      got[kind].pair.push(...pair);
      console.log(`# ${o.example} ${kind}, round ${r}: alone ${f(alone)} s, two at once ${pair.map(f).join(' s and ')} s`);
    }
  }
  for (const [kind] of kinds) {
    const a = median(got[kind].alone), p = median(got[kind].pair);
    console.log(`# ${o.example} ${kind}, medians over ${o.runs} rounds: alone ${f(a)} s, two at once ${f(p)} s (${(p / a).toFixed(2)}×)`);
  }
  if (dir) rmSync(dir, { recursive: true, force: true });
}

if (isMainThread) {
  main().catch((e) => { console.error(`error: ${e.message}`); process.exit(2); });
} else {
  await workerMain(workerData);
}
