// A small key-value store in IndexedDB, for what is too big for localStorage: the last
// solved path (typed arrays) and imported outlines and images (Blobs). Every call
// resolves, never rejects: without IndexedDB nothing is kept, and the app still works.
const DB = 'actual-morph';
const STORE = 'kv';

let opening: Promise<IDBDatabase | null> | null = null;

function db(): Promise<IDBDatabase | null> {
  opening ??= new Promise((resolve) => {
    try {
      const req = indexedDB.open(DB, 1);
      req.onupgradeneeded = () => req.result.createObjectStore(STORE);
      req.onsuccess = () => resolve(req.result);
      req.onerror = () => resolve(null);
      req.onblocked = () => resolve(null);
    } catch {
      resolve(null);
    }
  });
  return opening;
}

function run<T>(mode: IDBTransactionMode, f: (s: IDBObjectStore) => IDBRequest<T>): Promise<T | undefined> {
  return db().then(
    (d) =>
      new Promise<T | undefined>((resolve) => {
        if (!d) return resolve(undefined);
        try {
          const tx = d.transaction(STORE, mode);
          const req = f(tx.objectStore(STORE));
          tx.oncomplete = () => resolve(req.result);
          tx.onerror = tx.onabort = () => resolve(undefined);
        } catch {
          resolve(undefined);
        }
      }),
  );
}

export async function get<T>(key: string): Promise<T | null> {
  return ((await run('readonly', (s) => s.get(key))) as T | undefined) ?? null;
}

/** Store `value` under `key` (null deletes); true if it was written. */
export async function put(key: string, value: unknown): Promise<boolean> {
  const r = await run<IDBValidKey | undefined>(
    'readwrite',
    (s) => (value === null ? s.delete(key) : s.put(value, key)) as IDBRequest<IDBValidKey | undefined>,
  );
  return r !== undefined || value === null;
}
