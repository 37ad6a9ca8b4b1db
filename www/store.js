// Session autosave in IndexedDB: the input (example name or file bytes), the options, the view,
// the last result (report + render geometry) and the model's frontier (FRONTIER.json's object),
// restored on reload.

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
// 10 000-panel result as typed arrays; a Blob is written off that thread. Making a Blob copies
// its bytes (~140 ms for that result's arrays together), so each is made in a task of its own,
// and the worker sends the report's Blob ready-made (`{blobOf, blob}`, passed through as is).
const BLOB_BYTES = 1 << 20;
const TYPED = { Float32Array, Float64Array, Uint32Array, Int32Array, Uint16Array, Uint8Array };
const nextTask = () => new Promise((resolve) => setTimeout(resolve, 0));

async function pack(v) {
  if (ArrayBuffer.isView(v) && v.byteLength > BLOB_BYTES && TYPED[v.constructor.name]) {
    await nextTask();
    return { blobOf: v.constructor.name, blob: new Blob([v]) };
  }
  if (Array.isArray(v)) {
    const out = [];
    for (const x of v) out.push(await pack(x));
    return out;
  }
  if (v && typeof v === 'object' && Object.getPrototypeOf(v) === Object.prototype) {
    const out = {};
    for (const [k, x] of Object.entries(v)) out[k] = await pack(x);
    return out;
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
// Saves run one after the other, so a slow one (big Blobs) cannot overwrite a later one.
let saving = Promise.resolve();
export const saveSession = (value) => {
  const done = saving.catch(() => {}).then(() => pack(value)).then((v) => tx('readwrite', (s) => s.put(v, KEY)));
  saving = done;
  return done;
};
export const clearSession = () => tx('readwrite', (s) => s.delete(KEY));
