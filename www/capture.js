// The serial capture's view (sources.js SerialCapture does the port; the samples, the live
// estimates, the coverage bins and the store are in the worker, capture-core.js): the live
// chart, the coverage map of what has arrived, the live estimate and its convergence charts (or
// a level turn's sectors and live tilt), the readiness gate and "stop when ready", the rejected
// lines, the port's controls, and handing the capture to step 1 or step 2 (a source made in the
// worker from the capture's samples). If the worker stops, the capture comes back (sources.js)
// and the page says so.
import * as charts from './charts.js';
import { SerialCapture, serialSupported } from './sources.js';
import { download, samplesCsvBlob } from './exports.js';
import * as guided from './guided.js';
import { $, el, message, sig, showError, clearError, setText } from './dom.js';
import { STEP, page, hooks, countsScale } from './state.js';
import { setSource, coverage, showCoverage, showGateHint } from './steps.js';

let capture = null; // the SerialCapture, made once by setupSerial (also page.capture)
let liveChart = null;
let uiQueued = false;
let lastUi = 0;
/** Redraw the capture's view at most every 100 ms, however fast the lines come. */
function queueSerialUi() {
  if (uiQueued) return;
  uiQueued = true;
  setTimeout(() => { uiQueued = false; lastUi = performance.now(); renderSerialUi(); }, Math.max(0, 100 - (performance.now() - lastUi)));
}

/** Samples per 30° sector of raw azimuth (for a level turn), from the coverage bins (2° of azimuth each). */
function sectorsOf(grid) {
  const out = new Uint32Array(guided.TURN_SECTORS);
  const per = charts.AZ_BINS / guided.TURN_SECTORS;
  const g = grid.counts;
  for (let k = 0; k < g.length; k++) if (g[k]) out[Math.floor((k % charts.AZ_BINS) / per)] += g[k];
  return out;
}
let liveSectors = new Uint32Array(guided.TURN_SECTORS);
const filledSectors = () => liveSectors.filter((k) => k > 0).length;

// The live estimate: in the worker, every new sample is pushed once into the wasm LiveFit and
// LiveTilt (their moments, O(1) per sample, no copy kept), read where the capture keeps it; the
// algebraic estimates and their σ (from the same moments) come at most every 0.5 s
// (capture.live: the full model's, the angles', the tilt), and each is kept here for the
// convergence charts (at most LIVE_HISTORY_MAX rows: beyond that every other row is dropped).
const LIVE_HISTORY_MAX = 1000;
let liveSeen = -1;  // capture.liveSeq of the estimate last shown
let liveHistory = [];
let liveEstimate = null;
let liveTiltEstimate = null;
const capturePurpose = () => $('serial-purpose').value; // 'ortho' or 'tilt'
const PURPOSE_KEY = 'fluxcal.capturePurpose';
const LIVE_GROUPS = [
  ['angles', ['alpha_deg', 'beta_deg', 'gamma_deg'], 'degrees'],
  ['gains', ['kx', 'ky'], 'gain'],
  ['offsets', ['ox_nt', 'oy_nt', 'oz_nt'], 'nT'],
];

/** The live estimate as a fit section (the shape guided.readiness and guided.PARAMS read). */
function liveSection(e) {
  if (!e || !e.stdErr) return null;
  return { ...e, correlation: { parameters: e.parameters } };
}

/** A new capture: the live estimates start again, and their numbers and charts are cleared. */
function resetLive() {
  liveHistory = []; liveEstimate = null; liveTiltEstimate = null; liveSeen = -1;
  for (const id of ['live-alpha', 'live-beta', 'live-gamma', 'live-alpha-sd', 'live-beta-sd', 'live-gamma-sd', 'live-residual',
    'live-theta', 'live-theta-sd', 'live-phi', 'live-phi-sd', 'live-bz-std']) $(id).textContent = '—';
  $('live-samples').textContent = '0';
  $('live-sectors').textContent = '0';
  $('live-more').textContent = '';
  $('live-convergence-box').hidden = true;
}

