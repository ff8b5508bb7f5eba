// The fit worker: the wasm API behind postMessage, so a long read, parse or fit never freezes the page.
// Protocol (page -> worker; every reply carries the request's id):
//   {type:'init', wasm?: WebAssembly.Module, firstSource?, warmUp?} -> {type:'ready'} | {type:'init-failed', message}   (firstSource: this worker's first source id;
//     warmUp: once ready, a small fit of simulated samples, see warmUp below)
//   {id, fn, args, slim?}                            -> {id, ok, value | message, kind, step}   one wasm API call
//   {id, op:'load', file, options, limits}           -> {id, progress, live}…, then {id, ok, value}
//     (limits: readTableFile's; limits.live 'full' | 'angles': each progress carries the live estimate of what was read)
//   {id, op:'hash', file, name}                     -> {id, ok, value}   the file's {name, bytes, sha256} (in a second worker, while the first parses)
//   {id, op:'put', x, y, z, timeS?, temperatureC?, rejectedLines?} -> {id, ok, value}   samples from the page (transferred)
//   {id, op:'columns', source, fields, from?, to?}   -> {id, ok, value}   copies of a stored source's columns (a range of samples)
//   {id, op:'apply', source, doc, from?, to?}        -> {id, ok, value}   applyCalibration to a stored source (a range of samples)
//   {id, op:'iaga', source, doc, comment}            -> {id, ok, value}   a stored source corrected, as IAGA-2002 text (the store's correctedIaga2002)
//   {op:'release', source}                           (no reply)
//   {id, op:'ping'}                                  -> {id, ok}   the page's watchdog while a capture runs
// The serial capture (capture-core.js CaptureCore; its samples, live estimates and coverage are here):
//   {id, op:'capture-restore'}                       -> {id, ok, value: {restored, allRejected, chunk, …an update with all the bins}}
//     (chunk: {tab, seq, unfinished}, written with each batch: the last chunk of tab whose samples the store holds)
//   {id, op:'capture-start', settings, tab}          -> {id, ok, value: {meta}}   a connection (a new capture or the same one continued)
//   {op:'capture-bytes', seq, bytes, arrivalMs, keep} (no reply; bytes: the port's chunk, its ArrayBuffer transferred)
//   {id, op:'capture-end', keep, stopping}           -> {id, ok, value: {unfinished}}   the stream ended; everything stored
//   {op:'capture-config', doc?, chartColumns?, chartKeep?} (no reply) step 1's document for the live tilt, the live chart's width
//   {id, op:'capture-flush'} | {id, op:'capture-discard'} -> {id, ok}
//   {id, op:'capture-source'}                        -> {id, ok, value: {source, count, grid, azimuthDegrees, hasTime, …}}   the capture as a source
//   {id, op:'capture-columns'}                       -> {id, ok, value: {x, y, z, t, arrivalS, temperatureC}}   copies (the raw download)
// and sends, at most every 100 ms while bytes come, {type:'capture', count, stored, meta, session, rejected (new),
// bins ([bin, samples added]… since the last), live? ({samples, full, angles, tilt}, every 0.5 s), chart? ({data, shown}:
// the last samples decimated), ack ({seq, unfinished}: the last chunk whose samples are in IndexedDB and the line it left
// unfinished), storeError}; {type:'capture-error', message} when the capture cannot go on here (the page starts a new worker).
// A source's samples live in wasm memory, in a SampleStore (the file's slices go into the
// TableReader, whose samples become the store's when it finishes; its x, y, z, lines, rejected
// lines, timeS, temperatureC and heading stay there), so that a million samples are held once and fits do not ship them back
// and forth: an argument {$step: id} stands for the source's store (a step of calibrate),
// {$source: id, field: 'x'} for a copy of one of its columns. Float64Arrays in replies are
// transferred (moved, not copied). No number about the data is computed here and nothing is
// parsed here: parsing, fits and directions are the wasm API's.
import init, * as api from '../pkg/fluxcal.js';
import { CaptureCore, loadedReply } from './capture-core.js';

const allowed = new Set(['parseTable', 'parseReferenceSeries', 'fitOrthogonality', 'fitTilt', 'calibrate', 'leaveOneOut', 'applyCalibration', 'directions', 'simulate', 'version']);
let ready = null;
let wasmMemory = null;
const sources = new Map();
let nextSource = 1;
let capture = null; // the serial capture's CaptureCore, made at its first op

