// The fluxcal field page: DOM wiring. Parsing and fitting are the wasm API's (pkg/fluxcal.js);
// files are read in slices, parsed and fitted in a Web Worker (engine.js, worker.js), where their
// samples stay; the page gets the results (moved, not copied) and charts them decimated. File
// contents only ever reach the DOM through textContent.
// Here: the start, the fit of both steps, the downloads and applying a calibration, the example,
// the certificate and the offline copy; the page's parts are their own modules (www/README.md).
import init, * as wasm from '../pkg/fluxcal.js';
import { Engine, MAX_FILE_BYTES, tooBigMessage } from './engine.js';
import * as charts from './charts.js';
import { readFileText, wireDropZone } from './sources.js';
import { download, samplesCsvBlobOf } from './exports.js';
import * as guided from './guided.js';
import { historyReady, setupHistory } from './history.js';
import { methodName, renderResults, renderTrace, renderComponents, resultSummary } from './results.js';
import { $, el, message, fixed, showError, clearError, nextTask } from './dom.js';
import { STEP, page, hooks } from './state.js';
import { loadFile, textFile, drawCoverage } from './steps.js';
import { renderSerialUi, setupSerial } from './capture.js';
import { today, setupSession, certificateOptions } from './session.js';

// dist/fluxcal.html sets this: the wasm as base64 and the worker as a blob: URL.
const single = globalThis.__FLUXCAL_SINGLE || null;

function base64Bytes(s) {
  const bin = atob(s);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}

// what steps.js and capture.js call back into
hooks.updateButtons = updateButtons;

// ------------------------------------------------------------------ state

let loadedDoc = null;  // a calibration loaded from a file
let applied = null;    // { name, data } corrected new data
let busy = false;

const has = (s) => !!(s && s.count > 0);

function updateButtons() {
  const o = STEP.ortho.source, t = STEP.tilt.source;
  $('run').disabled = busy || !(has(o) || has(t));
  $('run').textContent = has(o) && has(t) ? 'Fit both steps' : has(o) ? 'Fit step 1' : has(t) ? 'Fit step 2' : 'Fit';
  const doc = page.result && page.result.doc;
  $('export-json').disabled = !doc;
  $('export-header').disabled = !doc;
  $('export-csv-ortho').disabled = !(doc && has(o));
  $('export-csv-tilt').disabled = !(doc && has(t));
  $('apply-download').disabled = !applied;
  $('apply-download-iaga').disabled = !(applied && applied.iaga);
  $('print-certificate').disabled = !doc;
  updateTasks();
  // (a capture that waits for a reload, sources.js needsReload, is not in the worker)
  const n = page.capture && !page.capture.needsReload ? page.capture.count : 0;
  $('serial-use-ortho').disabled = n === 0;
  $('serial-use-tilt').disabled = n === 0;
  $('serial-download').disabled = n === 0;
  $('serial-unread').hidden = !(page.capture && page.capture.unread.length);
  $('serial-discard').disabled = !(page.capture && !page.capture.needsReload && (page.capture.meta || page.capture.connected));
}

/** The task list in the header: each step's state in a word or two. */
function updateTasks() {
  const cap = page.capture;
  const set = (key, state, words) => {
    $(`task-${key}`).textContent = words;
    $(`task-${key}`).closest('li').dataset.state = state;
  };
  const o = STEP.ortho.source, t = STEP.tilt.source;
  if (cap && cap.connected) set('source', 'active', 'capturing');
  else if (has(o) || has(t) || (cap && cap.count)) set('source', 'done', 'done');
  else set('source', 'todo', 'to do');
  for (const step of [STEP.ortho, STEP.tilt]) {
    const src = step.source;
    if (step.fit && has(src)) set(step.key, 'done', 'fitted');
    else if (has(src)) set(step.key, 'active', `${src.count} samples`);
    else set(step.key, 'todo', 'to do');
  }
  if (busy) set('result', 'active', 'fitting…');
  else if (page.result) set('result', 'done', 'done');
  else set('result', 'todo', 'to do');
}

/**
 * The answer comes to the user: said in the role=status line, and the result's heading scrolled
 * into view and focused (after any fit: the example, a file, a capture).
 */