function updateLiveFit() {
  const live = capture.live;
  if (!live) return;
  const fresh = capture.liveSeq !== liveSeen;
  liveSeen = capture.liveSeq;
  const turn = capturePurpose() === 'tilt';
  $('live-fit').hidden = turn;
  $('live-tilt').hidden = !turn;
  $('live-convergence-box').hidden = turn || liveHistory.length === 0;
  if (turn) { updateLiveTilt(); return; }
  const full = $('ortho-model').value !== 'angles';
  // shown: the chosen model's estimate, or the angles' while the full one is not determined;
  // the gate judges only the chosen model's
  const chosen = full ? live.full : live.angles;
  const e = chosen || (full ? live.angles : null);
  liveEstimate = chosen;
  $('live-samples').textContent = String(live.samples);
  const se = e && e.stdErr;
  for (const [id, key] of [['live-alpha', 'alphaDeg'], ['live-beta', 'betaDeg'], ['live-gamma', 'gammaDeg']]) {
    $(id).textContent = e ? e[key].toFixed(4) : '—';
    $(`${id}-sd`).textContent = se ? sig(se[key], 2) : '—';
  }
  $('live-residual').textContent = e && Number.isFinite(e.residualStdNt) ? e.residualStdNt.toFixed(2) : '—';
  const sec = liveSection(e);
  $('live-more').textContent = sec && e.parameters.includes('kx')
    ? `Gains and offsets: kx ${e.gains[0].toFixed(5)} ± ${sig(se.gains[0], 2)}, ky ${e.gains[1].toFixed(5)} ± ${sig(se.gains[1], 2)}, offsets ${e.offsetsNt.map((o, i) => `${o.toFixed(1)} ± ${sig(se.offsetsNt[i], 2)}`).join(', ')} nT`
    : '';
  if (fresh && sec && (!liveHistory.length || liveHistory[liveHistory.length - 1].n !== e.samples)) {
    const values = {}, sd = {};
    for (const name of e.parameters) { values[name] = guided.PARAMS[name].value(sec); sd[name] = guided.PARAMS[name].sd(sec); }
    liveHistory.push({ n: e.samples, values, sd });
    if (liveHistory.length > LIVE_HISTORY_MAX) liveHistory = liveHistory.filter((_, i) => i % 2 === 1 || i === liveHistory.length - 1);
    drawConvergence(e.parameters);
  }
}

/** The live tilt of a level turn, through step 1's correction when a fit gave one. */
function updateLiveTilt() {
  liveTiltEstimate = capture.live.tilt;
  const e = liveTiltEstimate;
  $('live-theta').textContent = e ? e.thetaDeg.toFixed(4) : '—';
  $('live-theta-sd').textContent = e ? sig(e.thetaStdErrDeg, 2) : '—';
  $('live-phi').textContent = e ? e.phiDeg.toFixed(4) : '—';
  $('live-phi-sd').textContent = e ? sig(e.phiStdErrDeg, 2) : '—';
  $('live-bz-std').textContent = e ? e.bzStdNt.toFixed(2) : '—';
  $('live-sectors').textContent = String(filledSectors());
}

function drawConvergence(parameters) {
  $('live-convergence-box').hidden = liveHistory.length === 0;
  for (const [group, names, unit] of LIVE_GROUPS) {
    const mine = names.filter((nm) => parameters.includes(nm));
    const box = $(`chart-convergence-${group}`);
    box.hidden = mine.length === 0;
    if (mine.length) charts.convergenceChart(box, liveHistory, mine, unit);
  }
}

/** What the worker needs from the page for the live view: step 1's document (the live tilt), the live chart's width. */
let sentDoc, sentColumns;
function configureCapture() {
  const doc = page.result && page.result.doc && page.result.doc.orthogonality ? page.result.doc : null;
  const cfg = {};
  if (doc !== sentDoc) { cfg.doc = doc; sentDoc = doc; }
  const columns = liveChart.columns;
  if (columns !== sentColumns) { cfg.chartColumns = columns; cfg.chartKeep = liveChart.keep; sentColumns = columns; }
  if (Object.keys(cfg).length) capture.configure(cfg);
}

