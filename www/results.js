// The fit's results: each parameter with u (k = 1) and U (k, ≈95 %), the spreads before and after, how each step was fitted,
// the warnings in the core's words, the model choice, the outliers, the drift trend in words,
// the site check and the firmware matrix (correctionMatrix); then the results' charts, one per
// task, from the steps' chart data (decimated in wasm to the page's width). Display only: every
// figure is the wasm API's.
import * as wasm from '../pkg/fluxcal.js';
import * as charts from './charts.js';
import { $, el, message, fixed, sig, nextTask, withUncertainty } from './dom.js';

/** A fit method's name in words. */
export const methodName = (m) => ({ lm: 'Levenberg–Marquardt', 'paper-cg': "paper's gradient search", 'closed-form': 'closed form' }[m] || m);

/**
 * A parameter's row: with a standard uncertainty u, the value and u rounded to u (GUM 7.2.6,
 * the wasm API's roundToUncertainty: u to two significant digits, the value to the same place)
 * and U = k·u with its k (`unc`: the step's uncertainty statement; `key` picks the parameter
 * in its `expanded`); without one (a fixed or derived figure), `digits` decimals, or 'sig' for
 * 3 significant digits (tiny values such as κ).
 */
function paramRow(name, testid, value, u, unit, digits, unc = null, key = null) {
  let text, uText = '—', bigText = '—', kText = null;
  if (u > 0 && Number.isFinite(value)) {
    const r = withUncertainty(wasm.roundToUncertainty, value, u, unc, key);
    [text, uText, bigText] = [r.value, r.u, r.big];
    if (r.k != null) kText = `k = ${r.k.toFixed(2)}`;
  } else {
    text = digits === 'sig' ? sig(value) : fixed(value, digits);
    if (u === 0) uText = 'fixed';
  }
  const v = el('td', { class: 'value', text, 'data-label': 'value' });
  if (testid) v.setAttribute('data-testid', testid);
  const s = el('td', { text: uText, 'data-label': 'u (k = 1)' });
  if (testid) s.setAttribute('data-testid', `${testid}-sd`);
  const b = el('td', { 'data-label': 'U (≈95 %)' }, bigText, kText && el('span', { class: 'k', text: kText }));
  if (testid) b.setAttribute('data-testid', `${testid}-U`);
  return el('tr', {}, el('td', { text: name }), v, s, b, unit ? el('td', { text: unit, 'data-label': 'unit' }) : el('td', { text: '' }));
}

/**
 * The answer in one line, as the page announces it (the result's role=status line): each angle
 * with its u (rounded to u as in the table), then the spreads before → after.
 */
export function resultSummary(res) {
  const pm = (v, u, unit) => {
    if (!(u > 0 && Number.isFinite(v))) return `${fixed(v, 5)}${unit}`;
    const [a, b] = wasm.roundToUncertainty(v, u);
    return `${a}${unit} ± ${b}${unit}`;
  };
  const o = res.ortho, t = res.tilt, parts = [];
  if (o) parts.push(`α ${pm(o.alphaDeg, o.stdErr.alphaDeg, '°')}, β ${pm(o.betaDeg, o.stdErr.betaDeg, '°')}, γ ${pm(o.gammaDeg, o.stdErr.gammaDeg, '°')}`);
  if (t) parts.push(`θ ${pm(t.thetaDeg, t.stdErr.thetaDeg, '°')}, φ ${pm(t.phiDeg, t.stdErr.phiDeg, '°')}`);
  const spreads = [];
  if (o) spreads.push(`|B| std ${fixed(o.before.stdNt, 1)} → ${fixed(o.after.stdNt, 1)} nT`);
  if (t) spreads.push(`Bz std ${fixed(t.before.stdNt, 1)} → ${fixed(t.after.stdNt, 1)} nT`);
  return `${parts.join('; ')}; ${spreads.join(', ')}`;
}

