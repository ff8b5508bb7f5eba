// The fit worker: the wasm API behind postMessage, so a long read, parse or fit never freezes the page.
// Protocol (page -> worker; every reply carries the request's id):
//   {type:'init', wasm?: Uint8Array}                 -> {type:'ready'} | {type:'init-failed', message}
//   {id, fn, args, slim?}                            -> {id, ok, value | message}   one wasm API call
//   {id, op:'load', file, options, limits}           -> {id, progress, text}…, then {id, ok, value}
//   {id, op:'put', x, y, z, t?, rejectedLines?}     -> {id, ok, value}   samples from the page (transferred)
//   {id, op:'columns', source, fields}               -> {id, ok, value}   copies of a stored source's columns
//   {op:'release', source}                           (no reply)
// A stored source stays here, so fits on a million samples do not ship them back and forth: an
// argument {$source: id, field: 'x'} stands for that source's column. Float64Arrays in replies are
// transferred (moved, not copied). No number about the data is computed here: parsing, directions and
// fits are the wasm API's; this file only slices the file, joins the slices' columns and offsets
// their line numbers.
import init, * as api from '../pkg/fluxcal.js';

const allowed = new Set(['parseTable', 'fitOrthogonality', 'fitTilt', 'calibrate', 'leaveOneOut', 'applyCalibration', 'directions', 'version']);
let ready = null;
let wasmMemory = null;
const sources = new Map();
let nextSource = 1;

self.onmessage = async (ev) => {
  const msg = ev.data;
  if (msg.type === 'init') {
    ready = init(msg.wasm ? { module_or_path: msg.wasm } : undefined);
    try {
      const out = await ready;
      wasmMemory = out && out.memory ? out.memory.buffer : null;
      self.postMessage({ type: 'ready', version: api.version() });
    } catch (e) {
      self.postMessage({ type: 'init-failed', message: String(e && e.message || e) });
    }
    return;
  }
  if (msg.op === 'release') { sources.delete(msg.source); return; }
  const { id } = msg;
  try {
    await ready;
    let value;
    if (msg.op === 'load') value = await loadFile(id, msg.file, msg.options || {}, msg.limits || {});
    else if (msg.op === 'put') value = putSource({ x: msg.x, y: msg.y, z: msg.z, t: msg.t || null, lines: null, rejectedLines: msg.rejectedLines || [] });
    else if (msg.op === 'columns') value = sourceColumns(msg.source, msg.fields);
    else {
      if (!allowed.has(msg.fn)) throw new Error(`the worker has no function ${msg.fn}`);
      value = api[msg.fn](...resolve(msg.args));
      if (msg.slim) value = slim(value);
    }
    self.postMessage({ id, ok: true, value }, transferables(value));
  } catch (e) {
    self.postMessage({ id, ok: false, message: String(e && e.message || e) });
  }
};

// ------------------------------------------------------------------ stored sources

function source(id) {
  const s = sources.get(id);
  if (!s) throw new Error('the samples of this source are gone (the file was replaced); load it again');
  return s;
}