let stoppingWhenReady = false;
/**
 * The live view belongs to the step the capture is for: shown while there is a capture (or a
 * port open), right after that step's card (step 1's attitudes, or step 2's level turn).
 */
function placeLivePanel() {
  const panel = $('serial');
  panel.hidden = !(capture.connected || capture.count || capture.meta);
  const turn = capturePurpose() === 'tilt';
  const step = $(turn ? 'step-tilt' : 'step-ortho');
  if (step.nextElementSibling !== panel) step.after(panel);
  $('serial-for').textContent = turn ? 'for step 2: a level turn' : 'for step 1: attitudes';
  // the primary action is the step's the capture is for
  $('serial-use-ortho').classList.toggle('primary', !turn);
  $('serial-use-tilt').classList.toggle('primary', turn);
}

export function renderSerialUi() {
  configureCapture();
  placeLivePanel();
  $('serial-count').textContent = String(capture.count);
  if (capture.count) updateLiveFit();
  $('serial-rate').textContent = capture.rate().toFixed(1);
  $('serial-detected').textContent = capture.meta ? capture.meta.format : '–';
  $('chart-live-empty').hidden = capture.count > 0;
  $('serial-coverage-box').hidden = capture.count === 0;
  if (capture.count) {
    // (the last samples, decimated in the worker to the chart's width)
    if (capture.chart) liveChart.show(capture.chart.data, capture.chart.shown, capture.chart.last);
    liveSectors = sectorsOf(capture.grid);
    // (shown with the gate that reads them: the live tilt comes less often than the bins)
    $('live-sectors').textContent = String(filledSectors());
    const c = charts.sphereCoverage($('serial-coverage'), capture.grid);
    showCoverage('serial', c, false);
    $('serial-coverage-text').textContent = `${c.filled} of ${c.cells} equal-area direction cells hold a sample${c.target ? '; the ring marks the emptiest region' : ''}.`;
    // the gate: this capture's coverage and the fit of step 1, if step 1 holds this capture
    const o = STEP.ortho.source;
    const mine = o && o.kind === 'serial' && capture.meta && o.captureId === capture.meta.id;
    // judged on a fit of this capture in step 1 while it is up to date, else on the live estimate;
    // a level turn (step 2) on its sectors of azimuth, live tilt and Bz spread
    const turn = capturePurpose() === 'tilt';
    const fresh = mine && STEP.ortho.fit && o.count === capture.count;
    let gate;
    if (turn) {
      gate = guided.turnReadiness(liveSectors, liveTiltEstimate);
      setText($('serial-coverage-hint'), gate.hint);
      $('serial-coverage-text').textContent = `A level turn fills one ring of the sphere: it is judged by its ${filledSectors()} of ${guided.TURN_SECTORS} sectors of 30° of azimuth, not by the percentage.`;
    } else {
      gate = fresh ? guided.readiness(c, STEP.ortho.fit) : guided.readiness(c, liveSection(liveEstimate), false, { live: true });
      showGateHint('serial', gate, c, fresh ? guided.READY_HINT : guided.LIVE_READY_HINT);
    }
    guided.renderGate($('serial-ready'), gate);
    // "stop when ready" fires once: it unticks itself, so that a reconnection to continue the
    // capture is not stopped at once by the same open gate
    if (gate.ready && capture.connected && $('serial-stop-ready').checked && !stoppingWhenReady) {
      stoppingWhenReady = true;
      $('serial-stop-ready').checked = false;
      (async () => {
        try { await capture.stop(); await useCapture(turn ? STEP.tilt : STEP.ortho); } catch (e) {
          showError(`Stopping the capture when ready: ${message(e)}`);
        } finally { stoppingWhenReady = false; renderSerialUi(); }
      })();
    }
  }
  const rej = capture.rejected;
  $('serial-rejected-box').hidden = rej.length === 0;
  $('serial-rejected-count').textContent = String(rej.length);
  const ul = $('serial-rejected');
  ul.textContent = '';
  for (const r of rej.slice(-50)) ul.append(el('li', { text: `line ${r.line}: ${r.reason}` }));
  const on = capture.connected;
  $('serial-connect').disabled = on || !serialSupported() || capture.needsReload;
  $('serial-connect').textContent = capture.meta && capture.count ? 'Connect and continue…' : 'Connect a sensor…';
  $('serial-pause').disabled = !on;
  $('serial-pause').textContent = capture.paused ? 'Resume' : 'Pause';
  $('serial-stop').disabled = !on;
  hooks.updateButtons();
}

