// The session's inputs, on step 1's side of the page: the sensor name and site (remembered in
// localStorage), the session date (today's, or the samples' clock times' unless it was typed)
// and "use my location", which way the Earth's field points there (for the hints), the
// readiness targets, and the reference series (parseReferenceSeries in the worker).
import * as wasm from '../pkg/fluxcal.js';
import { readFileText } from './sources.js';
import * as guided from './guided.js';
import { $, message, fixed, showError, clearError } from './dom.js';
import { STEP, page, hooks } from './state.js';
import { drawCoverage } from './steps.js';
import { renderSerialUi } from './capture.js';

let dateTouched = false; // the session date was typed (not today's, nor the samples')

const pad2 = (n) => String(n).padStart(2, '0');
/** Today's date in this browser's time zone, YYYY-MM-DD. */
export const today = () => { const d = new Date(); return `${d.getFullYear()}-${pad2(d.getMonth() + 1)}-${pad2(d.getDate())}`; };
const isoDate = (s) => new Date(s * 1000).toISOString().slice(0, 10);
const isoTime = (s) => new Date(s * 1000).toISOString().replace(/\.000Z$/, 'Z').replace('T', ' ');

/** A file's samples with clock times (since 1970) set the session date, unless it was typed. */
function dateFromSamples(timeS) {
  if (dateTouched || !timeS || !timeS.length || !(timeS[0] >= 1e9)) return;
  const d = isoDate(timeS[0]);
  if ($('session-date').value === d) return;
  $('session-date').value = d;
  updateSessionSummary();
  $('location-status').textContent = `The session date is the samples' (${d}, UTC); change it if it is not.`;
  updateFieldSense();
}

// The readiness targets: shown in the inputs, set in guided.TARGETS, kept in localStorage.
const TARGET_INPUTS = [['target-angle', 'angleDeg', 1], ['target-gain', 'gain', 1], ['target-offset', 'offsetNt', 1], ['target-coverage', 'coverage', 100]];
const TARGETS_KEY = 'fluxcal.targets';
function showTargets() {
  for (const [id, key, scale] of TARGET_INPUTS) $(id).value = String(+(guided.TARGETS[key] * scale).toPrecision(6));
}
function setupTargets() {
  try {
    const kept = JSON.parse(localStorage.getItem(TARGETS_KEY) || 'null');
    if (kept) guided.setTargets(kept);
  } catch { /* nothing kept, or not usable: the defaults */ }
  showTargets();
  const apply = (t) => {
    try {
      guided.setTargets(t);
      $('targets-status').textContent = '';
      try { localStorage.setItem(TARGETS_KEY, JSON.stringify(guided.TARGETS)); } catch { /* not remembered */ }
    } catch (e) {
      $('targets-status').textContent = `Target not changed: ${message(e)}.`;
      showTargets();
    }
    renderSerialUi();
    drawCoverage(STEP.ortho);
  };
  for (const [id, key, scale] of TARGET_INPUTS) {
    $(id).addEventListener('change', () => apply({ [key]: Number($(id).value) / scale }));
  }
  $('targets-reset').addEventListener('click', () => { apply({ ...guided.DEFAULT_TARGETS }); showTargets(); });
}

function setupSiteAndDate() {
  $('session-date').addEventListener('input', () => { dateTouched = true; });
  $('session-date').addEventListener('change', () => { dateTouched = true; updateFieldSense(); });
  const status = (t) => { $('location-status').textContent = t; };
  $('use-location').addEventListener('click', () => {
    // asked only now, on the click: the page never looks up the location by itself
    if (!('geolocation' in navigator) || !navigator.geolocation) {
      status('This browser gives no location (navigator.geolocation is missing): type the site as lat,lon.');
      return;
    }
    status('asking the browser for the location…');
    navigator.geolocation.getCurrentPosition((pos) => {
      const c = pos.coords;
      $('site').value = `${c.latitude.toFixed(4)}, ${c.longitude.toFixed(4)}`;
      updateSessionSummary();
      try { localStorage.setItem('fluxcal.site', $('site').value); } catch { /* no storage: not remembered */ }
      status(`Site from this device's location (±${Math.round(c.accuracy)} m).`);
      updateFieldSense();
    }, (err) => {
      status(`No location from the browser (${err && err.message ? err.message : 'unavailable'}): type the site as lat,lon.`);
    }, { timeout: 20000, maximumAge: 600000 });
  });
}

function referenceSummary() {
  const p = $('reference-summary');
  $('reference-clear').hidden = !page.reference;
  if (!page.reference) { p.textContent = DEFAULT_REFERENCE_TEXT; p.dataset.loaded = 'false'; return; }
  const sp = page.reference.span;
  const clock = sp.startS >= 1e9;
  const from = clock ? isoTime(sp.startS) : `${fixed(sp.startS, 1)} s`;
  const to = clock ? isoTime(sp.endS) : `${fixed(sp.endS, 1)} s`;
  p.dataset.loaded = 'true';
  p.textContent = `${page.reference.name}: ${sp.values} values of F from ${from} to ${to} (${fixed((sp.endS - sp.startS) / 60, 1)} min), every ${Number.isFinite(sp.cadenceS) ? String(Number(sp.cadenceS.toPrecision(4))) : "—"} s`
    + `${page.reference.rejectedCount ? `; ${page.reference.rejectedCount} lines rejected (${page.reference.rejectedLines.slice(0, 3).map((r) => `line ${r.line}: ${r.reason}`).join('; ')})` : ''}.`
    + ' Step 1 is fitted against it (its samples need times in the same scale).';
}
let DEFAULT_REFERENCE_TEXT = '';

