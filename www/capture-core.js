// The serial capture where its samples are kept: in the worker (worker.js imports this module),
// or in the page itself when no worker starts (engine.js, inline). The page (sources.js
// SerialCapture) reads the port and hands each chunk's bytes here; here they go into the wasm
// SerialCapture (the one copy of the samples), the live estimates (LiveFit, LiveTilt) and the
// coverage bins (a SampleStore's coverageBins of the new samples: the core's rule), and the
// samples are stored in IndexedDB in batches. The page gets small, throttled updates (counts, new
// rejected lines, the coverage bins that grew, the live estimate, the live chart's last samples
// decimated, which chunks are stored). Also here, because the worker can import only this
// module: the IndexedDB database of the page (the capture store; sources.js keeps the history
// store in the same database) and the charts' min–max decimation.
// No parsing here: the bytes go to the wasm SerialCapture unchanged.

// ------------------------------------------------------------------ decimation for display

/**
 * Min–max decimation of series over the sample number: for n > 2·cols samples, each of cols
 * buckets gives its first and last sample number as x and, per series, its minimum and maximum in
 * the order they occur. Non-finite values are skipped (a bucket with none is a gap). Fewer
 * samples pass unchanged. `xAt`: each sample's x (its time, say) in place of its number (from x0).
 */
export function decimate(ys, cols, x0 = 1, xAt = null) {
  const n = ys.length ? ys[0].length : 0;
  if (n <= 2 * cols) return [xAt ? xAt : seq(n, x0), ...ys.map(gapsAsNull)];
  const xs = new Float64Array(2 * cols);
  const outs = ys.map(() => new Array(2 * cols).fill(null));
  for (let b = 0; b < cols; b++) {
    const lo = Math.floor((b * n) / cols), hi = Math.floor(((b + 1) * n) / cols);
    xs[2 * b] = xAt ? xAt[lo] : lo + x0;
    xs[2 * b + 1] = xAt ? xAt[hi - 1] : hi - 1 + x0;
    for (let s = 0; s < ys.length; s++) {
      const a = ys[s];
      let mn = Infinity, mx = -Infinity, imn = -1, imx = -1;
      for (let i = lo; i < hi; i++) {
        const v = a[i];
        if (v < mn) { mn = v; imn = i; }
        if (v > mx) { mx = v; imx = i; }
      }
      if (imn < 0) continue;
      const o = outs[s];
      if (imn <= imx) { o[2 * b] = mn; o[2 * b + 1] = mx; } else { o[2 * b] = mx; o[2 * b + 1] = mn; }
    }
  }
  return [xs, ...outs];
}

/** uPlot's gaps are nulls: a series with NaN in it is passed with null there. */
export function gapsAsNull(a) {
  for (let i = 0; i < a.length; i++) if (Number.isNaN(a[i])) return Array.from(a, (v) => (Number.isNaN(v) ? null : v));
  return a;
}

export function seq(n, start = 1) {
  const a = new Float64Array(n);
  for (let i = 0; i < n; i++) a[i] = i + start;
  return a;
}

// ------------------------------------------------------------------ IndexedDB

const DB_NAME = 'fluxcal';
// 1: captures, batches (the serial capture); 2: + calibrations (the history of fits).
const DB_VERSION = 2;

export function req(r) {
  return new Promise((resolve, reject) => { r.onsuccess = () => resolve(r.result); r.onerror = () => reject(r.error); });
}
export function done(tx) {
  return new Promise((resolve, reject) => {
    tx.oncomplete = () => resolve();
    tx.onerror = () => reject(tx.error);
    tx.onabort = () => reject(tx.error || new Error('IndexedDB transaction aborted'));
  });
}