function serialSettings() {
  return {
    baudRate: Number($('serial-baud').value),
    dataBits: Number($('serial-databits').value),
    parity: $('serial-parity').value,
    stopBits: Number($('serial-stopbits').value),
    format: $('serial-format').value,
    units: $('serial-units').value,
    scaleNtPerCount: countsScale(),
    silenceS: Number($('serial-silence').value) || 5,
  };
}

/**
 * The capture as step 1's or step 2's samples: a source made in the worker from the capture's
 * samples (they do not come to the page and back), with their arrival times (for the drift
 * check, the time axis and a reference series) and the sensor's temperature when every sample
 * has one.
 */
async function useCapture(step) {
  clearError();
  const p = capture.source();
  step.loading = p;
  step.token = (step.token || 0) + 1;
  const token = step.token;
  try {
    const got = await p;
    if (step.token !== token) { page.engine.release(got.source); return; }
    const temperatureNote = got.hasTemperature ? 'the sensor\'s temperature key'
      : got.withTemperature ? `none (only ${got.withTemperature} of ${got.samples} samples had one: temperature terms need every sample's)` : null;
    setSource(step, {
      kind: 'serial', name: `serial capture (${got.count} samples)`, source: got.source, count: got.count,
      captureId: got.captureId,
      rejectedLines: got.rejectedLines, rejectedCount: got.rejectedLines.length, detected: got.detected,
      hasTime: got.hasTime, timeColumn: got.hasTime ? 'arrival time (this computer\'s clock)' : null,
      hasTemperature: got.hasTemperature, temperatureColumn: temperatureNote,
      ...coverage(got),
    });
    if (step.key === 'ortho') hooks.dateFromSamples(got.hasTime ? [got.firstTimeS] : null);
  } catch (e) {
    showError(`Serial capture: ${message(e)}`);
  } finally {
    if (step.loading === p) step.loading = null;
  }
}

/**
 * The worker stopped and the capture came back in a new one: the steps' samples were in the
 * stopped worker (their sources are gone), and the page says what happened.
 */
function recovered(text) {
  for (const step of [STEP.ortho, STEP.tilt]) {
    if (step.source && step.source.source != null) {
      step.source = { ...step.source, source: null }; // (gone with the worker: nothing to release)
      setSource(step, null);
    }
  }
  showError(text);
  $('serial-status').textContent = capture.connected ? 'capturing (the capture continues in a new worker)' : `${capture.count} samples kept (restored in a new worker); connect to continue the capture`;
  renderSerialUi();
}

function showNotice(kind, text) {
  const n = $('serial-notice');
  if (text) { n.textContent = text; n.dataset.kind = kind; n.hidden = false; }
  else if (n.dataset.kind === kind) { n.textContent = ''; n.hidden = true; delete n.dataset.kind; }
}

