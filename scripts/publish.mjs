#!/usr/bin/env node
// `npm run publish -- PROJECT.json --out DIR [--title T] [--notes N] [--currency C]
// [--cost-factor F] [--kink-deg 0.5,1,2,4] [--divergence-mm 3,10] [--zip FILE.zip]`
//
// Writes the published demo of SPEC section 9 into DIR (the same site the page's Publish…
// zips): the built page from dist/ (scripts/build.sh; index.html with the published marker),
// the project as model.paneling.json (its `presentation` object updated from --title, --notes,
// --currency, --cost-factor) and its frontier from the native CLI (`target/release/paneling
// frontier`, the monotone frontier of SPEC section 8) as frontier.json, and the opening frame
// (www/opening.js: the render geometry of the point the site opens on) as opening.bin, built by
// dist/'s worker wasm loaded here in Node. --zip also writes the folder as one zip (fflate).
// Exit status: 0 done, 1 bad input, 2 usage error.
import fs from 'node:fs';
import path from 'node:path';
import { spawnSync } from 'node:child_process';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { zipSync } from 'fflate';
import { publishedIndex, pickPoint, MODEL_FILE, FRONTIER_FILE, FILES_LIST } from '../www/site.js';
import { encodeOpening, OPENING_FILE } from '../www/opening.js';
import { pointOptions } from '../www/frontier.js';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const USAGE = 'usage: npm run publish -- PROJECT.json --out DIR [--title T] [--notes N] [--currency C] [--cost-factor F] [--kink-deg LIST] [--divergence-mm LIST] [--zip FILE.zip] [--dist DIR] [--cli PATH]';

function die(code, message) {
  process.stderr.write(`publish: ${message}\n`);
  process.exit(code);
}

function parseArgs(argv) {
  const o = { kink: '0.5,1,2,4', divergence: null, dist: process.env.PANELING_DIST ?? path.join(root, 'dist'), cli: path.join(root, 'target/release/paneling') };
  const names = { '--out': 'out', '--title': 'title', '--notes': 'notes', '--currency': 'currency', '--cost-factor': 'costFactor',
    '--kink-deg': 'kink', '--divergence-mm': 'divergence', '--zip': 'zip', '--dist': 'dist', '--cli': 'cli' };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === '-h' || a === '--help') { process.stdout.write(`${USAGE}\n`); process.exit(0); }
    if (names[a]) {
      if (i + 1 >= argv.length) die(2, `${a} needs a value\n${USAGE}`);
      o[names[a]] = argv[++i];
    } else if (a.startsWith('--')) die(2, `unknown option ${a}\n${USAGE}`);
    else if (o.project) die(2, `one project only (got ${o.project} and ${a})\n${USAGE}`);
    else o.project = a;
  }
  if (!o.project) die(2, `no PROJECT.json given\n${USAGE}`);
  if (!o.out) die(2, `no --out DIR given\n${USAGE}`);
  for (const [flag, v] of [['--kink-deg', o.kink], ['--divergence-mm', o.divergence]]) {
    if (v != null && !v.split(',').every((x) => Number(x) > 0)) die(2, `${flag} must be positive numbers separated by commas, got "${v}"`);
  }
  if (o.costFactor != null && !(Number(o.costFactor) > 0)) die(2, `--cost-factor must be a positive number, got "${o.costFactor}"`);
  return o;
}

function readProject(file) {
  let text;
  try { text = fs.readFileSync(file, 'utf8'); } catch (e) { die(1, `${file}: cannot read it (${e.code ?? e.message})`); }
  let project;
  try { project = JSON.parse(text); } catch (e) { die(1, `${file}: not valid JSON (${e.message})`); }
  if (project?.format !== 'paneling-project') die(1, `${file}: not a paneling project (format ${JSON.stringify(project?.format)})`);
  return project;
}

/// Runs the native CLI's frontier on `file`; returns the frontier object.
function nativeFrontier(o, file, out) {
  if (!fs.existsSync(o.cli)) die(1, `${o.cli} is missing: run \`cargo build --release\` first`);
  const args = ['frontier', file, '--kink-deg', o.kink, '--out', out];
  if (o.divergence) args.push('--divergence-mm', o.divergence);
  process.stderr.write(`publish: ${path.relative(root, o.cli)} ${args.join(' ')}\n`);
  const r = spawnSync(o.cli, args, { stdio: ['ignore', 'inherit', 'inherit'] });
  if (r.error) die(1, `cannot run ${o.cli}: ${r.error.message}`);
  if (r.status !== 0) die(r.status === 2 ? 2 : 1, `the frontier failed (exit ${r.status}); see above`);
  return JSON.parse(fs.readFileSync(out, 'utf8'));
}