/**
 * The engine's warm-up. V8 runs wasm first as its baseline compiler made it and optimises a
 * function once it has run enough, so a fresh page's first fit was the slowest: for a file of 10⁶
 * samples (full model) the worker's calibrate took 579–811 ms (median 709 of 6 fresh pages) and
 * the next fits in the same page 278–466 ms. So, WARM_UP_AFTER_MS after the worker is ready, it
 * fits WARM_UP_SAMPLES simulated attitudes and a level turn once (full model, robust, the charts'
 * columns, as the page asks); the first fit of the same file then took 341–453 ms (median 370).
 * The warm-up takes 180–300 ms here, in the worker, while the user has yet to choose a file (a
 * message that comes during it waits for it); 9 000 samples took as long and helped less. Its
 * result is dropped.
 */
const WARM_UP_SAMPLES = 30000;
const WARM_UP_AFTER_MS = 50;
function warmUp() {
  try {
    const attitudes = api.simulate({ samples: WARM_UP_SAMPLES, seed: 1 });
    const turn = api.simulate({ run: 'level-turn', samples: WARM_UP_SAMPLES / 3, seed: 2 });
    api.calibrate({ orthogonality: attitudes, tilt: turn }, { orthogonality: { model: 'full' }, chartColumns: 600 });
  } catch { /* only a warm-up: the user's own fit says what is wrong */ }
}

function captureCore() {
  if (!capture) {
    capture = new CaptureCore({ api, putSource, emit: (u, transfer) => self.postMessage(u, transfer) });
  }
  return capture;
}

self.onmessage = async (ev) => {
  const msg = ev.data;
  if (msg.type === 'init') {
    if (msg.firstSource) nextSource = msg.firstSource;
    ready = init(msg.wasm ? { module_or_path: msg.wasm } : undefined);
    try {
      const out = await ready;
      wasmMemory = out && out.memory ? out.memory.buffer : null;
      self.postMessage({ type: 'ready', version: api.version() });
      if (msg.warmUp) setTimeout(warmUp, WARM_UP_AFTER_MS);
    } catch (e) {
      self.postMessage({ type: 'init-failed', message: String(e && e.message || e) });
    }
    return;
  }
  if (msg.op === 'release') { release(msg.source); return; }
  if (msg.op === 'capture-bytes' || msg.op === 'capture-config') {
    // (no reply: a chunk the capture cannot read means it cannot go on here)
    try { await ready; await captureCore().handle(msg); } catch (e) { self.postMessage({ type: 'capture-error', message: String(e && e.message || e) }); }
    return;
  }
  const { id } = msg;
  try {
    await ready;
    let value;
    if (msg.op === 'load') value = await loadFile(id, msg.file, msg.options || {}, msg.limits || {});
    else if (msg.op === 'hash') value = await hashOf(msg.file, msg.name);
    else if (msg.op === 'put') value = putColumns(msg);
    else if (msg.op === 'columns') value = sourceColumns(msg.source, msg.fields, msg.from, msg.to);
    else if (msg.op === 'ping') value = true;
    else if (msg.op && msg.op.startsWith('capture-')) value = await captureCore().handle(msg);
    else if (msg.op === 'apply') value = source(msg.source).store.applyCalibration(msg.doc, msg.from ?? undefined, msg.to ?? undefined);
    else if (msg.op === 'iaga') value = source(msg.source).store.correctedIaga2002(msg.doc, msg.comment);
    else {
      if (!allowed.has(msg.fn)) throw new Error(`the worker has no function ${msg.fn}`);
      value = api[msg.fn](...resolve(msg.args));
      if (msg.slim) value = slim(value);
    }
    self.postMessage({ id, ok: true, value }, transferables(value));
  } catch (e) {
    self.postMessage({ id, ok: false, message: String(e && e.message || e), kind: e && e.kind, step: e && e.step });
  }
};

// ------------------------------------------------------------------ stored sources

function source(id) {
  const s = sources.get(id);
  if (!s) throw new Error('the samples of this source are gone (the file was replaced); load it again');
  return s;
}

/** A copy of a stored source's column (x, y, z, lines, timeS, temperatureC, headingDeg; of the samples from..to when given) or its rejected lines. */
function columnOf(s, field, from = null, to = null) {
  return field === 'rejectedLines' ? s.store.rejectedLines() : s.store.column(field, from ?? undefined, to ?? undefined);
}