export async function setupSerial() {
  const store = typeof indexedDB !== 'undefined';
  capture = new SerialCapture({
    engine: page.engine,
    newGrid: () => new charts.DirectionGrid(),
    onUpdate: queueSerialUi,
    onStatus: (state, text) => { $('serial-status').textContent = text; $('serial-status').dataset.state = state; renderSerialUi(); },
    onNotice: showNotice,
    onRecovered: recovered,
  });
  page.capture = capture; // for the buttons and the redraws in app.js and session.js
  liveChart = new charts.LiveChart($('chart-live'));
  if (!serialSupported()) {
    const n = $('serial-unsupported');
    n.hidden = false;
    n.textContent = 'This browser has no Web Serial (navigator.serial is missing): Chrome or Edge on a desktop have it, on https:// or http://127.0.0.1. Record the sensor\'s lines to a file instead and choose it beside (step 1: attitudes file, step 2: level-turn file).';
    $('serial-connect').disabled = true;
  }
  if (!store) $('serial-status').textContent = 'not connected (this browser cannot store captures: a reload will lose them)';
  try {
    if ((await capture.restore()).restored) {
      const when = new Date(capture.meta.updatedAt).toLocaleString();
      $('serial-status').textContent = `restored the capture of ${when}: ${capture.count} samples; connect to continue it`;
    }
  } catch (e) {
    $('serial-status').textContent = `could not read the stored capture: ${message(e)}`;
  }
  renderSerialUi();
  setInterval(() => { if (capture.connected) renderSerialUi(); }, 1000);
  addEventListener('pagehide', () => { capture.flush(); });

  $('serial-connect').addEventListener('click', async () => {
    clearError();
    try {
      await capture.connect(serialSettings());
    } catch (e) {
      if (e && e.name === 'NotFoundError') $('serial-status').textContent = 'no port chosen';
      else showError(`Serial: ${message(e)}`);
    }
    renderSerialUi();
  });
  $('serial-pause').addEventListener('click', () => { capture.setPaused(!capture.paused); renderSerialUi(); });
  $('serial-stop').addEventListener('click', async () => { await capture.stop(); renderSerialUi(); });
  // the purpose is remembered, so that a capture restored after a reload is shown in its step
  try { const p = localStorage.getItem(PURPOSE_KEY); if (p === 'ortho' || p === 'tilt') $('serial-purpose').value = p; } catch { /* no storage */ }
  renderSerialUi();
  $('serial-purpose').addEventListener('change', () => {
    try { localStorage.setItem(PURPOSE_KEY, capturePurpose()); } catch { /* not remembered */ }
    renderSerialUi();
  });
  $('serial-discard').addEventListener('click', async () => {
    await capture.discard();
    $('serial-connect').focus(); // (the panel with this button hides: the focus goes to what comes next)
    $('serial-status').textContent = 'not connected; the next connection starts a new capture';
    liveChart.update(new Float64Array(0), new Float64Array(0), new Float64Array(0));
    liveSectors = new Uint32Array(guided.TURN_SECTORS);
    resetLive();
    showCoverage('serial', charts.sphereCoverage($('serial-coverage'), capture.grid));
    $('serial-coverage-text').textContent = '';
    renderSerialUi();
  });
  $('serial-use-ortho').addEventListener('click', async () => { await useCapture(STEP.ortho); renderSerialUi(); });
  $('serial-use-tilt').addEventListener('click', () => useCapture(STEP.tilt));
  // the bytes that stopped the worker again and again (sources.js RECOVERIES_WITHOUT_PROGRESS), as they came
  $('serial-unread').addEventListener('click', () => {
    download('fluxcal-serial-set-aside.txt', capture.unreadBlob(), 'application/octet-stream');
  });
  $('serial-download').addEventListener('click', async () => {
    const c = await capture.columns();
    const hasT = c.t.some((v) => Number.isFinite(v));
    const hasArrival = c.arrivalS.some((v) => Number.isFinite(v));
    const hasTemperature = c.temperatureC.some((v) => Number.isFinite(v));
    // utc: each sample's arrival on this computer's clock (read back as the time column)
    download('fluxcal-serial-capture.csv', await samplesCsvBlob({ x: c.x, y: c.y, z: c.z, t: hasT ? c.t : null, utc: hasArrival ? c.arrivalS : null, temperatureC: hasTemperature ? c.temperatureC : null },
      `raw serial capture ${capture.meta ? capture.meta.id : ''}, format ${capture.meta ? capture.meta.format : ''}, uncalibrated, nT`), 'text/csv');
  });
}