/**
 * The results of a fit (`res`: app.js's result), then its charts one per task while
 * `current()` is still `res` (once the page holds another result, this one's are not drawn).
 */
export async function renderResults(res, notes, current) {
  const body = $('params-body');
  body.textContent = '';
  const o = res.ortho, t = res.tilt;
  if (o) {
    const u = o.uncertainty;
    body.append(paramRow('α (alpha): X axis out of the XY plane', 'result-alpha', o.alphaDeg, o.stdErr.alphaDeg, '°', 5, u, 'alphaDeg'));
    body.append(paramRow('β (beta): Y axis out of the XY plane', 'result-beta', o.betaDeg, o.stdErr.betaDeg, '°', 5, u, 'betaDeg'));
    body.append(paramRow('γ (gamma): Y axis towards X', 'result-gamma', o.gammaDeg, o.stdErr.gammaDeg, '°', 5, u, 'gammaDeg'));
    if (o.model === 'full') {
      const at = o.temperature ? ` at ${fixed(o.temperature.t0C, 2)} °C` : '';
      ['x', 'y', 'z'].forEach((a, i) => body.append(paramRow(`gain k${a}${at}`, `result-k${a}`, o.gains[i], o.stdErr.gains[i], '', 6, u, ['gains', i])));
      ['x', 'y', 'z'].forEach((a, i) => body.append(paramRow(`offset o${a}${at}`, `result-o${a}`, o.offsetsNt[i], o.stdErr.offsetsNt[i], 'nT', 1, u, ['offsetsNt', i])));
    }
    if (o.temperature) {
      const tt = o.temperature;
      body.append(paramRow('T0: the temperature the gains and offsets are at', 'result-t0', tt.t0C, NaN, '°C', 2));
      ['x', 'y', 'z'].forEach((a, i) => body.append(paramRow(`ω${a}: offset o${a} per °C`, `result-omega-${a}`, tt.omegaNtPerC[i], tt.stdErr.omegaNtPerC[i], 'nT/°C', 4)));
      ['x', 'y', 'z'].forEach((a, i) => body.append(paramRow(`κ${a}: gain k${a} per °C`, `result-kappa-${a}`, tt.kappaPerC[i], tt.stdErr.kappaPerC[i], '/°C', 'sig')));
    }
    // |B| is absolute only against a reference field; else it is in the Z axis's units
    body.append(o.fieldUNt > 0
      ? paramRow("total field |B| after correction (the reference's scale)", 'result-field', o.fieldNt, o.fieldUNt, 'nT', 1)
      : o.referenceFieldNt != null || (res.doc && res.doc.reference && res.doc.reference.kind !== 'series')
        ? paramRow("total field |B| after correction (the reference's)", 'result-field', o.fieldNt, NaN, 'nT', 1)
        : paramRow('|B| after correction, in Z-axis units (kz = 1)', 'result-field', o.fieldNt, NaN, 'Z units', 1));
  } else {
    for (const id of ['alpha', 'beta', 'gamma']) body.append(paramRow(id, `result-${id}`, NaN, NaN, '°', 5));
  }
  if (t) {
    const u = t.uncertainty;
    body.append(paramRow('θ (theta): X axis against the turn axis', 'result-theta', t.thetaDeg, t.stdErr.thetaDeg, '°', 5, u, 'thetaDeg'));
    body.append(paramRow('φ (phi): Y axis against the turn axis', 'result-phi', t.phiDeg, t.stdErr.phiDeg, '°', 5, u, 'phiDeg'));
    body.append(paramRow('vertical field after correction', 'result-vertical', t.verticalNt, NaN, 'nT', 1));
  } else {
    for (const id of ['theta', 'phi']) body.append(paramRow(id, `result-${id}`, NaN, NaN, '°', 5));
  }

  const sp = $('spreads-body');
  sp.textContent = '';
  const spreadRow = (label, s, testid) => el('tr', { 'data-testid': testid },
    el('td', { text: label }), el('td', { text: `${fixed(s.before.stdNt, 1)} nT`, 'data-label': 'before std' }), el('td', { text: `${fixed(s.after.stdNt, 1)} nT`, 'data-label': 'after std' }),
    el('td', { text: `${fixed(s.before.ptpNt, 1)} nT`, 'data-label': 'before p–p' }), el('td', { text: `${fixed(s.after.ptpNt, 1)} nT`, 'data-label': 'after p–p' }));
  if (o) sp.append(spreadRow('step 1: |B|', o, 'spread-ortho'));
  if (t) sp.append(spreadRow('step 2: Bz', t, 'spread-tilt'));

  const info = [];
  const describe = (label, f) => `${label}: ${methodName(f.method)}, ${f.samples} samples, ${f.iterations} iterations, ${f.termination}, condition number ${sig(f.conditionNumber)}`;
  if (o) info.push(describe('step 1', o));
  if (t) info.push(describe('step 2', t));
  // a second method that could not fit these samples only means no second trace
  for (const n of notes) info.push(`no second trace: ${n}`);
  $('fit-info').textContent = info.join(' · ');

  const w = $('warnings');
  w.textContent = '';
  const warn = (text) => w.append(el('div', { class: 'warning', text }));
  if (o) for (const s of o.warnings) warn(`Step 1: ${s}`);
  if (t) for (const s of t.warnings) warn(`Step 2: ${s}`);
  if (o && o.termination === 'max-iterations') warn('Step 1: the search stopped at its iteration limit without converging; the figures may be off.');
  if (t && t.termination === 'max-iterations') warn('Step 2: the search stopped at its iteration limit without converging; the figures may be off.');
  if (!o) warn('Step 2 was fitted without an orthogonality correction (no step 1 samples).');
  if (res.historyNote) warn(res.historyNote);
  if (res.siteNote) warn(res.siteNote);
  renderModelChoice(o);
  renderOutliers(o);
  renderSiteCheck(res.doc.siteCheck);
  renderMatrix(res.doc);
  $('results').hidden = false;
  $('charts').hidden = false;
  await renderCharts(res, current);
}

