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

export const loadSession = () => tx('readonly', (s) => s.get(KEY)).catch(() => null);
export const saveSession = (value) => tx('readwrite', (s) => s.put(value, KEY));
export const clearSession = () => tx('readwrite', (s) => s.delete(KEY));
