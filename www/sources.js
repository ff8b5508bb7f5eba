// Where samples come from: files (picker, drag-and-drop, paste), Web Serial, and the
// IndexedDB store that keeps a serial capture through a reload, a crash or an unplugged cable.
// No parsing here: text goes to the wasm API (parseTable / parseSerial) unchanged.

/** Read a File as text, reporting progress (0..1) for big files. */
export function readFileText(file, onProgress = () => {}) {
  return new Promise((resolve, reject) => {
    const r = new FileReader();
    r.onprogress = (ev) => { if (ev.lengthComputable) onProgress(ev.loaded / ev.total); };
    r.onload = () => { onProgress(1); resolve(String(r.result)); };
    r.onerror = () => reject(new Error(`cannot read ${file.name}: ${r.error && r.error.message}`));
    r.readAsText(file);
  });
}

/**
 * Wire a drop zone: its file input, drag-and-drop of a file, and paste of text or a file.
 * onFile(file) for files, onText(name, text) for pasted text.
 */
export function wireDropZone(zone, input, { onFile, onText }) {
  input.addEventListener('change', () => {
    const f = input.files && input.files[0];
    if (f) onFile(f);
    input.value = '';
  });
  zone.addEventListener('dragover', (ev) => { ev.preventDefault(); zone.classList.add('over'); });
  zone.addEventListener('dragleave', () => zone.classList.remove('over'));
  zone.addEventListener('drop', (ev) => {
    ev.preventDefault();
    zone.classList.remove('over');
    const dt = ev.dataTransfer;
    if (dt.files && dt.files.length) onFile(dt.files[0]);
    else {
      const text = dt.getData('text/plain');
      if (text) onText('dropped text', text);
    }
  });
  zone.addEventListener('paste', (ev) => {
    const cd = ev.clipboardData;
    if (!cd) return;
    if (cd.files && cd.files.length) { ev.preventDefault(); onFile(cd.files[0]); return; }
    const text = cd.getData('text/plain');
    if (text) { ev.preventDefault(); onText('pasted text', text); }
  });
}

// ------------------------------------------------------------------ IndexedDB capture store

const DB_NAME = 'fluxcal';
const DB_VERSION = 1;

function req(r) {
  return new Promise((resolve, reject) => { r.onsuccess = () => resolve(r.result); r.onerror = () => reject(r.error); });
}
function done(tx) {
  return new Promise((resolve, reject) => {
    tx.oncomplete = () => resolve();
    tx.onerror = () => reject(tx.error);
    tx.onabort = () => reject(tx.error || new Error('IndexedDB transaction aborted'));
  });
}

export class CaptureStore {
  static async open() {
    if (typeof indexedDB === 'undefined') return null;
    const open = indexedDB.open(DB_NAME, DB_VERSION);
    open.onupgradeneeded = () => {
      const db = open.result;
      db.createObjectStore('captures', { keyPath: 'id' });
      const batches = db.createObjectStore('batches', { autoIncrement: true });
      batches.createIndex('capture', 'capture');
    };
    const db = await req(open);
    return new CaptureStore(db);
  }
  constructor(db) { this.db = db; }

  /** The most recent capture with its samples, or null. */
  async latest() {
    const tx = this.db.transaction(['captures', 'batches'], 'readonly');
    const metas = await req(tx.objectStore('captures').getAll());
    if (!metas.length) return null;
    metas.sort((a, b) => b.startedAt - a.startedAt);
    const meta = metas[0];
    const batches = await req(tx.objectStore('batches').index('capture').getAll(IDBKeyRange.only(meta.id)));
    return { meta, batches };
  }

  async create(meta) {
    const tx = this.db.transaction('captures', 'readwrite');
    tx.objectStore('captures').put(meta);
    await done(tx);
  }

  /** One transaction: the batch of new samples and the capture's updated meta. */
  async append(meta, batch) {
    const tx = this.db.transaction(['captures', 'batches'], 'readwrite');
    if (batch) tx.objectStore('batches').add({ capture: meta.id, ...batch });
    tx.objectStore('captures').put(meta);
    await done(tx);
  }