function renderMatrix(doc) {
  const box = $('matrix-box');
  box.textContent = '';
  let m;
  try { m = wasm.correctionMatrix(doc); } catch (e) { box.append(el('p', { class: 'muted', text: `No firmware matrix: ${message(e)}` })); return; }
  box.append(el('p', { class: 'small', text: 'For firmware, both corrections in one: B = M · (B_raw − o). The C header holds the same numbers in full precision.' }));
  const t = el('table', { class: 'matrix-table' });
  m.matrix.forEach((row, i) => {
    const tr = el('tr', {}, el('th', { text: i === 1 ? 'M =' : '' }));
    for (const v of row) tr.append(el('td', { text: fixed(v, 8) }));
    tr.append(el('th', { text: i === 1 ? 'o =' : '' }), el('td', { text: `${fixed(m.offsetsNt[i], 2)} nT` }));
    t.append(tr);
  });
  box.append(t);
}

/** The charts, one per task (from the steps' chart data, decimated in wasm to the page's width). */
async function renderCharts(res, current) {
  if (!res) return;
  const { ortho: o, tilt: t } = res;
  const fig = (id, show) => { $(id).closest('figure').hidden = !show; };
  const oTime = o ? res.time.ortho || null : null;
  fig('chart-magnitude', !!o);
  fig('chart-bz', !!t);
  fig('chart-drift', !!oTime);
  renderDriftWords(o, !!oTime);
  // A result holds at least one step, so the residual histogram always has something to show.
  const steps = [() => charts.histogramChart($('chart-histogram'), o ? o.chart.histogram : null, t ? t.chart.histogram : null)];
  if (o) steps.push(() => charts.magnitudeChart($('chart-magnitude'), o.chart, oTime));
  // with a reference series: |B| after and the reference's F (the core's residuals are against the level)
  const ref = oTime && o.referenceSeries && res.reference ? { x: oTime.at(res.reference.timeS), values: res.reference.totalNt } : null;
  $('drift-caption').textContent = ref
    ? '|B| after the correction and the reference series\' F, against time (outliers not drawn)'
    : '|B| residual against time (drift): |B| after the correction − its level (outliers not drawn)';
  if (oTime) steps.push(() => charts.driftChart($('chart-drift'), o.chart, oTime, ref));
  if (t) steps.push(() => charts.bzChart($('chart-bz'), t.chart.azimuth));
  steps.push(() => renderTrace(res), () => renderComponents(res));
  for (const f of steps) {
    await nextTask();
    if (current() !== res) return;
    f();
  }
}

