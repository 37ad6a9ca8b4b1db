// What the Node tests that hold the worker wasm against the native CLI share: the worker build
// from dist/ (the one the page ships) loaded with wasm-bindgen's initSync, the native CLI (dev
// profile, as `cargo test` leaves it; a no-op build when up to date) and a scratch folder.
// `setup(prefix)` registers the before/after hooks and returns an object filled in by them.
import { before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

export const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const pkg = path.join(root, 'dist/pkg');

/// {wasm, dir, native(...args)}: `native` runs the CLI in `dir`.
export function setup(prefix) {
  const env = { wasm: null, dir: null, native: null };
  before(async () => {
    assert.ok(fs.existsSync(path.join(pkg, 'paneling_worker_bg.wasm')), 'dist/pkg missing: run `npm run build` first');
    env.wasm = await import(path.join(pkg, 'paneling_worker.js'));
    env.wasm.initSync({ module: fs.readFileSync(path.join(pkg, 'paneling_worker_bg.wasm')) });
    execFileSync('cargo', ['build', '--quiet', '--bin', 'paneling'], { cwd: root, stdio: ['ignore', 'inherit', 'inherit'] });
    const bin = path.join(process.env.CARGO_TARGET_DIR ?? path.join(root, 'target'), 'debug', 'paneling');
    env.dir = fs.mkdtempSync(path.join(os.tmpdir(), prefix));
    env.native = (...args) => execFileSync(bin, args, { cwd: env.dir, stdio: ['ignore', 'ignore', 'pipe'] });
  });
  after(() => { if (env.dir) fs.rmSync(env.dir, { recursive: true, force: true }); });
  return env;
}
