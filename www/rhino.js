// Rhino files (SPEC section 10), in the page and in Node (scripts/convert.mjs): a `.3dm` → a
// Paneling project (section 1), and a report + the solver's panel meshes → a `.3dm`. rhino3dm
// (OpenNURBS in wasm, ~2.7 MB) is loaded only when first needed: in the page from
// `vendor/rhino3dm.module.js` next to this file (scripts/build.sh copies it and its wasm into
// dist/, so no request leaves the origin), in Node from node_modules. The page runs both
// directions in a module worker (www/rhino-worker.js; `rhinoInput`, `rhinoExport`), so that
// meshing a large model never blocks its thread.
import { readModel } from './rhino-import.js';
import { writeModel } from './rhino-export.js';

let loading = null;

/// The rhino3dm module (started once).
export function rhino3dm() {
  const node = typeof window === 'undefined' && !!globalThis.process?.versions?.node;
  loading ??= (node ? import('../node_modules/rhino3dm/rhino3dm.module.js') : import('./vendor/rhino3dm.module.js'))
    .then((m) => m.default())
    .catch((e) => {
      loading = null;
      // rhino3dm's bindings (embind) build functions with `new Function`: a page whose
      // Content-Security-Policy lacks 'unsafe-eval' refuses that.
      const csp = e instanceof EvalError || /unsafe-eval|Content Security Policy/i.test(e?.message ?? '');
      throw new Error(csp
        ? `cannot start rhino3dm: this page's Content-Security-Policy forbids what it needs ('unsafe-eval' in script-src) (${e.message})`
        : `cannot start rhino3dm: ${e?.message ?? e}`);
    });
  return loading;
}

export const isRhinoFile = (name) => /\.3dm$/i.test(name ?? '');

/// A `.3dm` file's bytes → {project (SPEC section 1), message (what was taken from where, and the
/// chord error reached where NURBS were meshed), details}. `options`: thresholds etc. for the
/// project ({kink_deg, divergence_mm, deviation_mm, costs, types, sharp_auto_deg}); the
/// surface is meshed for these thresholds. Throws an Error naming the file and the object.
export async function projectFrom3dm(name, bytes, options = {}) {
  const rh = await rhino3dm();
  return readModel(rh, name, bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes), options);
}

/// A report (SPEC section 6) and the solver's panels OBJ (section 6: one `o panel_<id>` per
/// panel) → the `.3dm` bytes of section 10.
export async function reportTo3dm(report, panelsObj) {
  const rh = await rhino3dm();
  return writeModel(rh, report, panelsObj);
}

let worker = null;
let nextId = 1;
const waiting = new Map();

/// Runs `msg` in the page's Rhino worker (www/rhino-worker.js, started on first use): a large
/// model is read or written without blocking the page. Resolves to the worker's reply.
function inWorker(msg, transfer = []) {
  if (!worker) {
    worker = new Worker(new URL('./rhino-worker.js', import.meta.url), { type: 'module' });
    worker.onmessage = (e) => {
      const w = waiting.get(e.data.id);
      if (!w) return;
      waiting.delete(e.data.id);
      if (e.data.error) w.reject(new Error(e.data.error)); else w.resolve(e.data);
    };
    worker.onerror = (e) => {
      e.preventDefault?.();
      const err = new Error(`the Rhino file worker failed: ${e.message || 'script error'}`);
      for (const w of waiting.values()) w.reject(err);
      waiting.clear();
      worker.terminate();
      worker = null;
    };
  }
  const id = nextId++;
  return new Promise((resolve, reject) => {
    waiting.set(id, { resolve, reject });
    worker.postMessage({ ...msg, id }, transfer);
  });
}

/// The page's load of dropped files holding a `.3dm`: one file alone → the project file the
/// worker loads ({name, bytes}) and the message to show.
export async function rhinoInput(files, options) {
  const list = [...files];
  if (list.length !== 1) {
    throw new Error(`drop a .3dm file alone (it holds the surface and the layout); got ${list.length} files: ${list.map((f) => f.name).join(', ')}`);
  }
  const f = list[0];
  const bytes = await f.arrayBuffer();
  const r = await inWorker({ op: 'import', name: f.name, bytes, options: JSON.parse(JSON.stringify(options ?? {})) }, [bytes]);
  // Named after the model (`model.json`): the page's exports are then `model.report.json`, `model.3dm`, ...
  return { file: { name: f.name.replace(/\.3dm$/i, '.json'), bytes: r.bytes }, message: r.message };
}

/// The page's 3dm export: the report's JSON bytes and the worker's panels OBJ → the `.3dm` bytes.
export async function rhinoExport(reportBytes, panelsObj) {
  const report = new Uint8Array(reportBytes).slice();
  return new Uint8Array((await inWorker({ op: 'export', report, panelsObj }, [report.buffer])).bytes);
}