/// The opening frame of the frontier point the site opens on (the one at the model's
/// thresholds, as the page picks it), from dist/'s worker wasm: the page's own evaluation.
async function openingFrame(o, modelPath, frontier, presentation) {
  const pkg = path.join(o.dist, 'pkg');
  const js = path.join(pkg, 'paneling_worker.js');
  if (!fs.existsSync(js)) die(1, `${js} is missing: build the page first (npm run build)`);
  const wasm = await import(pathToFileURL(js).href);
  wasm.initSync({ module: fs.readFileSync(path.join(pkg, 'paneling_worker_bg.wasm')) });
  const s = new wasm.Session();
  try {
    s.add_file(MODEL_FILE, new Uint8Array(fs.readFileSync(modelPath)));
    const summary = JSON.parse(s.load_files(undefined, undefined));
    const pt = pickPoint(frontier.points, summary.thresholds);
    if (!pt) die(1, `${FRONTIER_FILE} has no valid point to open on`);
    const presets = Object.fromEntries((summary.presets ?? []).map((t) => [t.name, t]));
    const r = s.show_paneling(JSON.stringify(frontier.panelings[pt.paneling]), JSON.stringify(pointOptions(frontier, pt, presets)));
    return encodeOpening({ project_hash: frontier.project_hash, model: new Uint8Array(fs.readFileSync(modelPath)),
      presentation, point: pt, report: r.slim, geometry: r.geometry });
  } catch (e) {
    die(1, `the opening frame: ${e.message ?? e}`);
  } finally {
    s.free();
  }
}

async function main() {
  const o = parseArgs(process.argv.slice(2));
  const listFile = path.join(o.dist, FILES_LIST);
  if (!fs.existsSync(listFile)) die(1, `${listFile} is missing: build the page first (npm run build)`);
  const project = readProject(o.project);
  const pres = { ...(project.presentation ?? {}) };
  if (o.title != null) pres.title = o.title;
  if (o.notes != null) pres.notes = o.notes;
  if (o.currency != null) pres.currency = o.currency;
  if (o.costFactor != null) pres.cost_factor = Number(o.costFactor);
  if (Object.keys(pres).length) project.presentation = pres;

  fs.mkdirSync(o.out, { recursive: true });
  const out = path.resolve(o.out);
  // The model first (the CLI reads it, so its errors name the published file), then the frontier.
  const modelPath = path.join(out, MODEL_FILE);
  fs.writeFileSync(modelPath, JSON.stringify(project));
  const frontier = nativeFrontier(o, modelPath, path.join(out, FRONTIER_FILE));
  fs.writeFileSync(path.join(out, OPENING_FILE), await openingFrame(o, modelPath, frontier, project.presentation ?? null));

  // The list goes along: a published site can be published again from its page.
  const files = [FILES_LIST, ...JSON.parse(fs.readFileSync(listFile, 'utf8')).filter((n) => n !== MODEL_FILE && n !== FRONTIER_FILE && n !== OPENING_FILE)];
  for (const n of files) {
    const dst = path.join(out, n);
    fs.mkdirSync(path.dirname(dst), { recursive: true });
    if (n === 'index.html') fs.writeFileSync(dst, publishedIndex(fs.readFileSync(path.join(o.dist, n), 'utf8'), pres.title));
    else fs.copyFileSync(path.join(o.dist, n), dst);
  }
  process.stderr.write(`publish: ${files.length + 3} files in ${o.out}\n`);
  if (o.zip) {
    const entries = {};
    for (const n of [...files, MODEL_FILE, FRONTIER_FILE, OPENING_FILE]) entries[n] = new Uint8Array(fs.readFileSync(path.join(out, n)));
    const zip = zipSync(entries, { level: 6 });
    fs.writeFileSync(o.zip, zip);
    process.stderr.write(`publish: ${o.zip}: ${zip.length} bytes\n`);
  }
}

await main();