/** The page's database, created or upgraded to DB_VERSION (each store made once, none dropped). */
export async function openDb() {
  if (typeof indexedDB === 'undefined') return null;
  const open = indexedDB.open(DB_NAME, DB_VERSION);
  open.onupgradeneeded = () => {
    const db = open.result;
    const names = db.objectStoreNames;
    if (!names.contains('captures')) db.createObjectStore('captures', { keyPath: 'id' });
    if (!names.contains('batches')) {
      const batches = db.createObjectStore('batches', { autoIncrement: true });
      batches.createIndex('capture', 'capture');
    }
    if (!names.contains('calibrations')) db.createObjectStore('calibrations', { keyPath: 'id' });
  };
  const db = await req(open);
  // another tab with a newer page upgrades the database: let it
  db.onversionchange = () => db.close();
  return db;
}

/** The rejected lines a loaded file's reply carries (rejectedCount says how many there are in all). */
export const REPLY_REJECTED_LINES = 200;

/**
 * readTableFile's result as the reply to a file's load (engine.js load, in the worker or inline):
 * its store kept as a source by `putSource`, the rest of the table, and the first
 * REPLY_REJECTED_LINES rejected lines with their count.
 */
export function loadedReply(t, putSource) {
  const { store, ...table } = t;
  return { ...putSource(store), ...table, rejectedCount: table.rejectedLines.length, rejectedLines: table.rejectedLines.slice(0, REPLY_REJECTED_LINES) };
}

/** The serial capture's store: a meta record per capture, its samples in batches. */
export class CaptureStore {
  static async open() {
    const db = await openDb();
    return db ? new CaptureStore(db) : null;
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

// ------------------------------------------------------------------ the capture

/** Updates to the page at most this often (the page redraws at most every 100 ms). */
const UPDATE_MS = 100;
/** The live estimates are refreshed at most this often while samples arrive. */
const LIVE_REFRESH_MS = 500;
/** A batch is written every STORE_MS, or sooner once STORE_SAMPLES wait. */
const STORE_MS = 250;
const STORE_SAMPLES = 2000;
/** Samples binned per update at most (a restored capture is binned over several). */
const BIN_SLICE = 50000;
const GRID_BINS = 180 * 120;

// eslint-disable-next-line no-control-regex
const printable = (t) => t.replace(/[\u0000-\u001f\u007f]/g, '\ufffd');
export const short = (t, n = 60) => printable(t.length > n ? `${t.slice(0, n)}…` : t);

/**
 * The capture's samples and what is made of them, behind `handle(msg)` (the worker's capture
 * ops; see the protocol at the top of worker.js) and `emit(update, transfer)` (the updates).
 * `api`: the initialised wasm module; `putSource(store)`: keep a SampleStore as a source of the
 * host (a step of calibrate), returning { source, count, grid, azimuthDegrees }.
 */
export class CaptureCore {
  constructor({ api, putSource, emit }) {
    Object.assign(this, { api, putSource, emit });
    this.store = undefined; // CaptureStore | null once opened
    this.meta = null;
    this.samples = new api.SerialCapture(undefined, 1);
    this.stored = 0;           // samples in IndexedDB (or being written)
    this.rejected = [];        // the last 200 rejected lines (kept with the meta)
    this.newRejected = [];     // rejected since the last update
    this.session = { bytes: 0, samples: 0, rejected: 0 };
    this.lastSeq = 0;          // the last chunk read
    this.acked = { seq: 0, unfinished: '' }; // the last chunk whose samples are all stored, and the line it left unfinished
    this.dirty = false;        // chunks read since the last write
    this.flushTimer = null; this.flushing = null; this.again = false;
    this.storeError = null;
    this.doc = null;           // step 1's document, for the live tilt
    this.chartColumns = 480; this.chartKeep = 5000;
    this.updateTimer = null; this.lastUpdate = 0;
    this.#resetDerived();
  }

  async #openStore() {
    if (this.store === undefined) {
      try { this.store = await CaptureStore.open(); } catch { this.store = null; }
    }
    return this.store;
  }

  /** The live estimates, the bins and the chart start again (a new or restored capture). */
  #resetDerived() {
    if (this.liveFit) this.liveFit.free();
    if (this.liveTilt) this.liveTilt.free();
    this.liveFit = new this.api.LiveFit();
    this.liveTilt = new this.api.LiveTilt();
    this.livePushed = 0; this.liveAt = 0; this.liveDue = true;
    this.grid = new Uint32Array(GRID_BINS); this.binned = 0;
    this.newBins = new Map(); // bin -> samples added since the last update
    this.chartCount = -1;
  }