function showAnswer(res, focusAtStart) {
  $('fit-verdict').replaceChildren(...guided.fitVerdict({
    ortho: res.ortho, tilt: res.tilt, coverage: STEP.ortho.coverage, sectors: STEP.tilt.sectorsCovered ?? null,
  }).map((line) => el('span', { text: line })));
  // the focus moves only if the user has not moved it since the fit began (say, to type in a field meanwhile)
  const focus = document.activeElement;
  if (focus === focusAtStart || focus === document.body || focus === null) {
    const h = $('result-h');
    h.scrollIntoView({ block: 'start' });
    h.focus({ preventScroll: true });
  }
  // (said after the focus has moved, so that the heading's name does not cut the announcement short)
  $('result-summary').textContent = resultSummary(res);
}

/** The steps' coverage views and gates (and the capture's), after a fit or a failed one. */
function redrawSteps() {
  drawCoverage(STEP.ortho);
  drawCoverage(STEP.tilt);
  if (page.capture) renderSerialUi();
}

// ------------------------------------------------------------------ fitting

const orthoParams = (o) => ({ model: o.model, alphaDeg: o.alphaDeg, betaDeg: o.betaDeg, gammaDeg: o.gammaDeg, gains: o.gains, offsetsNt: o.offsetsNt });
/** The method run beside the chosen one for the trace chart. */
const otherMethod = (m, step) => (step === 'tilt' ? (m === 'paper-cg' ? 'closed-form' : 'paper-cg') : (m === 'lm' ? 'paper-cg' : 'lm'));

function orthoOptions() {
  const o = { model: $('ortho-model').value, method: $('ortho-method').value, robust: { enabled: $('robust').checked } };
  const ref = $('ortho-ref').value.trim();
  if (ref !== '') o.referenceFieldNt = Number(ref);
  const refU = $('ortho-ref-u').value.trim();
  if (ref !== '' && refU !== '') o.referenceFieldUNt = Number(refU);
  if (page.reference) o.referenceMode = $('reference-mode').value;
  return o;
}
function tiltOptions() {
  const level = $('level-u-deg').value.trim();
  return { method: $('tilt-method').value, ...(level !== '' ? { levelU_deg: Number(level) } : {}) };
}
/**
 * A step's samples as the pipeline takes them: the worker's stored columns, with the file lines
 * (outliers are named by line), the units' source, and the times and temperatures where the file had them.
 */
function stepInput(src) {
  // the source's SampleStore in the worker: its samples, lines, rejected lines, units source, times and temperatures
  return src ? page.engine.step(src.source) : null;
}

/** The site check's options (site and date), or a note on why there is none. */
function siteOptions() {
  const text = $('site').value.trim();
  if (!text) return { options: {} };
  const site = guided.parseSite(text);
  if (!site) return { options: {}, note: `No site check: the site "${text}" is not "lat,lon" in degrees.` };
  const date = $('session-date').value;
  if (!date) return { options: {}, note: 'No site check: give the session date beside the site.' };
  return { options: { site, date } };
}

/**
 * The pixel columns the charts' data are decimated to in wasm (calibrate's chartColumns): the
 * page's width, so that no chart is wider; each chart cuts them to its own width.
 */
function chartColumns() {
  return Math.min(16384, Math.max(480, Math.ceil(document.documentElement.clientWidth || 1200)));
}

/**
 * The samples' times for a chart's x axis (a step's chart.x, whose first value is the first
 * sample's time): clock time (UTC) for times since 1970, else seconds from the first sample;
 * `at(times)` puts other times (a reference series') on the same axis.
 */
function timeline(timeS) {
  if (!timeS || !timeS.length) return null;
  const t0 = timeS[0];
  if (t0 >= 1e9) return { x: timeS, clock: true, at: (t) => t };
  const at = (t) => Float64Array.from(t, (v) => v - t0);
  return { x: at(timeS), clock: false, at };
}

/**
 * The same samples fitted with the other method (the search-trace chart's second series), after
 * the answer is shown: res.orthoOther and res.tiltOther; the notes of a method that could not fit.
 */
