// The history of calibrations (www/README.md, "History"): every successful fit is kept in the
// IndexedDB store `calibrations` (sources.js HistoryStore) with its date, sensor and site, one
// entry per calibration (a fit of the same samples with the same options updates its entry:
// `calibrationKey`); the list, two side by side with their differences, one sensor's angles over
// time, export and import. The one piece of arithmetic on figures is the differences between two saved fits,
// which are display, not a fit.
import * as wasm from '../pkg/fluxcal.js';
import * as charts from './charts.js';
import { HistoryStore } from './sources.js';
import { download } from './exports.js';
import { PARAMS, TARGETS } from './guided.js';
import { $, el, message, fixed, sig, showError, clearError } from './dom.js';

const HISTORY_FORMAT = 'fluxcal-history/1';
const ANGLES = ['alpha_deg', 'beta_deg', 'gamma_deg', 'theta_deg', 'phi_deg'];
const sectionOf = (doc, name) => (name === 'theta_deg' || name === 'phi_deg' ? doc.tilt : doc.orthogonality);
const valueOf = (doc, name) => { const s = sectionOf(doc, name); return s ? PARAMS[name].value(s) : NaN; };
const sdOf = (doc, name) => { const s = sectionOf(doc, name); return s ? PARAMS[name].sd(s) : NaN; };
const when = (ms) => new Date(ms).toLocaleString();
/** A difference with the value's decimals, or in exponent form when it is smaller than they show. */
const difference = (d, digits) => (!Number.isFinite(d) ? '—' : d === 0 ? '0' : Math.abs(d) < 0.5 * 10 ** -digits ? d.toExponential(1) : d.toFixed(digits));

/**
 * What makes two saved fits one calibration, as text (equal texts: the same), or null for an
 * entry that cannot tell (a document without its provenance, e.g. fluxcal/1, or a step with
 * neither a file's record nor the samples' times): the same samples — each input file's size and
 * SHA-256, each step's sample count and rejected lines, the samples' measured span (a serial
 * capture's identity in the document: its arrival times), the validity the samples give, the
 * reference series' summary — fitted with the same options — the document's provenance options
 * (model, method, robust, reference field, site and date, the certificate's identification…),
 * its reference, fluxcal's version — for the same sensor and site, against the same readiness
 * targets.
 */
export function calibrationKey(entry) {
  const d = entry && entry.doc;
  const p = d && d.provenance;
  if (!p || !p.options) return null;
  const steps = [d.orthogonality, d.tilt].filter(Boolean);
  const inputs = Array.isArray(p.inputs) ? p.inputs : [];
  const measured = d.session ? [d.session.measuredStartUtc ?? null, d.session.measuredEndUtc ?? null] : [null, null];
  if (inputs.length < steps.length && measured[0] == null) return null;
  const step = (s) => (s ? { samples: s.samples, rejected: (s.rejectedLines || []).length, referenceSeries: s.referenceSeries || null } : null);
  return sortedJson({
    inputs: inputs.map((i) => [i.bytes, i.sha256]), orthogonality: step(d.orthogonality), tilt: step(d.tilt), measured,
    validity: d.validity || null, options: p.options, reference: d.reference || null, software: [p.software, p.version],
    sensor: entry.sensor || '', site: entry.site || '', targets: entry.targets || null,
  });
}

/**
 * JSON text with every object's keys sorted: the key does not depend on the order the engine
 * gave the keys in (it changed once, when its documents came to keep their fields' order).
 */
function sortedJson(v) {
  const sorted = (x) => {
    if (Array.isArray(x)) return x.map(sorted);
    if (x && typeof x === 'object') return Object.fromEntries(Object.keys(x).sort().map((k) => [k, sorted(x[k])]));
    return x;
  };
  return JSON.stringify(sorted(v));
}

/** Readiness targets as kept with an entry: each a finite number, or null when they are not. */
function targetsOf(t) {
  if (!t || typeof t !== 'object') return null;
  const out = {};
  for (const k of Object.keys(TARGETS)) { if (!Number.isFinite(t[k])) return null; out[k] = t[k]; }
  return out;
}

/** The saved calibrations: list, two side by side, one sensor's angles over time, export/import. */
export class History {
  constructor({ store, wasm, $, onError }) {
    Object.assign(this, { store, wasm, $, onError });
    this.entries = [];
    this.selected = [];
  }

  /** What the status says while nothing else is to be said: that there is no store, if so. */
  storeNote() { return this.store ? '' : 'This browser cannot store the history (no IndexedDB): it lasts until the page closes.'; }

  async load() {
    if (this.store) {
      try { this.entries = await this.store.all(); } catch (e) { this.onError(`History: ${message(e)}`); }
    }
    this.$('history-status').textContent = this.storeNote();
    this.render();
  }