  /** One capture op; resolves to its reply's value. */
  async handle(m) {
    switch (m.op) {
      case 'capture-restore': return this.#restore();
      case 'capture-start': return this.#start(m.settings, m.tab);
      case 'capture-bytes': this.#push(m); return undefined;
      case 'capture-end': return this.#end(m.keep, m.stopping);
      case 'capture-config':
        if ('doc' in m) { this.doc = m.doc; this.liveDue = true; }
        if (m.chartColumns) { this.chartColumns = m.chartColumns; this.chartCount = -1; }
        if (m.chartKeep) this.chartKeep = m.chartKeep;
        this.#schedule();
        return undefined;
      case 'capture-flush': await this.flush(); this.#updateNow(); return undefined;
      case 'capture-discard': return this.#discard();
      case 'capture-source': return this.#source();
      case 'capture-columns': return this.samples.columns(0, this.samples.count);
      default: throw new Error(`the capture has no op ${m.op}`);
    }
  }

  /** The latest stored capture read back (a reload, a crash, a new worker): the whole state. */
  async #restore() {
    const store = await this.#openStore();
    const got = store ? await store.latest() : null;
    let restored = false;
    if (got) {
      // a capture stored before arrival times or temperatures were kept has none (NaN): it is
      // fitted without them. Read whole or not at all (a capture half read back and continued
      // would store its first samples again).
      const samples = new this.api.SerialCapture(undefined, 1);
      try {
        for (const b of got.batches) samples.appendStored(b);
      } catch (e) {
        samples.free();
        throw e;
      }
      this.samples.free();
      this.samples = samples;
      this.meta = got.meta;
      this.stored = samples.count;
      this.rejected = got.meta.rejected || [];
      restored = true;
    }
    this.#resetDerived();
    while (this.binned < this.samples.count) this.#bin();
    this.newBins.clear();
    const bins = [];
    for (let k = 0; k < GRID_BINS; k++) if (this.grid[k]) bins.push(k, this.grid[k]);
    // chunk: the last chunk of the page's tab `tab` whose samples the store holds (its seq, the line it left unfinished)
    return { ...this.#update(true), restored, allRejected: this.rejected.slice(), chunk: (this.meta && this.meta.chunk) || null, bins: Uint32Array.from(bins) };
  }