async function compareMethods(res, { orthoIn, refIn, oo, to, t }) {
  const notes = [];
  if (res.ortho) {
    // the same samples, reference and model (the one chosen, when auto) with the other method
    const om = otherMethod(oo.method, 'ortho');
    const other = { ...oo, method: om, model: res.ortho.model, temperature: res.ortho.temperature ? 'auto' : 'off' };
    try { res.orthoOther = (await page.engine.callSlim('calibrate', { orthogonality: orthoIn, referenceSeries: refIn }, { orthogonality: other, series: false })).orthogonality; } catch (e) { notes.push(`step 1 with ${methodName(om)}: ${message(e)}`); }
  }
  if (res.tilt) {
    const tm = otherMethod(to.method, 'tilt');
    try {
      res.tiltOther = (await page.engine.callSlim('calibrate', { tilt: stepInput(t) }, { tilt: { ...to, method: tm, orthogonality: res.ortho ? orthoParams(res.ortho) : null }, series: false })).tilt;
    } catch (e) { notes.push(`step 2 with ${methodName(tm)}: ${message(e)}`); }
  }
  return notes;
}

async function run() {
  if (busy) return;
  clearError();
  $('run-status').textContent = 'fitting…';
  await Promise.all([STEP.ortho.loading, STEP.tilt.loading].map((p) => p && p.catch(() => {})));
  const o = has(STEP.ortho.source) ? STEP.ortho.source : null;
  const t = has(STEP.tilt.source) ? STEP.tilt.source : null;
  if (!o && !t) { showError('Load samples for step 1 and/or step 2 first (a file, the serial capture, or the example).'); return; }
  busy = true;
  updateButtons();
  $('run-status').textContent = page.engine.mode === 'worker' ? 'fitting in the background worker…' : 'fitting…';
  const started = performance.now();
  const focusAtStart = document.activeElement;
  // (the phases of a fit, for the benchmark's account of where the page's time goes)
  performance.mark('fluxcal:fit-start');
  try {
    const oo = orthoOptions(), to = tiltOptions();
    const site = siteOptions();
    const orthoIn = stepInput(o);
    const refIn = o && page.reference ? { timeS: page.reference.timeS, totalNt: page.reference.totalNt } : null;
    // One pipeline for one step or both: the core builds the document.
    // the charts' data come decimated to the page's width (the series of a million samples stay in wasm)
    // the certificate's identification, the time of issue and the input files' records
    const certificate = certificateOptions([o, t].filter((s) => s && s.input).map((s) => s.input));
    const r = await page.engine.call('calibrate', { orthogonality: orthoIn, tilt: stepInput(t), referenceSeries: refIn }, { orthogonality: oo, tilt: to, ...site.options, certificate, chartColumns: chartColumns() });
    performance.mark('fluxcal:fit-calibrated');
    const res = { doc: r.document, ortho: r.orthogonality, tilt: r.tilt, siteNote: site.note || null, reference: refIn && page.reference };
    // the charts' x axes: the samples' times, when they have them (chart.x is then their time)
    res.time = {};
    for (const [key, f] of [['ortho', res.ortho], ['tilt', res.tilt]]) {
      if (f && f.chart && f.chart.xIsTime) res.time[key] = timeline(f.chart.x);
    }
    page.result = res;
    STEP.ortho.fit = res.ortho;
    STEP.tilt.fit = res.tilt;
    $('certificate').hidden = true;
    try {
      // every fit is kept, with the sensor and site typed above
      res.saved = await (await historyReady).add(res.doc, { sensor: $('sensor-name').value.trim(), site: $('site').value.trim() });
    } catch (e) {
      res.historyNote = `This fit is not kept in the history: ${message(e)}`;
    }
    performance.mark('fluxcal:fit-kept');
    await nextTask();
    // the answer first; the other method's fit (for the search-trace chart only) after it
    await renderResults(res, [], () => page.result);
    redrawSteps();
    try { showAnswer(res, focusAtStart); } catch (e) { $('result-summary').textContent = `The fit is shown below; its summary could not be made: ${message(e)}`; }
    performance.mark('fluxcal:fit-shown');
    const shownMs = Math.round(performance.now() - started);
    const where = page.engine.mode === 'worker' ? 'in a Web Worker' : 'inline';
    if ($('compare-methods').checked) {
      $('run-status').textContent = `result in ${shownMs} ms; the other method is fitted for the search-trace chart…`;
      const notes = await compareMethods(res, { orthoIn, refIn, oo, to, t });
      // (the answer is on screen: a trace chart that cannot be drawn is a note, not an error)
      try { renderTrace(res); } catch (e) { notes.push(`the search-trace chart: ${message(e)}`); }
      // a second method that could not fit these samples only means no second trace
      if (notes.length) $('fit-info').textContent += notes.map((n) => ` · no second trace: ${n}`).join('');
    }
    $('run-status').textContent = `done in ${Math.round(performance.now() - started)} ms (${where}; the result in ${shownMs} ms)`;
  } catch (e) {
    // no result: nothing may say the steps are fitted
    page.result = null;
    STEP.ortho.fit = null;
    STEP.tilt.fit = null;
    $('run-status').textContent = '';
    $('result-summary').textContent = '';
    $('fit-verdict').textContent = '';
    showError(message(e));
    $('results').hidden = true;
    $('charts').hidden = true;
    redrawSteps();
  } finally {
    busy = false;
    updateButtons();
  }
}