  async remove(id) {
    const tx = this.db.transaction(['captures', 'batches'], 'readwrite');
    tx.objectStore('captures').delete(id);
    const idx = tx.objectStore('batches').index('capture');
    const keys = await req(idx.getAllKeys(IDBKeyRange.only(id)));
    for (const k of keys) tx.objectStore('batches').delete(k);
    await done(tx);
  }
}

// ------------------------------------------------------------------ Web Serial capture

export const serialSupported = () => typeof navigator !== 'undefined' && 'serial' in navigator && !!navigator.serial;


/**
 * A serial capture: reads the port, hands text to parseSerial, keeps the samples and stores
 * them in IndexedDB in batches. Reconnecting continues the same capture.
 */
export class SerialCapture {
  /**
   * @param {object} o
   * @param {Function} o.parseSerial  the wasm API's parseSerial
   * @param {CaptureStore|null} o.store
   * @param {Function} o.onUpdate     called (throttled by the caller) after new samples
   * @param {Function} o.onStatus     called with (state, text)
   */
  constructor({ parseSerial, store, onUpdate, onStatus }) {
    Object.assign(this, { parseSerial, store, onUpdate, onStatus });
    this.meta = null;
    this.x = []; this.y = []; this.z = []; this.t = [];
    this.rejected = [];
    this.pending = null;
    this.flushTimer = null;
    this.port = null;
    this.reader = null;
    this.paused = false;
    this.stopping = false;
    this.arrivals = []; // [ms, samples] for the rate display
  }

  get count() { return this.x.length; }
  get connected() { return !!this.port; }

  /** Load the latest stored capture (after a reload or a crash). */
  async restore() {
    if (!this.store) return false;
    const got = await this.store.latest();
    if (!got) return false;
    this.meta = got.meta;
    for (const b of got.batches) {
      for (let i = 0; i < b.x.length; i++) {
        this.x.push(b.x[i]); this.y.push(b.y[i]); this.z.push(b.z[i]); this.t.push(b.t[i]);
      }
    }
    this.rejected = got.meta.rejected || [];
    return true;
  }