  async #start(settings, tab) {
    this.tab = tab || null;
    const store = await this.#openStore();
    if (this.meta) {
      this.meta.settings = settings;
    } else {
      this.meta = {
        id: `capture-${Date.now()}-${Math.floor(Math.random() * 1e6)}`,
        startedAt: Date.now(), updatedAt: Date.now(),
        count: 0, format: settings.format, nextLine: 1, settings, rejected: [],
      };
      if (store) await store.create(this.meta);
    }
    // (a line cut by the disconnect is not joined to new data; the format detected sticks)
    this.samples.restart({ format: this.meta.format, units: settings.units, scaleNtPerCount: settings.scaleNtPerCount || null }, this.meta.nextLine);
    this.session = { bytes: 0, samples: 0, rejected: 0 };
    return { meta: this.meta };
  }

  #push({ seq, bytes, arrivalMs, keep }) {
    const u8 = bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes);
    const out = this.samples.push(u8, arrivalMs, keep);
    this.session.bytes += u8.length;
    if (seq) this.lastSeq = seq;
    this.#took(out);
    this.#schedule();
  }

  /** What the wasm capture read from a chunk or the stream's end: counted, and stored soon. */
  #took(out) {
    const m = this.meta;
    m.nextLine = out.nextLineNumber;
    if (m.format === 'auto' && out.detected && out.detected !== 'auto') m.format = out.detected;
    const s = this.session;
    s.rejected += out.rejectedLines.length;
    s.samples += out.read;
    for (const r of out.rejectedLines) this.#reject(r);
    this.dirty = true;
    if (this.samples.count - this.stored >= STORE_SAMPLES) this.flush();
    else if (!this.flushTimer) this.flushTimer = setTimeout(() => this.flush(), STORE_MS);
  }

  #reject(r) {
    this.rejected.push(r);
    if (this.rejected.length > 200) this.rejected.splice(0, this.rejected.length - 200);
    this.newRejected.push(r);
    if (this.newRejected.length > 200) this.newRejected.splice(0, this.newRejected.length - 200);
  }

  /** The connection ended: the last line read or dropped (given back as `unfinished`), everything stored. */
  async #end(keep, stopping) {
    // (no capture here: a worker that was not given one back; nothing to end)
    if (!this.meta) return { unfinished: null };
    const end = this.samples.endOfStream(keep);
    this.#took(end);
    const rest = end.unfinished;
    if (rest) this.#reject({ line: rest.line, reason: `cut off when the ${stopping ? 'capture stopped' : 'connection was lost'}, not used: "${short(rest.text)}"` });
    await this.flush();
    this.liveDue = true;
    this.#updateNow();
    return { unfinished: rest };
  }

  /** Write the samples not yet stored (one write at a time; a call during a write waits for the next). */
  async flush() {
    clearTimeout(this.flushTimer);
    this.flushTimer = null;
    if (this.flushing) { this.again = true; return this.flushing; }
    this.flushing = (async () => {
      do { this.again = false; await this.#write(); } while (this.again);
    })();
    try { await this.flushing; } finally { this.flushing = null; }
    return undefined;
  }

  async #write() {
    if (!this.meta || !this.dirty) return;
    this.dirty = false;
    const [from, to] = [this.stored, this.samples.count];
    // what this write makes safe: the chunks read so far, and the line they left unfinished
    const ack = { seq: this.lastSeq, unfinished: this.samples.unfinished };
    // (kept with the batch, in the same transaction: a new worker learns from the store itself which chunks it holds)
    this.meta.chunk = { tab: this.tab, ...ack };
    this.stored = to;
    this.meta.count = to;
    this.meta.updatedAt = Date.now();
    this.meta.rejected = this.rejected.slice(-200);
    const store = await this.#openStore();
    if (!store) return; // nothing is acknowledged: the page keeps the chunks
    const batch = to > from ? this.samples.columns(from, to) : null;
    try {
      await store.append({ ...this.meta }, batch);
      this.acked = ack;
      this.storeError = null;
    } catch (e) {
      // (an IndexedDB transaction stores all or nothing: the next write tries these again)
      this.stored = Math.min(this.stored, from);
      this.dirty = true;
      this.storeError = `could not store samples in this browser: ${e && e.message}`;
    }
    this.#schedule();
  }

  async #discard() {
    const store = await this.#openStore();
    if (this.meta && store) await store.remove(this.meta.id);
    this.meta = null;
    this.samples.free();
    this.samples = new this.api.SerialCapture(undefined, 1);
    this.stored = 0;
    this.rejected = []; this.newRejected = [];
    this.dirty = false;
    this.#resetDerived();
    return this.#update(true);
  }

  /**
   * The capture as a source of the host (a SampleStore beside the capture, in the same wasm
   * memory: nothing goes to the page and back): its samples' times are their arrival on this
   * computer's clock (for the drift check, the time axis and a reference series; a capture
   * restored from before they were kept has none), their temperature the sensor's when every
   * sample has one.
   */
  #source() {
    const cols = this.samples.columns(0, this.samples.count);
    const rejectedLines = this.rejected.slice();
    const timeS = cols.arrivalS.length && cols.arrivalS.every(Number.isFinite) ? cols.arrivalS : null;
    const withTemperature = cols.temperatureC.filter(Number.isFinite).length;
    const temperatureC = cols.temperatureC.length && withTemperature === cols.temperatureC.length ? cols.temperatureC : null;
    const store = new this.api.SampleStore(cols.x, cols.y, cols.z, { timeS, temperatureC, rejectedLines });
    return {
      ...this.putSource(store),
      captureId: this.meta ? this.meta.id : null, detected: this.meta ? this.meta.format : null,
      rejectedLines, hasTime: !!timeS, firstTimeS: timeS ? timeS[0] : null,
      hasTemperature: !!temperatureC, withTemperature, samples: cols.temperatureC.length,
    };
  }

  /** Bin the next samples not binned yet (the core's coverage bins of a store of them). */
  #bin() {
    const n = this.samples.count;
    const to = Math.min(n, this.binned + BIN_SLICE);
    if (to <= this.binned) return;
    const c = this.samples.components(this.binned, to);
    const s = new this.api.SampleStore(c.x, c.y, c.z, undefined);
    let grid;
    try { grid = s.coverageBins().grid; } finally { s.free(); }
    for (let k = 0; k < GRID_BINS; k++) {
      const add = grid[k];
      if (add) { this.grid[k] += add; this.newBins.set(k, (this.newBins.get(k) || 0) + add); }
    }
    this.binned = to;
  }

  #schedule() {
    if (this.updateTimer) return;
    const now = performance.now();
    this.updateTimer = setTimeout(() => this.#updateNow(), Math.max(0, UPDATE_MS - (now - this.lastUpdate)));
  }

  #updateNow() {
    clearTimeout(this.updateTimer);
    this.updateTimer = null;
    this.lastUpdate = performance.now();
    const u = this.#update(false);
    const transfer = [];
    for (const a of [u.bins, u.chart && u.chart.data[0]]) if (a && a.buffer) transfer.push(a.buffer);
    this.emit(u, transfer);
    if (this.binned < this.samples.count) this.#schedule();
  }

  /** An update: what changed since the last one (`all`: the live estimate and the chart whatever their age). */
  #update(all) {
    const n = this.samples.count;
    if (!all) this.#bin();
    const pairs = new Uint32Array(2 * this.newBins.size);
    let i = 0;
    for (const [k, add] of this.newBins) { pairs[i++] = k; pairs[i++] = add; }
    this.newBins.clear();
    const u = {
      type: 'capture', count: n, stored: this.stored, binned: this.binned,
      meta: this.meta ? { id: this.meta.id, format: this.meta.format, nextLine: this.meta.nextLine, updatedAt: this.meta.updatedAt, startedAt: this.meta.startedAt } : null,
      session: { ...this.session }, rejected: this.newRejected.splice(0), bins: pairs,
      ack: this.acked, storeError: this.storeError,
    };
    if (n > this.livePushed) {
      this.liveFit.pushCapture(this.samples, this.livePushed);
      this.liveTilt.pushCapture(this.samples, this.livePushed);
      this.livePushed = n;
      this.liveDue = this.liveDue || performance.now() - this.liveAt >= LIVE_REFRESH_MS;
    }
    if (all || this.liveDue) {
      this.liveDue = false;
      this.liveAt = performance.now();
      let tilt = null;
      try { tilt = this.liveTilt.estimate(this.doc); } catch { tilt = null; }
      u.live = { samples: this.liveFit.samples, full: this.liveFit.estimate(true), angles: this.liveFit.estimate(false), tilt };
    }
    if (all || n !== this.chartCount) {
      // the last samples, decimated to the chart's width
      const from = Math.max(0, n - this.chartKeep);
      const w = this.samples.components(from, n);
      // and the last sample itself (its column's extreme ends the decimated series), for the chart's numbers
      const last = n > from ? { n, x: w.x[n - from - 1], y: w.y[n - from - 1], z: w.z[n - from - 1] } : null;
      u.chart = { data: decimate([w.x, w.y, w.z], this.chartColumns, from + 1), shown: n - from, last };
      this.chartCount = n;
    }
    return u;
  }
}