// ------------------------------------------------------------------ output

/**
 * A stored source corrected with `doc`, a range of samples at a time (the worker corrects each
 * range in wasm: a million samples' corrected columns are never whole in JS or in wasm), with
 * each sample's file line when it came from a file: what samplesCsvBlobOf reads.
 */
const correctedRanges = (source, doc, withLines) => async (from, to) => {
  // at each sample's temperature, when the document has temperature terms and the file a temperature column
  const a = await page.engine.apply(source, doc, from, to);
  const { lines } = withLines ? await page.engine.columns(source, ['lines'], from, to) : { lines: null };
  return { ...a, lines };
};

async function exportCorrected(step) {
  const src = step.source;
  try {
    const blob = await samplesCsvBlobOf(src.count, correctedRanges(src.source, page.result.doc, src.kind === 'file'), `${step.label} samples from ${src.name}, corrected with the fitted calibration (fluxcal ${wasm.version()}), nT`);
    download(`fluxcal-corrected-${step.key === 'ortho' ? 'step1' : 'step2'}.csv`, blob, 'text/csv');
  } catch (e) {
    showError(`Corrected CSV: ${message(e)}`);
  }
}

async function loadCalibrationFile(file) {
  clearError();
  try {
    const text = await readFileText(file);
    loadedDoc = wasm.parseCalibration(text);
    const parts = [];
    if (loadedDoc.orthogonality) parts.push(`α ${fixed(loadedDoc.orthogonality.alphaDeg, 5)}°, β ${fixed(loadedDoc.orthogonality.betaDeg, 5)}°, γ ${fixed(loadedDoc.orthogonality.gammaDeg, 5)}°`);
    if (loadedDoc.tilt) parts.push(`θ ${fixed(loadedDoc.tilt.thetaDeg, 5)}°, φ ${fixed(loadedDoc.tilt.phiDeg, 5)}°`);
    $('apply-status').textContent = `Loaded ${file.name}: ${parts.join('; ') || 'no corrections'}. Now choose data to correct.`;
  } catch (e) {
    loadedDoc = null;
    showError(`Calibration ${file.name}: ${message(e)}`);
  }
}

async function applyToFile(file) {
  clearError();
  applied = null;
  updateButtons();
  const doc = loadedDoc || (page.result && page.result.doc);
  if (!doc) { showError('Load a calibration file (or fit one above) before choosing data to correct.'); return; }
  let got = null;
  try {
    if (file.size > MAX_FILE_BYTES) throw new Error(tooBigMessage(file.size));
    $('apply-status').textContent = `reading ${file.name}…`;
    got = await page.engine.load(file, {}, (f) => { $('apply-status').textContent = `reading ${file.name}… ${Math.floor(f * 100)} %`; });
    const blob = await samplesCsvBlobOf(got.count, correctedRanges(got.source, doc, true), `${file.name} corrected with ${loadedDoc ? 'a loaded' : 'the fitted'} calibration (fluxcal ${wasm.version()}), nT`);
    // IAGA-2002 needs each sample's time: the core says so in its words when the file has none
    let iaga = null, iagaNote = '';
    try {
      iaga = await page.engine.iaga(got.source, doc, `${file.name} corrected with ${loadedDoc ? 'a loaded' : 'the fitted'} calibration`);
    } catch (e) {
      iagaNote = ` No IAGA-2002: ${message(e)}`;
    }
    applied = { name: file.name, blob, iaga };
    $('apply-status').textContent = `${file.name}: ${got.count} samples corrected${got.rejectedCount ? `, ${got.rejectedCount} lines rejected` : ''}. Download below.${iagaNote}`;
  } catch (e) {
    $('apply-status').textContent = `${file.name}: not corrected.`;
    showError(`Apply to ${file.name}: ${message(e)}`);
  }
  if (got) page.engine.release(got.source);
  updateButtons();
}

