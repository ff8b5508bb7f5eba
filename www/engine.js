// Runs the heavy wasm calls (reading and parsing files, directions, fits) in a module Web Worker;
// falls back to the page's own wasm instance (run inline, after yielding to the UI) where a worker
// cannot start. Samples stay in the worker as "sources" (SampleStores, in wasm memory); a call
// names a source's samples with engine.step(id), a copy of one of its columns with engine.ref(id, 'x').
// The serial capture's samples are there too (capture-core.js CaptureCore, behind capture() and
// captureSend(); its updates come to onCapture). If the worker stops (an error it did not catch,
// no answer to the watchdog's ping while a capture runs or a call is pending), a new one is started and onRestart
// called, so that the capture is read back from IndexedDB and its unstored chunks fed again.
import { CaptureCore, loadedReply } from './capture-core.js';

/** Files above this are refused before reading: see LIMITS in www/README.md. */
export const MAX_FILE_BYTES = 150 * 1000 * 1000;
/** Samples above this are refused while reading (short lines can pack more samples into the cap). */
export const MAX_SAMPLES = 6000000;
const SLICE_BYTES = 4 << 20;
/**
 * From this size on a file's SHA-256 (the certificate's record of it) is made by a second worker,
 * on another core, while the first parses: in wasm the hash of a file costs about as much as
 * its parsing, and it is one sequential pass that cannot be split.
 */
export const HASH_APART_MIN_BYTES = 1 << 20;
/** The worker's calls that keep it busy for no time (the watchdog's short patience applies). */
const LIGHT_OPS = new Set(['ping', 'capture-start', 'capture-end', 'capture-flush', 'capture-discard']);

const mb = (n) => `${(n / 1e6).toFixed(n < 1e7 ? 1 : 0)} MB`;

/** The plain-words refusal of a file over the cap. */
export function tooBigMessage(size) {
  return `the file is ${mb(size)}, more than this page reads (${mb(MAX_FILE_BYTES)}): its samples and the fit's series would not fit in the browser's memory for the fit. Split the file into parts of up to ${mb(MAX_FILE_BYTES)} and fit a part, or decimate it (keep every 10th line), or use the fluxcal command line, which has no such limit.`;
}
const tooManyMessage = `the file holds more than ${MAX_SAMPLES.toLocaleString('en')} samples, more than this page fits in the browser's memory: decimate it (keep every 10th line) or split it, or use the fluxcal command line.`;

/** Run `fn` when the page is idle (within 2 s at the latest). */
function whenIdle(fn) {
  if (typeof requestIdleCallback === 'function') requestIdleCallback(() => fn(), { timeout: 2000 });
  else setTimeout(fn, 0);
}

/** A worker's init message with the page's compiled Module, or without it where a browser cannot post one (the worker then fetches the engine itself). */
function postInit(worker, wasmModule, extra = {}) {
  try {
    worker.postMessage({ type: 'init', wasm: wasmModule || null, ...extra });
  } catch {
    worker.postMessage({ type: 'init', wasm: null, ...extra });
  }
}

/**
 * One worker's calls and their replies (worker.js protocol): each call gets an id and a promise,
 * settled by the reply with that id; its progress messages go to its onProgress. The fit worker
 * and the hash worker each have one.
 */
class Channel {
  constructor(worker) {
    this.worker = worker;
    this.pending = new Map(); // id -> { resolve, reject, onProgress, op }
    this.nextId = 1;
  }

  post(msg, transfer = [], onProgress = null) {
    const id = this.nextId++;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject, onProgress, op: msg.op || msg.fn });
      this.worker.postMessage({ id, ...msg }, transfer);
    });
  }

  /** A call's progress or reply settled: 'progress', 'settled', or null when msg is no call's. */
  settle(msg) {
    const p = this.pending.get(msg.id);
    if (!p) return null;
    if ('progress' in msg) { if (p.onProgress) p.onProgress(msg.progress, msg.live || null); return 'progress'; }
    this.pending.delete(msg.id);
    if (msg.ok) p.resolve(msg.value);
    else p.reject(Object.assign(new Error(msg.message), { kind: msg.kind, step: msg.step }));
    return 'settled';
  }

  /** Every pending call fails with `err`. */
  failAll(err) {
    for (const { reject } of this.pending.values()) reject(err);
    this.pending.clear();
  }
}

