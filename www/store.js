// Session autosave in IndexedDB: the input (example name or file bytes), the options, the view
// and the last result (report + render geometry), restored on reload.

const DB = 'paneling', STORE = 'session', KEY = 'last';

function open() {
  return new Promise((resolve, reject) => {
    const r = indexedDB.open(DB, 1);
    r.onupgradeneeded = () => r.result.createObjectStore(STORE);
    r.onsuccess = () => resolve(r.result);
    r.onerror = () => reject(r.error);
  });
}

function tx(mode, f) {
  return open().then((db) => new Promise((resolve, reject) => {
    const t = db.transaction(STORE, mode);
    const req = f(t.objectStore(STORE));
    t.oncomplete = () => { db.close(); resolve(req?.result); };
    t.onerror = t.onabort = () => { db.close(); reject(t.error); };
  }));
}

// Typed arrays above BLOB_BYTES (a big result's report bytes and render geometry) are stored as
// Blobs: IndexedDB's put clones its value on the page's thread in one task, ~300 ms for a
// 10 000-panel result as typed arrays; a Blob is copied once and written off that thread.
const BLOB_BYTES = 1 << 20;
const TYPED = { Float32Array, Float64Array, Uint32Array, Int32Array, Uint16Array, Uint8Array };

function pack(v) {
  if (ArrayBuffer.isView(v) && v.byteLength > BLOB_BYTES && TYPED[v.constructor.name]) {
    return { blobOf: v.constructor.name, blob: new Blob([v]) };
  }
  if (Array.isArray(v)) return v.map(pack);
  if (v && typeof v === 'object' && Object.getPrototypeOf(v) === Object.prototype) {
    return Object.fromEntries(Object.entries(v).map(([k, x]) => [k, pack(x)]));
  }
  return v;
}

async function unpack(v) {
  if (v instanceof Object && v.blob instanceof Blob && TYPED[v.blobOf]) return new TYPED[v.blobOf](await v.blob.arrayBuffer());
  if (Array.isArray(v)) return Promise.all(v.map(unpack));
  if (v && typeof v === 'object' && Object.getPrototypeOf(v) === Object.prototype) {
    const out = {};
    for (const [k, x] of Object.entries(v)) out[k] = await unpack(x);
    return out;
  }
  return v;
}

export const loadSession = () => tx('readonly', (s) => s.get(KEY)).then(unpack).catch(() => null);
export const saveSession = (value) => tx('readwrite', (s) => s.put(pack(value), KEY));
export const clearSession = () => tx('readwrite', (s) => s.delete(KEY));