// ------------------------------------------------------------------ example

async function loadExample() {
  clearError();
  // the paper fits the angles model: keep its figures (auto would choose the full model here)
  $('ortho-model').value = 'angles';
  $('model-note').textContent = "The paper's example is fitted with the paper's angles model, so that its figures are the paper's; choose auto to let the held-out error pick the model (it picks full for Table 1).";
  const t = wasm.paperTables();
  const ok1 = await loadFile(STEP.ortho, textFile("the paper's Table 1 (example)", t.table1Csv));
  const ok2 = await loadFile(STEP.tilt, textFile("the paper's Table 2 (example)", t.table2Csv));
  if (ok1 && ok2) await run();
}

// ------------------------------------------------------------------ start

// What the user does before the engine has started (a file chosen, text pasted, the example
// clicked, say while the wasm still downloads) is queued and done, in order, once it has.
let engineReady = null;
let engineStarted = false;
const whenReady = (fn, waiting) => (...args) => {
  if (engineStarted) return fn(...args);
  if (waiting) waiting(...args);
  return engineReady.then(() => fn(...args), () => {}); // a failed start is shown by main()
};
const waitingFor = (step) => (what) => {
  const label = $(`${step.key}-source`);
  label.textContent = `${what && what.name ? what.name : 'pasted text'}: waiting for the engine to start, then it is read…`;
  label.className = 'source pending';
};

/**
 * The engine's code, fetched and compiled once per page load: the page's instance and the
 * worker's are both made from this one WebAssembly.Module (posted to the worker), so the
 * 1.2 MB wasm is neither downloaded nor compiled twice.
 */
async function compileEngine() {
  if (single) return WebAssembly.compile(base64Bytes(single.wasmBase64));
  const url = new URL('../pkg/fluxcal_bg.wasm', import.meta.url);
  const response = await fetch(url);
  if (!response.ok) throw new Error(`the engine (${url.pathname}) could not be loaded: HTTP ${response.status}`);
  // (a server that sends no application/wasm type takes the slower road, not a failure)
  if (WebAssembly.compileStreaming && /application\/wasm/.test(response.headers.get('content-type') || '')) {
    return WebAssembly.compileStreaming(response);
  }
  return WebAssembly.compile(await response.arrayBuffer());
}

async function startEngine() {
  const module = await compileEngine();
  await init({ module_or_path: module });
  page.engine = new Engine(wasm);
  const workerUrl = single ? single.workerUrl : new URL('./worker.js', import.meta.url);
  const mode = await page.engine.start(workerUrl, module, single ? single.workerType : 'module');
  $('engine').textContent = `fluxcal ${wasm.version()} · fits ${mode === 'worker' ? 'in a Web Worker' : 'inline (no worker)'}`;
  $('engine').dataset.mode = mode;
  $('version-line').textContent = `fluxcal ${wasm.version()} (wasm), uPlot charts. ${single ? 'Single-file build.' : ''}`;
  engineStarted = true;
}