  /**
   * Keep a fitted calibration: a new entry, or, when the history holds the same calibration
   * (`calibrationKey`: the same samples with the same options), that entry (its latest, if
   * several) with this fit's document and time, which moves it to the top of the list.
   */
  async add(doc, { sensor, site }) {
    const entry = {
      id: `cal-${Date.now().toString(36)}-${Math.floor(Math.random() * 1e9).toString(36)}`,
      savedAt: Date.now(), sensor: sensor || '', site: site || '', version: this.wasm.version(), doc, targets: { ...TARGETS },
    };
    const key = calibrationKey(entry);
    const same = key === null ? null : this.entries.filter((e) => calibrationKey(e) === key).sort((a, b) => b.savedAt - a.savedAt)[0];
    const kept = same ? { ...same, savedAt: entry.savedAt, version: entry.version, doc, targets: entry.targets } : entry;
    if (this.store) await this.store.put(kept);
    this.entries = [...this.entries.filter((e) => e !== same), kept].sort((a, b) => a.savedAt - b.savedAt);
    this.render();
    this.$('history-status').textContent = [this.storeNote(),
      same ? `This fit is the calibration of ${when(same.savedAt)} again (the same samples and options): its entry now holds it, dated now.` : ''].filter(Boolean).join(' ');
    return kept;
  }

  render() {
    const $ = this.$;
    const list = $('history');
    list.textContent = '';
    const n = this.entries.length;
    $('history-count').textContent = String(n);
    $('history-export').disabled = n === 0;
    if (!n) {
      list.append(el('p', { class: 'muted', text: 'No calibration saved yet: each fit is kept here, with the sensor and site of "Sensor and site" (in the first card).' }));
      $('history-compare').textContent = '';
      $('history-chart-box').hidden = true;
      return;
    }
    // each cell carries its column's header (data-label): on a narrow screen a row is a card of labelled cells (style.css)
    const heads = ['compare', 'date', 'sensor', 'site', ...ANGLES.map((a) => `${PARAMS[a].label}, °`)];
    const table = el('table', { class: 'history-table' });
    const body = el('tbody');
    table.append(el('thead', {}, el('tr', {}, ...heads.map((h) => el('th', { text: h, scope: 'col' })))), body);
    for (const e of [...this.entries].reverse()) {
      const box = el('input', { type: 'checkbox', checked: this.selected.includes(e.id), 'aria-label': `compare the calibration of ${when(e.savedAt)}` });
      box.addEventListener('change', () => this.toggle(e.id, box.checked));
      const cells = [
        el('td', { class: 'pick' }, el('label', {}, box)), el('td', { class: 'when', text: when(e.savedAt) }),
        el('td', { class: 'text', text: e.sensor || '(unnamed)' }), el('td', { class: 'text', text: e.site || '—' }),
        ...ANGLES.map((a) => el('td', { class: 'num', text: fixed(valueOf(e.doc, a), 4) })),
      ];
      cells.forEach((c, i) => c.setAttribute('data-label', heads[i]));
      body.append(el('tr', { 'data-testid': 'history-entry', 'data-id': e.id }, ...cells));
    }
    list.append(table);
    this.renderCompare();
    this.renderSensors();
  }

  toggle(id, on) {
    this.selected = this.selected.filter((x) => x !== id);
    if (on) this.selected.push(id);
    if (this.selected.length > 2) this.selected = this.selected.slice(-2);
    this.render();
  }

  renderCompare() {
    const box = this.$('history-compare');
    box.textContent = '';
    const pair = this.selected.map((id) => this.entries.find((e) => e.id === id)).filter(Boolean).sort((a, b) => a.savedAt - b.savedAt);
    if (pair.length < 2) {
      box.append(el('p', { class: 'muted small', text: 'Tick two calibrations to see them side by side.' }));
      return;
    }
    const [a, b] = pair;
    const names = Object.keys(PARAMS).filter((name) => [a, b].some((e) => { const s = sectionOf(e.doc, name); return s && s.correlation.parameters.includes(name); }));
    const t = el('table', { class: 'compare-table', 'data-testid': 'history-compare-table' });
    const head = (e) => `${e.sensor || '(unnamed)'}, ${when(e.savedAt)}`;
    box.append(el('p', { class: 'small', text: `Earlier: ${head(a)}. Later: ${head(b)}.` }));
    // (each cell carries its column's header, data-label: on a narrow screen a row is a card, as the list's)
    const heads = ['parameter', 'earlier ± 1σ', 'later ± 1σ', 'later − earlier'];
    const row = (attrs, ...cells) => el('tr', attrs, ...cells.map((c, i) => { c.setAttribute('data-label', heads[i]); return c; }));
    const body = el('tbody');
    t.append(el('thead', {}, el('tr', {}, ...heads.map((h) => el('th', { text: h, scope: 'col' })))), body);
    for (const name of names) {
      const p = PARAMS[name];
      const va = valueOf(a.doc, name), vb = valueOf(b.doc, name);
      const cell = (v, s) => `${fixed(v, p.digits)} ± ${sig(s, 2)}`;
      body.append(row({ 'data-param': name }, el('td', { text: `${p.label}${p.unit ? `, ${p.unit}` : ''}` }),
        el('td', { class: 'num', text: cell(va, sdOf(a.doc, name)) }), el('td', { class: 'num', text: cell(vb, sdOf(b.doc, name)) }),
        el('td', { class: 'num', 'data-testid': `history-diff-${name}`, text: difference(vb - va, p.digits) })));
    }
    const spread = (e, k) => (e.doc[k] ? `${fixed(e.doc[k].after.stdNt, 2)} nT` : '—');
    body.append(row({}, el('td', { text: '|B| std after (step 1)' }), el('td', { class: 'num', text: spread(a, 'orthogonality') }), el('td', { class: 'num', text: spread(b, 'orthogonality') }), el('td', { class: 'none' })));
    body.append(row({}, el('td', { text: 'Bz std after (step 2)' }), el('td', { class: 'num', text: spread(a, 'tilt') }), el('td', { class: 'num', text: spread(b, 'tilt') }), el('td', { class: 'none' })));
    box.append(t);
  }