const NO_CALLS = new Map();

export class Engine {
  constructor(api) {
    this.api = api;          // the page's initialised wasm module (inline fallback)
    this.channel = null;    // the fit worker and its calls (Channel); `worker` is its worker
    this.hasher = null;     // a second worker for the files' SHA-256 (#startHasher)
    this.mode = 'inline';
    this.local = new Map();  // inline mode: the sources
    // (the inline engine's ids never meet a worker's: those are below 10⁹, see start)
    this.nextLocal = 1e9;
    this.onCapture = null;   // (update) => …: the capture's updates (worker.js protocol, type 'capture')
    this.onRestart = null;   // (reason) => …: the worker stopped and a new one (or the inline engine) took over
    /** The worker is taken as stopped when it does not answer a ping for this long, ms… */
    this.silentMs = 5000;
    /** …or for this long while a fit or a file's reading keeps it busy (a ping waits behind them). */
    this.busySilentMs = 60000;
    this.captureWatch = false;
    this.core = null;        // inline mode: the capture's CaptureCore
    this.restarting = null;  // a promise while a new worker starts
    this.watchTimer = null;
    this.restarts = 0;
  }

  /**
   * Try to start the worker with the page's compiled WebAssembly.Module (one download, one
   * compile for both); resolves to 'worker' or 'inline'.
   */
  async start(workerUrl, wasmModule, type = 'module') {
    this.started = { workerUrl, wasmModule, type };
    if (typeof Worker === 'undefined' || !workerUrl) return this.mode;
    let worker;
    try {
      worker = new Worker(workerUrl, { type, name: 'fluxcal-fit' });
    } catch {
      return this.mode;
    }
    // Each worker numbers its sources from its own start (10⁶ apart), so that a source of a
    // stopped worker is never taken for one of its successor's.
    const firstSource = this.restarts * 1e6 + 1;
    const ok = await new Promise((resolve) => {
      const timer = setTimeout(() => resolve(false), 15000);
      worker.onmessage = (ev) => {
        if (ev.data && ev.data.type === 'ready') { clearTimeout(timer); resolve(true); }
        else if (ev.data && ev.data.type === 'init-failed') { clearTimeout(timer); resolve(false); }
      };
      worker.onerror = (ev) => { ev.preventDefault(); clearTimeout(timer); resolve(false); };
      // (a worker started after one stopped has work waiting: no warm-up before it)
      postInit(worker, wasmModule, { firstSource, warmUp: this.restarts === 0 });
    });
    if (!ok) { worker.terminate(); return this.mode; }
    worker.onmessage = (ev) => this.#settle(ev.data);
    worker.onerror = (ev) => {
      ev.preventDefault();
      this.#died(`an error it did not catch: ${ev.message || 'unknown'}`);
    };
    this.channel = new Channel(worker);
    this.mode = 'worker';
    // The hash worker serves only files of HASH_APART_MIN_BYTES or more: it starts once the page
    // is idle, not in the task of this worker's 'ready', which the page's own set-up follows (a
    // file loaded before it is up is hashed by this worker, as where it cannot start).
    whenIdle(() => this.#startHasher(workerUrl, wasmModule, type));
    return this.mode;
  }

  /**
   * The second worker, for the files' SHA-256 (made from the same compiled Module; no samples
   * live there). Where it cannot start, the first worker hashes as it reads.
   */
  #startHasher(workerUrl, wasmModule, type) {
    if (this.hasher || this.hasherStarting) return; // (a restarted first worker keeps this one)
    this.hasherStarting = true;
    let w;
    try { w = new Worker(workerUrl, { type, name: 'fluxcal-hash' }); } catch { this.hasherStarting = false; return; }
    const channel = new Channel(w);
    const fail = (why) => {
      channel.failAll(new Error(why));
      if (this.hasher && this.hasher.worker === w) this.hasher = null;
      this.hasherStarting = false;
      w.terminate();
    };
    w.onmessage = (ev) => {
      const m = ev.data;
      if (m && m.type === 'ready') { this.hasher = { worker: w, hash }; this.hasherStarting = false; return; }
      if (m && m.type === 'init-failed') { fail('the hash worker did not start'); return; }
      if (m) channel.settle(m);
    };
    w.onerror = (ev) => { ev.preventDefault(); fail('the hash worker stopped'); };
    const hash = (file, name) => channel.post({ op: 'hash', file, name });
    postInit(w, wasmModule);
  }

