// Module worker for the page's Rhino files (www/rhino.js): reading a `.3dm` (meshing its NURBS,
// welding, checking the layout) and writing one run here, off the page's thread.
// Page → worker: {id, op: 'import', name, bytes, options} | {id, op: 'export', report (JSON
// bytes), panelsObj}. Worker → page: {id, bytes, message} | {id, error}.
import { projectFrom3dm, reportTo3dm } from './rhino.js';

self.onmessage = async (e) => {
  const m = e.data;
  try {
    if (m.op === 'import') {
      const { project, message } = await projectFrom3dm(m.name, new Uint8Array(m.bytes), m.options);
      const bytes = new TextEncoder().encode(JSON.stringify(project));
      self.postMessage({ id: m.id, bytes: bytes.buffer, message }, [bytes.buffer]);
    } else if (m.op === 'export') {
      const report = JSON.parse(new TextDecoder().decode(m.report));
      const bytes = await reportTo3dm(report, m.panelsObj);
      self.postMessage({ id: m.id, bytes: bytes.buffer }, [bytes.buffer]);
    } else {
      throw new Error(`unknown Rhino worker operation ${m.op}`);
    }
  } catch (err) {
    self.postMessage({ id: m.id, error: String(err?.message ?? err) });
  }
};