async function main() {
  $('session-date').value = today(); // a file's clock times may set it once read
  engineReady = startEngine();
  engineReady.catch(() => {});
  // the inputs work at once: what arrives before the engine waits for it
  for (const step of [STEP.ortho, STEP.tilt]) {
    wireDropZone($(`${step.key}-drop`), $(`${step.key}-file`), {
      onFile: whenReady((f) => loadFile(step, f), waitingFor(step)),
      onText: whenReady((name, text) => loadFile(step, textFile(name, text)), (name) => waitingFor(step)({ name })),
    });
  }
  $('load-example').addEventListener('click', whenReady(loadExample, () => { $('run-status').textContent = 'the example runs as soon as the engine has started…'; }));
  $('error-close').addEventListener('click', clearError);
  await engineReady;
  $('run').addEventListener('click', run);
  $('trace-step').addEventListener('change', () => page.result && renderTrace(page.result));
  $('components-step').addEventListener('change', () => page.result && renderComponents(page.result));
  $('export-json').addEventListener('click', () => {
    try { download('fluxcal-calibration.json', wasm.serializeCalibration(page.result.doc), 'application/json'); } catch (e) { showError(`Calibration document: ${message(e)}`); }
  });
  $('export-header').addEventListener('click', () => {
    try { download('fluxcal_calibration.h', wasm.calibrationCHeader(page.result.doc), 'text/x-c'); } catch (e) { showError(`C header: ${message(e)}`); }
  });
  $('export-csv-ortho').addEventListener('click', () => exportCorrected(STEP.ortho));
  $('export-csv-tilt').addEventListener('click', () => exportCorrected(STEP.tilt));
  $('load-calibration').addEventListener('change', (ev) => { const f = ev.target.files[0]; ev.target.value = ''; if (f) loadCalibrationFile(f); });
  $('apply-file').addEventListener('change', (ev) => { const f = ev.target.files[0]; ev.target.value = ''; if (f) applyToFile(f); });
  $('apply-download').addEventListener('click', () => applied && download(`${applied.name.replace(/\.[^.]*$/, '')}-corrected.csv`, applied.blob, 'text/csv'));
  $('apply-download-iaga').addEventListener('click', () => applied && applied.iaga && download(`${applied.name.replace(/\.[^.]*$/, '')}-corrected.iaga2002.txt`, applied.iaga, 'text/plain'));
  // the rest of the set-up in tasks of its own, not all in the task of the worker's 'ready'
  // message (a phone's first long task: Lighthouse's TBT)
  for (const step of [STEP.ortho, STEP.tilt]) { await nextTask(); drawCoverage(step); }
  await nextTask();
  await setupSerial();
  await nextTask();
  await setupGuided();
  updateButtons();
  document.body.dataset.ready = 'true';
  registerServiceWorker();
}

// ------------------------------------------------------------------ planner, history, certificate

async function setupGuided() {
  setupSession();
  await nextTask();
  guided.setupPlanner({ engine: page.engine, $ });
  await setupHistory();
  $('print-certificate').addEventListener('click', () => {
    if (!page.result) return;
    const o = STEP.ortho;
    const gate = o.fit ? guided.readiness(o.coverage, o.fit) : null;
    guided.renderCertificate($('certificate'), {
      site: $('site').value.trim(), gate, coverage: o.coverage ? o.coverage.percent : null, doc: page.result.doc,
      round: wasm.roundToUncertainty,
    });
    $('certificate').hidden = false;
    window.print();
  });
}

/**
 * The offline copy (sw.js): over http(s) only, never from file:// or the single file. It says how
 * it went in the footer, quietly: a page that cannot keep an offline copy still works online.
 */
async function registerServiceWorker() {
  if (single || !('serviceWorker' in navigator) || !/^https?:$/.test(location.protocol)) return;
  const note = el('span', { id: 'offline-state', 'data-testid': 'offline-state' });
  $('version-line').append(' ', note);
  let failure = null;
  try {
    await navigator.serviceWorker.register(new URL('./sw.js', import.meta.url));
  } catch (e) {
    failure = e; // offline with a copy already kept, the update check fails: the copy still serves
  }
  if (failure && !navigator.serviceWorker.controller) {
    note.textContent = `No offline copy: ${message(failure)}`;
    note.dataset.state = 'failed';
    return;
  }
  await navigator.serviceWorker.ready;
  const cache = (await caches.keys().catch(() => [])).find((k) => k.startsWith('fluxcal-'));
  note.textContent = `Kept for offline use in this browser${cache ? ` (${cache})` : ''}${failure ? '; no update check now (offline?)' : ''}.`;
  note.dataset.state = 'ready';
  if (cache) note.dataset.cache = cache;
}

main().catch((e) => {
  showError(`The page could not start: ${message(e)}`);
  $('engine').textContent = 'not started';
});
