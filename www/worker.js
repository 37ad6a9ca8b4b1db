// Module web worker: runs the solver wasm (the worker build, no renderer).
// Protocol (page → worker): {id, type: 'load-example', name} | {id, type: 'load-files', files:
// [{name, bytes}], roles} | {id, type: 'solve', options} | {id, type: 'export', format, options}
// | {id, type: 'debug-panic'}. Cancel is the page terminating this worker.
// Worker → page: {type: 'ready'} | {id, type: 'progress', stage, fraction} | {id, type:
// 'loaded', summary, geometry} | {id, type: 'result', report (JSON bytes), slim (JSON text of
// the report without seams and interior points), seams, geometry, ms} | {id, type:
// 'exported', data} | {id, type: 'error', message, panic}. Geometry arrays are transferred.
import init, { Session, last_panic, debug_panic } from './pkg/paneling_worker.js';

const ready = init({ module_or_path: new URL('./pkg/paneling_worker_bg.wasm', import.meta.url) });
let session = null;

function buffers(geometry) {
  const list = [];
  const walk = (o) => {
    for (const v of Object.values(o)) {
      if (ArrayBuffer.isView(v)) list.push(v.buffer);
      else if (v && typeof v === 'object') walk(v);
    }
  };
  walk(geometry);
  return list;
}

async function handle(m) {
  await ready;
  session ??= new Session();
  const post = (msg, transfer = []) => self.postMessage({ id: m.id, ...msg }, transfer);
  switch (m.type) {
    case 'load-example':
    case 'load-files': {
      let summary;
      if (m.type === 'load-example') summary = session.load_example(m.name);
      else {
        for (const f of m.files) session.add_file(f.name, new Uint8Array(f.bytes));
        summary = session.load_files(m.roles?.surface ?? undefined, m.roles?.layout ?? undefined);
      }
      const geometry = session.input_geometry();
      post({ type: 'loaded', summary: JSON.parse(summary), geometry }, buffers(geometry));
      break;
    }
    case 'solve': {
      const t0 = performance.now();
      const r = session.solve(JSON.stringify(m.options ?? {}), (stage, fraction) =>
        post({ type: 'progress', stage, fraction }));
      post({ type: 'result', report: r.report, slim: r.slim, seams: r.seams, geometry: r.geometry, ms: performance.now() - t0 },
        [r.report.buffer, ...buffers(r.geometry)]);
      break;
    }
    case 'export': {
      const data = session.export(m.format, JSON.stringify(m.options ?? {}));
      post({ type: 'exported', data }, ArrayBuffer.isView(data) ? [data.buffer] : []);
      break;
    }
    case 'debug-panic':
      debug_panic();
      break;
    default:
      throw new Error(`unknown message ${m.type}`);
  }
}

self.onmessage = (e) => {
  handle(e.data).catch((err) => {
    let panic = null;
    try { panic = last_panic(); } catch { /* the instance may be gone */ }
    const message = panic ? `the solver crashed: ${panic}` : String(err?.message ?? err);
    self.postMessage({ id: e.data.id, type: 'error', message, panic: !!panic });
  });
};

ready.then(() => self.postMessage({ type: 'ready' }),
  (err) => self.postMessage({ type: 'error', message: `cannot start the solver: ${err?.message ?? err}`, panic: true }));