/** Fig. 3 and the parameters per iteration for the step chosen (`trace-step`): one series per method. */
export function renderTrace(result) {
  const sel = $('trace-step');
  let which = sel.value;
  if (which === 'ortho' && !result.ortho) which = 'tilt';
  if (which === 'tilt' && !result.tilt) which = 'ortho';
  sel.value = which;
  const main = which === 'ortho' ? result.ortho : result.tilt;
  const other = which === 'ortho' ? result.orthoOther : result.tiltOther;
  const traces = [{ label: methodName(main.method), trace: main.trace }];
  if (other) traces.push({ label: methodName(other.method), trace: other.trace });
  charts.traceChart($('chart-trace'), traces);
  const names = main.correlation.parameters.filter((p) => p.endsWith('_deg')).map((p) => p.replace(/_deg$/, ''));
  charts.paramsChart($('chart-params'), traces, names);
}

/** The components chart of the step chosen (`components-step`). */
export function renderComponents(result) {
  const sel = $('components-step');
  let which = sel.value;
  if (which === 'tilt' && !result.tilt) which = 'ortho';
  if (which === 'ortho' && !result.ortho) which = 'tilt';
  sel.value = which;
  const f = which === 'tilt' ? result.tilt : result.ortho;
  charts.componentsChart($('chart-components'), f.chart, result.time[which] || null);
}

// ------------------------------------------------------------------ model choice, outliers, drift, site check

function renderModelChoice(o) {
  const box = $('model-choice');
  box.textContent = '';
  const mc = o && o.modelChoice;
  box.hidden = !mc;
  if (!mc) return;
  box.append(el('p', {}, 'Model ', el('strong', { text: mc.chosen, 'data-testid': 'model-chosen' }),
    `, chosen by its ${mc.folds}-fold held-out |B| error (the richer model is kept only when it predicts left-out samples better):`));
  const table = el('table', {});
  table.append(el('tr', {}, el('th', { text: 'candidate' }), el('th', { text: 'held-out RMS |B| error' })));
  for (const c of mc.compared) {
    const tr = el('tr', { class: c.model === mc.chosen ? 'chosen' : '', 'data-testid': `model-candidate-${c.model}` },
      el('td', { text: `${c.model}${c.model === mc.chosen ? ' (chosen)' : ''}` }),
      el('td', { text: c.refused ? `refused: ${c.refused}` : `${fixed(c.heldOutRmsNt, 2)} nT` }));
    table.append(tr);
  }
  box.append(table);
}

const MAX_OUTLIERS_LISTED = 50;
function renderOutliers(o) {
  const list = o ? o.outliers : [];
  $('outliers-box').hidden = list.length === 0;
  $('outliers-count').textContent = String(list.length);
  const ul = $('outliers');
  ul.textContent = '';
  for (const q of list.slice(0, MAX_OUTLIERS_LISTED)) {
    ul.append(el('li', { text: `${q.line != null ? `line ${q.line}` : `sample ${q.sample}`}: residual ${fixed(q.residualNt, 1)} nT` }));
  }
  if (list.length > MAX_OUTLIERS_LISTED) ul.append(el('li', { text: `… and ${list.length - MAX_OUTLIERS_LISTED} more` }));
}