  async #ensureCapture(settings) {
    if (this.meta) {
      this.meta.settings = settings;
      this.meta.remainder = ''; // a line cut by the disconnect is not joined to new data
      return;
    }
    this.meta = {
      id: `capture-${Date.now()}-${Math.floor(Math.random() * 1e6)}`,
      startedAt: Date.now(), updatedAt: Date.now(),
      count: 0, format: settings.format, remainder: '', nextLine: 1, settings, rejected: [],
    };
    if (this.store) await this.store.create(this.meta);
  }

  /** Ask for a port, open it and start reading. */
  async connect(settings) {
    if (!serialSupported()) throw new Error('this browser has no Web Serial (navigator.serial); use Chrome or Edge on a desktop, or load a file instead');
    if (this.port) throw new Error('already connected');
    const port = await navigator.serial.requestPort();
    await port.open({
      baudRate: settings.baudRate, dataBits: settings.dataBits, parity: settings.parity,
      stopBits: settings.stopBits, flowControl: 'none', bufferSize: 65536,
    });
    await this.#ensureCapture(settings);
    this.port = port;
    this.stopping = false;
    this.paused = false;
    this.connectedAt = performance.now();
    this.arrivals = [];
    this.onStatus('connected', `connected at ${settings.baudRate} baud`);
    this.#readLoop(port);
  }

  async #readLoop(port) {
    const decoder = new TextDecoder();
    let reason = 'the port closed';
    while (port.readable && !this.stopping) {
      const readable = port.readable;
      const reader = readable.getReader();
      this.reader = reader;
      let ended = false;
      try {
        for (;;) {
          const { value, done: isDone } = await reader.read();
          if (isDone) { ended = true; break; }
          if (value && value.length) this.#handleText(decoder.decode(value, { stream: true }));
        }
      } catch (e) {
        reason = `connection lost: ${e && e.message ? e.message : e}`;
      } finally {
        try { reader.releaseLock(); } catch { /* already released */ }
      }
      // A non-fatal error (framing, parity, overrun) gives the port a new readable: go on.
      if (ended || port.readable === readable) break;
    }
    this.reader = null;
    await this.flush();
    if (this.stopping) {
      try { await port.close(); } catch { /* already closed */ }
    } else {
      try { await port.close(); } catch { /* lost */ }
    }
    this.port = null;
    this.onStatus('disconnected', this.stopping ? `stopped; ${this.count} samples kept` : `${reason}; ${this.count} samples kept — connect again to continue this capture`);
    this.onUpdate();
  }

  #handleText(text) {
    const m = this.meta;
    const out = this.parseSerial(m.remainder, text, { format: m.format, units: m.settings.units }, m.nextLine);
    m.nextLine = out.nextLineNumber;
    m.remainder = out.remainder;
    if (m.format === 'auto' && out.detected && out.detected !== 'auto') m.format = out.detected;
    if (out.rejectedLines.length) {
      for (const r of out.rejectedLines) this.rejected.push(r);
      if (this.rejected.length > 200) this.rejected.splice(0, this.rejected.length - 200);
    }
    if (this.paused || out.x.length === 0) { this.onUpdate(); return; }
    if (!this.pending) this.pending = { x: [], y: [], z: [], t: [] };
    for (let i = 0; i < out.x.length; i++) {
      this.x.push(out.x[i]); this.y.push(out.y[i]); this.z.push(out.z[i]); this.t.push(out.t[i]);
      this.pending.x.push(out.x[i]); this.pending.y.push(out.y[i]); this.pending.z.push(out.z[i]); this.pending.t.push(out.t[i]);
    }
    this.arrivals.push([performance.now(), out.x.length]);
    if (this.pending.x.length >= 500) this.flush();
    else if (!this.flushTimer) this.flushTimer = setTimeout(() => this.flush(), 250);
    this.onUpdate();
  }

  /** Write the samples not yet stored. */
  async flush() {
    clearTimeout(this.flushTimer);
    this.flushTimer = null;
    if (!this.meta) return;
    const p = this.pending;
    this.pending = null;
    this.meta.count = this.count;
    this.meta.updatedAt = Date.now();
    this.meta.rejected = this.rejected.slice(-200);
    if (!this.store) return;
    const batch = p ? {
      x: Float64Array.from(p.x), y: Float64Array.from(p.y), z: Float64Array.from(p.z), t: Float64Array.from(p.t),
    } : null;
    try {
      await this.store.append(this.meta, batch);
    } catch (e) {
      this.onStatus('store-error', `could not store samples in this browser: ${e && e.message}`);
    }
  }

  /** Samples per second over the last few seconds. */
  rate(windowMs = 3000) {
    const now = performance.now();
    while (this.arrivals.length && now - this.arrivals[0][0] > windowMs) this.arrivals.shift();
    if (!this.connected || !this.arrivals.length) return 0;
    const span = Math.max(1000, Math.min(windowMs, now - (this.connectedAt ?? now)));
    let n = 0;
    for (const [, k] of this.arrivals) n += k;
    return (n * 1000) / span;
  }

  setPaused(p) { this.paused = p; this.onStatus(p ? 'paused' : 'connected', p ? 'paused: incoming samples are dropped' : 'capturing'); }

  async stop() {
    if (!this.port) return;
    this.stopping = true;
    try { if (this.reader) await this.reader.cancel(); } catch { /* ignore */ }
  }

  async discard() {
    await this.stop();
    if (this.meta && this.store) await this.store.remove(this.meta.id);
    this.meta = null;
    this.x = []; this.y = []; this.z = []; this.t = [];
    this.rejected = [];
    this.pending = null;
  }

  columns() {
    return { x: Float64Array.from(this.x), y: Float64Array.from(this.y), z: Float64Array.from(this.z), t: Float64Array.from(this.t) };
  }
}