async function loadReference(file) {
  clearError();
  try {
    const text = await readFileText(file);
    const r = await page.engine.call('parseReferenceSeries', text);
    page.reference = { name: file.name, timeS: r.timeS, totalNt: r.totalNt, span: r.span, rejectedCount: r.rejectedLines.length, rejectedLines: r.rejectedLines };
  } catch (e) {
    page.reference = null;
    showError(`Reference series ${file.name}: ${message(e)}`);
  }
  referenceSummary();
}

function setupReference() {
  DEFAULT_REFERENCE_TEXT = $('reference-summary').textContent;
  $('reference-file').addEventListener('change', (ev) => { const f = ev.target.files[0]; ev.target.value = ''; if (f) loadReference(f); });
  $('reference-clear').addEventListener('click', () => { page.reference = null; referenceSummary(); });
  referenceSummary();
  const note = $('model-note').textContent;
  $('ortho-model').addEventListener('change', () => { $('model-note').textContent = note; });
}

const remember = (id, key) => {
  const input = $(id);
  try { input.value = localStorage.getItem(key) || ''; } catch { /* no storage: nothing remembered */ }
  input.addEventListener('change', () => { try { localStorage.setItem(key, input.value.trim()); } catch { /* ignore */ } });
};

function updateFieldSense() {
  page.field = guided.fieldSense(wasm, $('site').value, $('session-date').value);
  $('field-sense').textContent = `the field points ${page.field.note}`;
  drawCoverage(STEP.ortho);
  if (page.capture && page.capture.count) renderSerialUi();
}

// steps.js and capture.js call it when samples with times arrive
hooks.dateFromSamples = dateFromSamples;

// The scale of raw counts is the sensor's: remembered per sensor name.
const scaleKey = () => `fluxcal.scaleNtPerCount.${$('sensor-name').value.trim()}`;
function setupCountsScale() {
  const load = () => { try { $('scale-nt-per-count').value = localStorage.getItem(scaleKey()) || ''; } catch { /* no storage */ } };
  load();
  $('sensor-name').addEventListener('change', load);
  $('scale-nt-per-count').addEventListener('change', () => {
    try { localStorage.setItem(scaleKey(), $('scale-nt-per-count').value.trim()); } catch { /* not remembered */ }
  });
}

/** The certificate's fields, remembered in this browser (ids of index.html's #cert-fields). */
const CERT_FIELDS = ['sensor-make', 'sensor-model', 'cert-customer', 'cert-laboratory', 'cert-operator', 'cert-authorized-by',
  'reference-instrument', 'reference-serial', 'reference-certificate', 'level-u-deg'];

/**
 * The certificate's part of calibrate's options (`certificate: {…}`), from the session's
 * fields: the sensor's identity (its serial is the sensor name), who and where, the reference's
 * traceability, the time of issue (UTC, now) and the input files' records.
 */
export function certificateOptions(inputs) {
  const v = (id) => $(id).value.trim() || null;
  return {
    sensor: { make: v('sensor-make'), model: v('sensor-model'), serial: v('sensor-name') },
    customer: v('cert-customer'), laboratory: v('cert-laboratory'), operator: v('cert-operator'), authorizedBy: v('cert-authorized-by'),
    location: v('site'), referenceInstrument: v('reference-instrument'), referenceSerial: v('reference-serial'),
    referenceCertificateId: v('reference-certificate'),
    issuedUtc: new Date().toISOString().replace(/\.\d{3}Z$/, 'Z'),
    inputs,
  };
}

/** Wire the session's inputs, in this order: sensor and site, date and location, targets, reference series, the field's sense. */
export function setupSession() {
  remember('sensor-name', 'fluxcal.sensor');
  for (const id of CERT_FIELDS) remember(id, `fluxcal.${id}`);
  setupCountsScale();
  remember('site', 'fluxcal.site');
  setupSiteAndDate();
  setupTargets();
  setupReference();
  $('site').addEventListener('change', updateFieldSense);
  updateFieldSense();
  for (const id of ['sensor-name', 'site', 'session-date', 'scale-nt-per-count']) $(id).addEventListener('input', updateSessionSummary);
  updateSessionSummary();
}

/** The closed "Sensor and site" disclosure says what it holds: the sensor, the site, the date. */
export function updateSessionSummary() {
  const v = (id) => $(id).value.trim();
  const parts = [v('sensor-name') || 'no sensor name', v('site') ? `site ${v('site')}` : 'no site', v('session-date')];
  if (v('scale-nt-per-count')) parts.push(`counts × ${v('scale-nt-per-count')} nT`);
  $('session-summary').textContent = `: ${parts.filter(Boolean).join(' · ')}`;
}