const signed = (v, d) => (Number.isFinite(v) ? `${v >= 0 ? '+' : '−'}${Math.abs(v).toFixed(d)}` : '—');
/** The residual trend in words (the core's rate, change and their σ; per minute for reading). */
function renderDriftWords(o, shown) {
  const p = $('drift-trend');
  const tr = o && o.residualTrend;
  if (!shown || !tr) { p.textContent = shown ? 'No residual trend was computed for these samples.' : ''; return; }
  const minutes = tr.spanS / 60;
  const against = o.referenceSeries ? `the reference series (${o.referenceSeries.mode})` : 'the corrected |B| level';
  p.textContent = `Residual trend against ${against}: ${signed(tr.changeNt, 1)} ± ${fixed(tr.changeStdErrNt, 1)} nT over ${fixed(minutes, 1)} min`
    + ` (${signed(tr.rateNtPerS * 60, 3)} ± ${fixed(tr.rateStdErrNtPerS * 60, 3)} nT/min, ±1σ).`
    + (o.referenceSeries ? '' : ' A drift of the field during the session shows here; a reference series takes it out.');
}

function renderSiteCheck(sc) {
  const box = $('site-check');
  box.textContent = '';
  box.hidden = !sc;
  if (!sc) { delete box.dataset.flagged; return; }
  box.dataset.flagged = sc.flagged ? 'true' : 'false';
  const m = sc.model, u = m.uncertainty;
  box.append(el('p', {}, el('strong', { text: `Site check against ${m.model}` }),
    ` at ${fixed(m.site.latDeg, 4)}°, ${fixed(m.site.lonDeg, 4)}°, ${fixed(m.site.altKm, 1)} km, ${fixed(m.dateDecimalYear, 2)}: `,
    el('strong', { text: sc.flagged ? 'the measured field differs from the model' : 'the measured field agrees with the model', class: sc.flagged ? 'bad' : 'good' })));
  const table = el('table', {});
  table.append(el('tr', {}, el('th', { text: '' }), el('th', { text: 'model ±1σ' }), el('th', { text: 'measured' }), el('th', { text: 'difference' })));
  const row = (name, mv, uv, unit, d, meas, diff) => el('tr', {}, el('td', { text: name }),
    el('td', { text: `${fixed(mv, d)} ± ${fixed(uv, d)} ${unit}` }),
    el('td', { text: meas == null ? '—' : `${fixed(meas, d)} ${unit}` }),
    el('td', { text: diff == null ? '—' : `${signed(diff, d)} ${unit}` }));
  // With the model as the reference the measured F is the model's own: no difference shown.
  if (sc.fIndependent === false) {
    table.append(el('tr', {}, el('td', { text: 'total field F' }),
      el('td', { text: `${fixed(m.fNt, 0)} ± ${fixed(u.fNt, 0)} nT` }),
      el('td', { text: 'the reference' }), el('td', { text: 'not checked' })));
  } else {
    table.append(row('total field F', m.fNt, u.fNt, 'nT', 0, sc.measuredFNt, sc.fDifferenceNt));
  }
  table.append(row('inclination', m.inclinationDeg, u.inclinationDeg, '°', 2, sc.measuredInclinationDeg, sc.inclinationDifferenceDeg));
  table.append(row('declination', m.declinationDeg, u.declinationDeg, '°', 2, null, null));
  table.append(row('horizontal H', m.hNt, u.hNt, 'nT', 0, null, null));
  table.append(row('vertical Z', m.zNt, u.zNt, 'nT', 0, null, null));
  box.append(table);
  for (const n of sc.notes) box.append(el('p', { class: 'small', text: n }));
  if (sc.measuredInclinationDeg == null) box.append(el('p', { class: 'muted small', text: 'The inclination is measured from the tilt step (a level turn); with step 1 alone only F is compared.' }));
}