/** Replace {$step} markers by the sources' stores and {$source, field} markers by copies of their columns. */
function resolve(v) {
  if (Array.isArray(v)) return v.map(resolve);
  if (v && typeof v === 'object' && !ArrayBuffer.isView(v)) {
    if ('$step' in v) return source(v.$step).store;
    if ('$source' in v) return columnOf(source(v.$source), v.field);
    const o = {};
    for (const [k, x] of Object.entries(v)) o[k] = resolve(x);
    return o;
  }
  return v;
}

function release(id) {
  const s = sources.get(id);
  if (s) s.store.free();
  sources.delete(id);
}

/** A result without its per-sample series (a second fit kept for its trace only). */
function slim(v) {
  if (!v || typeof v !== 'object') return v;
  const o = {};
  for (const [k, x] of Object.entries(v)) {
    if (ArrayBuffer.isView(x)) continue;
    o[k] = x && typeof x === 'object' && !Array.isArray(x) ? slim(x) : x;
  }
  return o;
}

function transferables(v, out = new Set(), depth = 0) {
  if (!v || typeof v !== 'object' || depth > 4) return [...out];
  if (ArrayBuffer.isView(v)) {
    const b = v.buffer;
    if (b !== wasmMemory && b instanceof ArrayBuffer && b.byteLength >= 4096) out.add(b);
    return [...out];
  }
  for (const x of Array.isArray(v) ? v : Object.values(v)) if (x && typeof x === 'object') transferables(x, out, depth + 1);
  return [...out];
}

/**
 * Keep a store as a source (its samples stay in wasm memory); the page gets the coverage views'
 * bins (the wasm API's coverageBins: counts per equal-area bin of 2° of azimuth × 1/60 of z, the
 * bins of charts.js binOf and DirectionGrid, and which 1° of azimuth holds a sample), so that it
 * draws a million samples' coverage without a per-sample series.
 */
function putSource(store) {
  const id = nextSource++;
  sources.set(id, { store });
  const { grid, azimuthDegrees } = store.coverageBins();
  return { source: id, count: store.count, grid, azimuthDegrees };
}

/** Samples the page sent (a serial capture), kept in a store. */
function putColumns(m) {
  const store = new api.SampleStore(m.x, m.y, m.z, { timeS: m.timeS || null, temperatureC: m.temperatureC || null, rejectedLines: m.rejectedLines || [] });
  return putSource(store);
}

function sourceColumns(id, fields, from = null, to = null) {
  const s = source(id);
  const out = {};
  for (const f of fields) out[f] = columnOf(s, f, from, to);
  return out;
}

// ------------------------------------------------------------------ a file's SHA-256

/**
 * Files up to this size are hashed by the browser's own SHA-256 (crypto.subtle: native code,
 * many times faster than the wasm's), which takes the whole file at once, so that it is held in
 * memory while it is hashed; larger ones (and a browser without crypto.subtle) by the wasm's
 * streaming hashFile, a slice at a time.
 */
const SUBTLE_HASH_MAX_BYTES = 64 << 20;

/** The certificate's record of a file, `{ name, bytes, sha256 }` (as the wasm's InputRecord). */
async function hashOf(file, name) {
  if (globalThis.crypto && crypto.subtle && file.size <= SUBTLE_HASH_MAX_BYTES) {
    try {
      const digest = new Uint8Array(await crypto.subtle.digest('SHA-256', await file.arrayBuffer()));
      return { name, bytes: file.size, sha256: Array.from(digest, (b) => b.toString(16).padStart(2, '0')).join('') };
    } catch { /* the wasm's, then */ }
  }
  return api.hashFile(file, name);
}

// ------------------------------------------------------------------ reading a file in slices

/**
 * Read a File into a SampleStore, kept as a source: the wasm reads the file itself
 * (readTableFile: web-sys, the file's stream by a BYOB reader into one buffer, or its slices)
 * and parses it as it comes in its streaming TableReader (line ends, a line or a character cut
 * between slices, columns, units, rejected lines). Only the progress messages are here; no
 * byte or column of the file is ever in JS.
 */
async function loadFile(id, file, options, limits) {
  const progress = (frac, live = null) => self.postMessage({ id, progress: frac, live });
  return loadedReply(await api.readTableFile(file, options, limits, progress), putSource);
}