  renderSensors() {
    const sel = this.$('history-sensor');
    const sensors = [...new Set(this.entries.map((e) => e.sensor || ''))];
    const keep = sel.value;
    sel.textContent = '';
    for (const s of sensors) sel.append(el('option', { value: s, text: s || '(unnamed)' }));
    const typed = this.$('sensor-name').value.trim();
    sel.value = sensors.includes(keep) ? keep : sensors.includes(typed) ? typed : this.entries[this.entries.length - 1].sensor || '';
    this.renderChart();
  }

  renderChart() {
    const sensor = this.$('history-sensor').value;
    const rows = this.entries.filter((e) => (e.sensor || '') === sensor)
      .map((e) => ({ t: e.savedAt / 1000, values: Object.fromEntries(ANGLES.map((a) => [PARAMS[a].label, valueOf(e.doc, a)])) }));
    this.$('history-chart-box').hidden = false;
    charts.historyChart(this.$('history-chart'), rows, ANGLES.map((a) => PARAMS[a].label));
  }

  export() {
    const body = { format: HISTORY_FORMAT, exportedAt: new Date().toISOString(), calibrations: this.entries };
    download('fluxcal-history.json', JSON.stringify(body, null, 1), 'application/json');
  }

  /** Merge a history file: entries whose id is already here are skipped; each document is checked by the wasm API. */
  async import(file) {
    const status = this.$('history-status');
    let body;
    try { body = JSON.parse(await file.text()); } catch (e) { throw new Error(`${file.name} is not JSON (${message(e)})`); }
    if (!body || body.format !== HISTORY_FORMAT || !Array.isArray(body.calibrations)) throw new Error(`${file.name} is not a fluxcal history (its "format" should be "${HISTORY_FORMAT}")`);
    const entries = body.calibrations.map((e, i) => {
      if (!e || typeof e.id !== 'string' || !Number.isFinite(e.savedAt)) throw new Error(`${file.name}: calibration ${i + 1} has no id or date`);
      let doc;
      try { doc = this.wasm.parseCalibration(this.wasm.serializeCalibration(e.doc)); } catch (err) { throw new Error(`${file.name}: calibration ${i + 1}: ${message(err)}`); }
      const targets = targetsOf(e.targets);
      return { id: e.id, savedAt: e.savedAt, sensor: String(e.sensor || ''), site: String(e.site || ''), version: String(e.version || ''), doc, ...(targets ? { targets } : {}) };
    });
    let added = 0, skipped = 0;
    if (this.store) ({ added, skipped } = await this.store.merge(entries));
    const have = new Set(this.entries.map((e) => e.id));
    for (const e of entries) if (!have.has(e.id)) { have.add(e.id); this.entries.push(e); if (!this.store) added++; } else if (!this.store) skipped++;
    this.entries.sort((a, b) => a.savedAt - b.savedAt);
    this.render();
    status.textContent = `${file.name}: ${added} calibrations added, ${skipped} already here.`;
  }
}

let historyLoaded;
/** The history once it has been read from the store: a fit waits for it to be kept there. */
export const historyReady = new Promise((resolve) => { historyLoaded = resolve; });

/** Read the history from the store and wire its list's controls (export, import, the sensor's chart). */
export async function setupHistory() {
  let store = null;
  try { store = await HistoryStore.open(); } catch { store = null; }
  const history = new History({ store, wasm, $, onError: showError });
  await history.load();
  historyLoaded(history);
  $('history-sensor').addEventListener('change', () => history.renderChart());
  $('history-export').addEventListener('click', () => history.export());
  $('history-import').addEventListener('change', async (ev) => {
    const f = ev.target.files[0];
    ev.target.value = '';
    if (!f) return;
    clearError();
    try { await history.import(f); } catch (e) { showError(`History: ${message(e)}`); }
  });
}