/** Replace {$source, field} markers in plain objects and arrays by the stored columns. */
function resolve(v) {
  if (Array.isArray(v)) return v.map(resolve);
  if (v && typeof v === 'object' && !ArrayBuffer.isView(v)) {
    if ('$source' in v) return source(v.$source)[v.field];
    const o = {};
    for (const [k, x] of Object.entries(v)) o[k] = resolve(x);
    return o;
  }
  return v;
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
 * The coverage views' bins of the samples' directions (from the wasm API's directions): counts per
 * 2° × 2° of azimuth × elevation (charts.js DirectionGrid's bins) and which 1° of azimuth holds a
 * sample, so that the page draws a million samples without receiving or looping over them.
 */
function coverageBins(s) {
  const d = api.directions(s.x, s.y, s.z);
  const grid = new Uint32Array(180 * 90), degrees = new Uint8Array(360);
  const az = d.azimuthDeg, el = d.elevationDeg;
  for (let i = 0; i < az.length; i++) {
    const a = az[i], e = el[i];
    if (!(a >= 0) || !(e >= -90)) continue;
    grid[Math.min(89, Math.max(0, Math.floor((90 - e) / 2))) * 180 + Math.min(179, Math.floor(a / 2))]++;
    degrees[Math.min(359, Math.floor(a))] = 1;
  }
  return { grid, azimuthDegrees: degrees };
}

function putSource(s) {
  const id = nextSource++;
  sources.set(id, s);
  return { source: id, count: s.x.length, ...coverageBins(s) };
}

function sourceColumns(id, fields) {
  const s = source(id);
  const out = {};
  for (const f of fields) out[f] = s[f] && ArrayBuffer.isView(s[f]) ? s[f].slice() : s[f] ?? null;
  return out;
}

// ------------------------------------------------------------------ reading a file in slices

/** A growable Float64Array. */
class Column {
  constructor(cap) { this.a = new Float64Array(Math.max(1024, cap)); this.n = 0; }
  push(src, from = 0, offset = 0) {
    const k = src.length - from;
    if (this.n + k > this.a.length) {
      const b = new Float64Array(Math.max(this.n + k, this.a.length * 2));
      b.set(this.a.subarray(0, this.n));
      this.a = b;
    }
    if (offset === 0) this.a.set(from ? src.subarray(from) : src, this.n);
    else for (let i = from; i < src.length; i++) this.a[this.n + i - from] = src[i] + offset;
    this.n += k;
  }
  done() { return this.n === this.a.length ? this.a : this.a.slice(0, this.n); }
}

// Line breaks as the core's parser counts them: \r\n, \r or \n.
const BREAK = /\r\n|\r|\n/g;
function countBreaks(text) {
  BREAK.lastIndex = 0;
  let n = 0;
  while (BREAK.exec(text)) n++;
  return n;
}
/** The text of lines from..to (1-based, inclusive) with their line breaks. */
function lineSpan(text, from, to) {
  if (to < from) return '';
  BREAK.lastIndex = 0;
  let line = 1, begin = from === 1 ? 0 : -1;
  let m;
  while ((m = BREAK.exec(text))) {
    const end = m.index + m[0].length;
    if (line === from - 1) begin = end;
    if (line === to) return text.slice(begin, end);
    line++;
  }
  return begin >= 0 ? text.slice(begin) + '\n' : '';
}

// parseTable's refusals that only mean "no sample in this slice"
const NOTHING_HERE = /^(the file is empty|the file has only comments|no usable rows|the file has a header but no data rows)/;

async function loadFile(id, file, options, limits) {
  const sliceBytes = limits.sliceBytes || (4 << 20);
  const maxBytes = limits.maxBytes || Infinity;
  const maxSamples = limits.maxSamples || Infinity;
  const maxRejected = limits.maxRejected || 100000;
  if (file.size > maxBytes) throw new Error(limits.tooBigMessage || `the file is ${file.size} bytes, more than ${maxBytes}`);
  const progress = (frac) => self.postMessage({ id, progress: frac });
  const decoder = new TextDecoder('utf-8');
  let pos = 0, carry = '', linesBefore = 0, head = '';
  let first = null, prologue = '', prologueLines = 0, later = null;
  let x = null, y = null, z = null, lines = null;
  const rejected = [];
  let rejectedCount = 0;
  const addRejected = (r) => { rejectedCount++; if (rejected.length < maxRejected) rejected.push(r); };
  progress(0);
  while (pos < file.size || (pos === 0 && file.size === 0)) {
    const end = Math.min(file.size, pos + sliceBytes);
    const buf = await file.slice(pos, end).arrayBuffer();
    pos = end;
    const last = pos >= file.size;
    let text = carry + decoder.decode(buf, { stream: !last });
    if (last) { text += decoder.decode(); carry = ''; }
    else {
      const cut = text.lastIndexOf('\n');
      if (cut < 0) { carry = text; progress(pos / file.size); continue; }
      carry = text.slice(cut + 1);
      text = text.slice(0, cut + 1);
    }
    if (!first) {
      head = text.slice(0, 4096);
      first = api.parseTable(text, options);   // a refusal here is the file's
      const est = Math.ceil(first.x.length * (file.size / Math.max(1, pos - carry.length)) * 1.05) + 16;
      x = new Column(est); y = new Column(est); z = new Column(est); lines = new Column(est);
      x.push(first.x); y.push(first.y); z.push(first.z); lines.push(first.lines);
      for (const r of first.rejectedLines) addRejected(r);
      if (!last) {
        // what every later slice is prefixed with, so that it is read as the first one was
        const firstData = Math.min(first.lines[0], first.rejectedLines.length ? first.rejectedLines[0].line : Infinity);
        // (the lines before the first data line, then the first line that gave a sample, whose
        // sample is dropped again: so no slice is ever without a usable row, and none starts
        // with a line that could pass for a header)
        const headerPart = lineSpan(text, 1, firstData - 1);
        prologue = headerPart + lineSpan(text, first.lines[0], first.lines[0]);
        prologueLines = countBreaks(prologue);
        later = { columns: first.columnNumbers, units: first.units };
      }
    } else {
      let p = null;
      try {
        p = api.parseTable(prologue + text, later);
      } catch (e) {
        const m = String(e && e.message || e);
        if (!NOTHING_HERE.test(m)) throw new Error(`lines ${linesBefore + 1}–${linesBefore + countBreaks(text)}: ${m}`);
        if (/^no usable rows/.test(m)) addRejected({ line: linesBefore + 1, reason: `lines ${linesBefore + 1}–${linesBefore + countBreaks(text)}: ${m}` });
      }
      if (p) {
        const off = linesBefore - prologueLines;
        let from = 0;
        while (from < p.lines.length && p.lines[from] <= prologueLines) from++;
        x.push(p.x, from); y.push(p.y, from); z.push(p.z, from); lines.push(p.lines, from, off);
        for (const r of p.rejectedLines) if (r.line > prologueLines) addRejected({ line: r.line + off, reason: r.reason });
      }
    }
    linesBefore += countBreaks(text);
    if (x.n > maxSamples) throw new Error(limits.tooManyMessage || `more than ${maxSamples} samples`);
    progress(pos / file.size);
    if (last) break;
  }
  const s = { x: x.done(), y: y.done(), z: z.done(), lines: lines.done(), t: null, rejectedLines: rejected };
  const value = putSource(s);
  const k = Math.min(5, s.x.length);
  return {
    ...value,
    columns: first.columns, units: first.units, delimiter: first.delimiter, hasHeader: first.hasHeader,
    rejectedCount, rejectedLines: rejected.slice(0, 200), head,
    first: { lines: s.lines.slice(0, k), x: s.x.slice(0, k), y: s.y.slice(0, k), z: s.z.slice(0, k) },
  };
}
