// The wasm benchmarks, on the page's main thread, over the JS API of pkg/ (what www/ calls).
// tests/page/bench.mjs serves the datasets under /bench-data/ (a Playwright route) and calls
// window.fluxcalBench.size(...) and .memory(...); each returns plain data.
import init, { parseTable, fitOrthogonality, fitTilt, applyCalibration, calibrate, TableReader, readTableFile } from '../pkg/fluxcal.js';

const wasm = await init();
const out = document.getElementById('out');

/** Median of an array of numbers. */
const median = (a) => {
  const s = [...a].sort((p, q) => p - q);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
};

/**
 * Seconds per call of fn (after a warm-up), the median of `runs` batches. A batch repeats fn until it has run at
 * least `minBatchMs` (performance.now() is coarsened to 0.1 ms outside cross-origin isolation).
 */
function time(fn, runs, minBatchMs = 20) {
  // Warm up (wasm tiers up from Liftoff to TurboFan): at least 2 calls and 100 ms.
  let result;
  let calls = 0;
  const w = performance.now();
  while (calls < 2 || (performance.now() - w < 100 && calls < 1000)) {
    result = fn();
    calls++;
  }
  const one = Math.max((performance.now() - w) / calls, 0.001);
  const reps = Math.max(1, Math.ceil(minBatchMs / one));
  const per = [];
  for (let r = 0; r < runs; r++) {
    const s = performance.now();
    for (let i = 0; i < reps; i++) result = fn();
    per.push((performance.now() - s) / reps / 1000);
  }
  return { seconds: median(per), runs, reps, result };
}

async function text(file) {
  const r = await fetch(`/bench-data/${file}`);
  if (!r.ok) throw new Error(`/bench-data/${file}: HTTP ${r.status}`);
  return r.text();
}

/** The parameters of an orthogonality result, as a small object (what fitTilt reads). */
const orthoParams = (o) => ({
  model: o.model, alphaDeg: o.alphaDeg, betaDeg: o.betaDeg, gammaDeg: o.gammaDeg, gains: o.gains, offsetsNt: o.offsetsNt,
});
const orthoReport = (r) => [r.alphaDeg, r.betaDeg, r.gammaDeg, ...(r.model === 'full' ? [r.gains[0], r.gains[1], ...r.offsetsNt] : [])];

/** Every case on one size: the attitudes file `fa`, the level-turn file `ft`. */
async function size({ label, fa, ft, runs }) {
  const ta = await text(fa);
  const tt = await text(ft);
  const rows = [];
  const row = (c, n, t, extra = {}) => rows.push({ case: c, n, label, seconds: t.seconds, runs: t.runs, reps: t.reps, ...extra });

  const p = time(() => parseTable(ta), runs);
  const a = p.result;
  const n = a.x.length;
  row('parse', n, p);
  // the page's route for a file: its bytes in 4 MiB chunks into a TableReader told the size, the
  // samples kept in wasm memory (finishStore), warm (the memory bench times a fresh page)
  const bytes = new TextEncoder().encode(ta);
  const ps = time(() => {
    const r = new TableReader();
    r.expectBytes(bytes.length);
    for (let i = 0; i < bytes.length; i += SLICE_BYTES) r.push(bytes.subarray(i, Math.min(bytes.length, i + SLICE_BYTES)));
    const s = r.finishStore();
    r.free();
    const count = s.count;
    s.store.free();
    return count;
  }, runs);
  if (ps.result !== n) throw new Error(`parse_store read ${ps.result} samples, parseTable ${n}`);
  row('parse_store', n, ps);
  const turn = parseTable(tt);
  const nt = turn.x.length;

  // series: false — the fit alone, as the native benches time it (the page asks for the chart
  // series, which cost one more correction pass and the copies out to JS).
  const fit = (name, opts) => {
    const t = time(() => fitOrthogonality(a.x, a.y, a.z, { ...opts, series: false }), runs);
    row(name, n, t, { iterations: t.result.iterations, termination: t.result.termination, params: orthoReport(t.result) });
    return t.result;
  };
  fit('ortho_angles_cmp', { model: 'angles' });
  const full = fit('ortho_full', { model: 'full' });
  fit('cg_angles_cmp', { model: 'angles', method: 'paper-cg' });

  const fitT = (name, opts) => {
    const t = time(() => fitTilt(turn.x, turn.y, turn.z, { ...opts, series: false }), runs);
    row(name, nt, t, { iterations: t.result.iterations, termination: t.result.termination, params: [t.result.thetaDeg, t.result.phiDeg] });
    return t.result;
  };
  fitT('tilt', { orthogonality: orthoParams(full) });
  fitT('cg_tilt', { orthogonality: orthoParams(full), method: 'paper-cg' });

  // the document the core's pipeline builds (not timed)
  const doc = calibrate({ orthogonality: a, tilt: turn }, { orthogonality: { model: 'full' }, series: false }).document;
  row('apply', n, time(() => applyCalibration(doc, a.x, a.y, a.z), runs));
  out.textContent += `${label}: ${rows.length} cases\n`;
  return rows;
}

/**
 * Memory of reading + full fit of one file, in a fresh page: JS heap and wasm linear memory, bytes.
 * route 'store' is the page's: the file (a Blob) read by its stream's BYOB reader in chunks of 4 MiB
 * into one buffer (the page's worker reads a File so), pushed into a TableReader told
 * the file's size, whose samples stay in wasm memory (finishStore), the coverage bins the page
 * gets with the source (coverageBins), and calibrate on that store,
 * with the charts' data decimated in wasm to a page PAGE_COLUMNS pixels wide.
 * route 'columns' is the JS API on columns: the whole text, parseTable, fitOrthogonality.
 */