  /**
   * The worker stopped or cannot go on: every pending call fails with the reason, a new worker is
   * started (the inline engine if none starts) and onRestart(reason) is called.
   */
  #died(reason) {
    if (this.restarting || !this.worker) return;
    const old = this.worker;
    const calls = this.channel;
    this.channel = null;
    this.restarts++;
    // (its late messages, if any, settle nothing: the new worker's calls are numbered from 1 again)
    old.onmessage = null;
    old.onerror = null;
    try { old.terminate(); } catch { /* gone */ }
    calls.failAll(new Error(`the background worker stopped (${reason}); a new one was started`));
    this.ping = null;
    this.#rewatch();
    this.restarting = (async () => {
      this.mode = 'inline';
      const { workerUrl, wasmModule, type } = this.started;
      await this.start(workerUrl, wasmModule, type);
    })();
    this.restarting.catch(() => {}).then(() => {
      this.restarting = null;
      if (this.onRestart) this.onRestart(reason);
    });
  }

  /**
   * While a capture runs (`watch(true)`), and while any call is pending (a fit, a file being read):
   * ping the worker every second; no answer within `silentMs` (`busySilentMs` while a fit or a
   * file's reading keeps it busy: the ping waits behind it) means it stopped.
   */
  watch(on) {
    this.captureWatch = on;
    this.#rewatch();
  }

  #rewatch() {
    let calls = false;
    for (const p of this.pending.values()) if (p.op !== 'ping') calls = true;
    const on = this.captureWatch || calls;
    if (!on) {
      clearInterval(this.watchTimer);
      this.watchTimer = null;
      this.ping = null;
      return;
    }
    if (this.watchTimer) return;
    this.watchTimer = setInterval(() => {
      if (!this.worker || this.restarting) return;
      const now = performance.now();
      if (this.ping) {
        // (busy when the ping was sent, or now: the ping waits behind that work)
        const limit = this.ping.busy || this.#busy() ? this.busySilentMs : this.silentMs;
        if (now - this.ping.at > limit) this.#died(`it did not answer for ${Math.round(limit / 1000)} s`);
        return;
      }
      const ping = { at: now, busy: this.#busy() };
      this.ping = ping;
      this.#post({ op: 'ping' }).then(() => { if (this.ping === ping) this.ping = null; }, () => {});
    }, 1000);
  }

  /** A call that keeps the worker busy is pending: a fit, a file's read, a capture's restore or copy (not a ping, nor a capture's start, end, flush or discard). */
  #busy() {
    for (const p of this.pending.values()) if (p.op && !LIGHT_OPS.has(p.op)) return true;
    return false;
  }

  /** The fit worker (null in the inline engine, and while a stopped one is replaced). */
  get worker() { return this.channel ? this.channel.worker : null; }

  /** The worker's pending calls (none without a worker). */
  get pending() { return this.channel ? this.channel.pending : NO_CALLS; }

  #settle(msg) {
    // anything the worker says shows it is alive: the ping's clock starts again
    if (this.ping) this.ping.at = performance.now();
    if (msg.type === 'capture') { if (this.onCapture) this.onCapture(msg); return; }
    if (msg.type === 'capture-error') { this.#died(`the capture failed there: ${msg.message}`); return; }
    if (this.channel && this.channel.settle(msg) === 'settled') this.#rewatch();
  }

  #post(msg, transfer = [], onProgress = null) {
    if (!this.worker) return Promise.reject(new Error('the background worker stopped; a new one is being started: try again'));
    const reply = this.channel.post(msg, transfer, onProgress);
    this.#rewatch();
    return reply;
  }

  // ---------------------------------------------------------------- the serial capture

  /** Wait for a worker being restarted (its calls go to the new one). */
  async settled() { while (this.restarting) await this.restarting.catch(() => {}); }

  #core() {
    if (!this.core) {
      this.core = new CaptureCore({
        api: this.api, putSource: (store) => this.#putLocal(store),
        emit: (u) => { if (this.onCapture) this.onCapture(u); },
      });
    }
    return this.core;
  }

  /** A capture op with a reply (worker.js protocol: capture-restore, -start, -end, -flush, -discard, -source, -columns). */
  async capture(op, payload = {}) {
    await this.settled();
    if (this.worker) return this.#post({ op, ...payload });
    return this.#core().handle({ op, ...payload });
  }

  /** A capture op without a reply (capture-bytes, capture-config); `transfer`: the chunk's ArrayBuffer. */
  captureSend(op, payload = {}, transfer = []) {
    if (this.restarting) return false;
    if (this.worker) { this.worker.postMessage({ op, ...payload }, transfer); return true; }
    this.#core().handle({ op, ...payload }).catch((e) => { setTimeout(() => { throw e; }); });
    return true;
  }

  #inline(fn) {
    return new Promise((resolve, reject) => {
      setTimeout(() => {
        try { resolve(fn()); } catch (e) { reject(e instanceof Error ? e : new Error(String(e))); }
      }, 0);
    });
  }

  /** A copy of a stored source's column, as an argument of call(). */
  ref(source, field) { return { $source: source, field }; }

  /** A stored source's samples (its SampleStore, in wasm memory), as a step of calibrate(). */
  step(source) { return { $step: source }; }

  #source(id) {
    const s = this.local.get(id);
    if (!s) throw new Error('the samples of this source are gone (the file was replaced); load it again');
    return s;
  }

  #resolve(v) {
    if (Array.isArray(v)) return v.map((x) => this.#resolve(x));
    if (v && typeof v === 'object' && !ArrayBuffer.isView(v)) {
      if ('$step' in v) return this.#source(v.$step).store;
      if ('$source' in v) return this.#column(this.#source(v.$source), v.field);
      const o = {};
      for (const [k, x] of Object.entries(v)) o[k] = this.#resolve(x);
      return o;
    }
    return v;
  }

  #column(s, field, from = null, to = null) { return field === 'rejectedLines' ? s.store.rejectedLines() : s.store.column(field, from ?? undefined, to ?? undefined); }

  /** Call a wasm API function by name; resolves with its result or rejects with its Error. */
  call(fn, ...args) {
    if (this.restarting) return this.settled().then(() => this.call(fn, ...args));
    if (this.worker) return this.#post({ fn, args });
    return this.#inline(() => this.api[fn](...this.#resolve(args)));
  }

  /** The same, without the result's per-sample series (a fit kept for its trace and figures). */
  callSlim(fn, ...args) {
    if (this.worker) return this.#post({ fn, args, slim: true });
    return this.call(fn, ...args);
  }

  /**
   * Read and parse a File (in slices, in the worker), keep its samples as a source (a SampleStore
   * in wasm memory). Resolves to { source, count, columns, units, delimiter, hasHeader,
   * unitsSource, hasTime, hasTemperature, hasHeading, timeColumn, temperatureColumn, rejectedLines
   * (the first 200), rejectedCount, head (the first 4 KB of text), first (5 samples), and the
   * coverage: grid and azimuthDegrees (the store's coverageBins) }.
   */
  load(file, options = {}, onProgress = () => {}, { live = null } = {}) {
    if (this.restarting) return this.settled().then(() => this.load(file, options, onProgress, { live }));
    if (file.size > MAX_FILE_BYTES) return Promise.reject(new Error(tooBigMessage(file.size)));
    // readTableFile's limits: the wasm reads the File itself, in slices, wherever it runs
    const limits = { sliceBytes: SLICE_BYTES, maxSamples: MAX_SAMPLES, tooManyMessage, name: file.name || 'file', ...(live ? { live } : {}) };
    if (this.worker && this.hasher && file.size >= HASH_APART_MIN_BYTES) {
      // the SHA-256 in the second worker, on another core, while this one parses; if that
      // worker fails, this one hashes the file after reading it
      const hashed = this.hasher.hash(file, limits.name).catch(() => this.#post({ op: 'hash', file, name: limits.name }));
      const loaded = this.#post({ op: 'load', file, options, limits: { ...limits, hash: false } }, [], onProgress);
      hashed.catch(() => {}); // (the read's refusal is the one shown, when both fail)
      return loaded.then((t) => hashed.then((input) => ({ ...t, input }), (e) => { this.release(t.source); throw e; }));
    }
    if (this.worker) return this.#post({ op: 'load', file, options, limits }, [], onProgress);
    return this.#inline(() => this.api.readTableFile(file, options, limits, onProgress)).then((t) => loadedReply(t, (store) => this.#putLocal(store)));
  }

  #putLocal(store) {
    const id = this.nextLocal++;
    this.local.set(id, { store });
    const { grid, azimuthDegrees } = store.coverageBins();
    return { source: id, count: store.count, grid, azimuthDegrees };
  }

  /**
   * Keep samples the page has (Float64Arrays, moved to the worker) as a source; timeS: each
   * sample's time, s, or null; temperatureC: each sample's temperature, °C, or null.
   */
  put({ x, y, z, timeS = null, temperatureC = null, rejectedLines = [] }) {
    const moved = [x, y, z, timeS, temperatureC].filter(Boolean).map((a) => a.buffer);
    if (this.worker) return this.#post({ op: 'put', x, y, z, timeS, temperatureC, rejectedLines }, moved);
    return this.#inline(() => this.#putLocal(new this.api.SampleStore(x, y, z, { timeS, temperatureC, rejectedLines })));
  }

  /** Copies of a source's columns (e.g. ['lines']), of the samples from..to (0-based, end excluded; all by default). */
  columns(source, fields, from = null, to = null) {
    if (this.restarting) return this.settled().then(() => this.columns(source, fields, from, to));
    if (this.worker) return this.#post({ op: 'columns', source, fields, from, to });
    return this.#inline(() => {
      const s = this.#source(source);
      return Object.fromEntries(fields.map((f) => [f, this.#column(s, f, from, to)]));
    });
  }

  /**
   * applyCalibration of a document to a stored source's samples from..to (0-based, end
   * excluded; all by default), at their temperatures when they have them.
   */
  apply(source, doc, from = null, to = null) {
    if (this.restarting) return this.settled().then(() => this.apply(source, doc, from, to));
    if (this.worker) return this.#post({ op: 'apply', source, doc, from, to });
    return this.#inline(() => this.#source(source).store.applyCalibration(doc, from ?? undefined, to ?? undefined));
  }

  /** A stored source corrected with `doc` as an IAGA-2002 file's text (the core refuses, in its words, samples without times). */
  iaga(source, doc, comment) {
    if (this.restarting) return this.settled().then(() => this.iaga(source, doc, comment));
    if (this.worker) return this.#post({ op: 'iaga', source, doc, comment });
    return this.#inline(() => this.#source(source).store.correctedIaga2002(doc, comment));
  }

  release(source) {
    if (source == null) return;
    if (this.worker) this.worker.postMessage({ op: 'release', source });
    else {
      const s = this.local.get(source);
      if (s) s.store.free();
      this.local.delete(source);
    }
  }
}