/** The page's slices (www/engine.js SLICE_BYTES). */
const SLICE_BYTES = 4 << 20;
/** The width of the page the memory bench charts for (a 1080p screen's), pixel columns. */
const PAGE_COLUMNS = 1920;

async function memory({ fa, route = 'store' }) {
  // the live heap: garbage is collected first where the browser allows it (--js-flags=--expose-gc),
  // outside the timed spans, and the collector given 100 ms to free the slices' buffers (freed
  // after the collection: without the wait the reading after the file holds ~18 MB of them);
  // `collect: false` inside the spans (the reading point)
  const heap = async (collect = true) => {
    if (collect) {
      globalThis.gc?.();
      await new Promise((res) => setTimeout(res, 100));
      globalThis.gc?.();
    }
    return performance.memory?.usedJSHeapSize ?? NaN;
  };
  const wasmBytes = () => wasm.memory.buffer.byteLength;
  const points = [{ at: 'start', heap: await heap(), wasm: wasmBytes() }];
  let n, r, t0, t1, tFit;
  if (route === 'store') {
    const r0 = await fetch(`/bench-data/${fa}`);
    if (!r0.ok) throw new Error(`/bench-data/${fa}: HTTP ${r0.status}`);
    const blob = await r0.blob();
    points.push({ at: 'blob', heap: await heap(), wasm: wasmBytes() });
    t0 = performance.now();
    // as www/worker.js: the wasm reads the Blob itself (readTableFile: its stream's BYOB reader
    // into one buffer, refilled), parsing as it comes
    let reading = null;
    const t = await readTableFile(blob, undefined, { sliceBytes: SLICE_BYTES }, (f) => {
      if (!reading && f * blob.size >= 12 << 20) reading = { at: 'reading', heap: performance.memory?.usedJSHeapSize ?? NaN, wasm: wasmBytes() };
    });
    if (reading) points.push(reading);
    t.store.coverageBins(); // what the worker gives the page with a loaded source
    t1 = performance.now();
    n = t.count;
    points.push({ at: 'parse', heap: await heap(), wasm: wasmBytes() });
    tFit = performance.now();
    r = calibrate({ orthogonality: t.store }, { orthogonality: { model: 'full' }, chartColumns: PAGE_COLUMNS }).orthogonality;
    t.store.free();
  } else {
    const ta = await text(fa);
    points.push({ at: 'text', heap: await heap(), wasm: wasmBytes() });
    t0 = performance.now();
    const a = parseTable(ta);
    t1 = performance.now();
    n = a.x.length;
    points.push({ at: 'parse', heap: await heap(), wasm: wasmBytes() });
    tFit = performance.now();
    r = fitOrthogonality(a.x, a.y, a.z, { model: 'full' });
  }
  const t2 = performance.now();
  points.push({ at: 'fit', heap: await heap(), wasm: wasmBytes() });
  out.textContent += `memory (${route}): ${JSON.stringify(points)}\n`;
  return { n, route, parseSeconds: (t1 - t0) / 1000, fitSeconds: (t2 - tFit) / 1000, iterations: r.iterations, points };
}

/**
 * The whole process by the page's route, as the CLI's whole process is timed: the file (a Blob,
 * fetched before the clock starts) read by the wasm (readTableFile, 4 MiB slices) into a store,
 * then calibrate on the store with the charts decimated in wasm, full model (`fa`) and the tilt
 * of a level turn (`ft`, with the full model's parameters). The median of `runs` (after one
 * warm-up run), seconds.
 */
async function pageRoute({ fa, ft, runs }) {
  const blobOf = async (f) => {
    const r = await fetch(`/bench-data/${f}`);
    if (!r.ok) throw new Error(`/bench-data/${f}: HTTP ${r.status}`);
    return r.blob();
  };
  const [ba, bt] = [await blobOf(fa), await blobOf(ft)];
  let params = null;
  const once = async (blob, step) => {
    const s = performance.now();
    const t = await readTableFile(blob, undefined, { sliceBytes: SLICE_BYTES }, null);
    const r = step === 'orthogonality'
      ? calibrate({ orthogonality: t.store }, { orthogonality: { model: 'full' }, chartColumns: PAGE_COLUMNS })
      : calibrate({ tilt: t.store }, { tilt: { orthogonality: params }, chartColumns: PAGE_COLUMNS });
    const seconds = (performance.now() - s) / 1000;
    if (step === 'orthogonality') params = orthoParams(r.orthogonality);
    const n = t.count;
    t.store.free();
    return { seconds, n };
  };
  const rows = [];
  for (const [c, blob, step] of [['route_ortho_full', ba, 'orthogonality'], ['route_tilt', bt, 'tilt']]) {
    await once(blob, step); // warm-up (and the full model's parameters for the tilt)
    const per = [];
    let n = 0;
    for (let i = 0; i < runs; i++) ({ seconds: per[i], n } = await once(blob, step));
    rows.push({ case: c, n, seconds: median(per), runs });
  }
  return rows;
}

window.fluxcalBench = { size, memory, pageRoute };
document.body.dataset.ready = 'true';
