// Guided capture: the coverage hint in words, the readiness gate, the session planner and the
// printable certificate (the history of calibrations is history.js's). DOM only: the
// directions, fits, σ and simulated sessions are the wasm API's (directions, calibrate,
// fitOrthogonality, simulate); here they are compared with targets, put into words and tables.
// The one piece of arithmetic on figures is the planner's mean and spread of 30 simulated fits,
// which are display, not a fit.
import { $, el, message, fixed, sig, withUncertainty } from './dom.js';

/**
 * The readiness targets (www/README.md): the 1σ each fitted parameter must be below (angles in
 * degrees, gains, offsets in nT) and the share of the 120 equal-area cells a capture must cover.
 */
export const DEFAULT_TARGETS = Object.freeze({ angleDeg: 0.005, gain: 1e-4, offsetNt: 1, coverage: 0.8 });
/** The targets in use: the defaults, or what the user set (setTargets). */
export const TARGETS = { ...DEFAULT_TARGETS };
/** Set some targets; a value that is not a positive number (or a coverage above 1) is refused with the reason. */
export function setTargets(t) {
  for (const [k, v] of Object.entries(t)) {
    if (!(k in DEFAULT_TARGETS)) throw new Error(`no target named ${k}`);
    if (!(Number.isFinite(v) && v > 0 && (k !== 'coverage' || v <= 1))) {
      throw new Error(k === 'coverage'
        ? `the coverage target must be a percentage above 0 and at most 100, got ${+(v * 100).toPrecision(6)} %`
        : `the σ target must be a positive number, got ${v}`);
    }
  }
  Object.assign(TARGETS, t);
}
/** Simulated sessions per plan (seeds 1..PLAN_RUNS). */
export const PLAN_RUNS = 30;


// ------------------------------------------------------------------ parameters

/** The fitted parameters by the names the core gives them (correlation.parameters). */
export const PARAMS = {
  alpha_deg: { label: 'α', unit: '°', kind: 'angleDeg', digits: 5, value: (s) => s.alphaDeg, sd: (s) => s.stdErr.alphaDeg },
  beta_deg: { label: 'β', unit: '°', kind: 'angleDeg', digits: 5, value: (s) => s.betaDeg, sd: (s) => s.stdErr.betaDeg },
  gamma_deg: { label: 'γ', unit: '°', kind: 'angleDeg', digits: 5, value: (s) => s.gammaDeg, sd: (s) => s.stdErr.gammaDeg },
  kx: { label: 'kx', unit: '', kind: 'gain', digits: 6, value: (s) => s.gains[0], sd: (s) => s.stdErr.gains[0] },
  ky: { label: 'ky', unit: '', kind: 'gain', digits: 6, value: (s) => s.gains[1], sd: (s) => s.stdErr.gains[1] },
  kz: { label: 'kz', unit: '', kind: 'gain', digits: 6, value: (s) => s.gains[2], sd: (s) => s.stdErr.gains[2] },
  ox_nt: { label: 'ox', unit: 'nT', kind: 'offsetNt', digits: 2, value: (s) => s.offsetsNt[0], sd: (s) => s.stdErr.offsetsNt[0] },
  oy_nt: { label: 'oy', unit: 'nT', kind: 'offsetNt', digits: 2, value: (s) => s.offsetsNt[1], sd: (s) => s.stdErr.offsetsNt[1] },
  oz_nt: { label: 'oz', unit: 'nT', kind: 'offsetNt', digits: 2, value: (s) => s.offsetsNt[2], sd: (s) => s.stdErr.offsetsNt[2] },
  theta_deg: { label: 'θ', unit: '°', kind: 'angleDeg', digits: 5, value: (s) => s.thetaDeg, sd: (s) => s.stdErr.thetaDeg },
  phi_deg: { label: 'φ', unit: '°', kind: 'angleDeg', digits: 5, value: (s) => s.phiDeg, sd: (s) => s.stdErr.phiDeg },
};
const fitted = (section) => section.correlation.parameters.filter((n) => PARAMS[n]);
/** A check's σ with its unit, as the gate and the fit's verdict print it. */
const sdText = (c) => `${sig(c.sd, 2)}${c.unit === '°' ? '°' : c.unit ? ` ${c.unit}` : ''}`;
const targetText = (kind) => `${TARGETS[kind]}${kind === 'angleDeg' ? '°' : kind === 'offsetNt' ? ' nT' : ''}`;

/** Each fitted parameter's σ (from the fit's stdErr) against its target. */
export function sigmaChecks(section) {
  return fitted(section).map((name) => {
    const p = PARAMS[name];
    const sd = p.sd(section);
    return { name, label: p.label, unit: p.unit, sd, target: TARGETS[p.kind], kind: p.kind, ok: Number.isFinite(sd) && sd < TARGETS[p.kind] };
  });
}

// ------------------------------------------------------------------ coverage hint

const AXES = ['X', 'Y', 'Z'];
const MINUS = '\u2212';
const signed = (v, i) => `${v < 0 ? MINUS : '+'}${AXES[i]}`;

/** A direction in the sensor frame in words: "+Z", or "+Z and −X (between them)". */
export function axisWords(v) {
  const order = [0, 1, 2].sort((a, b) => Math.abs(v[b]) - Math.abs(v[a]));
  const [i, j] = order;
  const main = signed(v[i], i);
  return Math.abs(v[j]) >= 0.4 ? `${main} and ${signed(v[j], j)} (between them)` : main;
}

/**
 * The sentence under a coverage map: what to do next, from which cells are empty (charts.js
 * coverageSummary: the centre of the largest empty region). A sample in a cell means the
 * Earth's field pointed that way in the sensor's frame, so to fill the region around a direction
 * that axis must point along the field: down north of the magnetic equator (`fieldDown`), up
 * south of it.
 */
export function coverageHint(sum, { fieldDown = true } = {}) {
  const pct = sum.percent;
  if (!sum.filled) return 'Turn the sensor slowly through as many attitudes as you can: each axis up, down and level.';
  const target = `${Math.round(TARGETS.coverage * 100)} %`;
  if (!sum.target) return `Every direction cell holds a sample (${pct} %): fit now.`;
  const where = axisWords(sum.target);
  if (sum.fraction >= TARGETS.coverage) {
    return `Enough directions (${pct} % ≥ ${target}): fit now. ${sum.cells - sum.filled} cells are still empty, the most around ${where}.`;
  }
  let turn = '';
  const f = sum.filledMean;
  if (f) {
    const t = sum.target;
    const d = f[0] * t[0] + f[1] * t[1] + f[2] * t[2];
    if (d < -0.5) turn = ' — turn the sensor over';
    else {
      const a = [f[1] * t[2] - f[2] * t[1], f[2] * t[0] - f[0] * t[2], f[0] * t[1] - f[1] * t[0]];
      const k = [0, 1, 2].sort((p, q) => Math.abs(a[q]) - Math.abs(a[p]))[0];
      if (Math.hypot(...a) > 0.3) turn = ` — turn it about ${AXES[k]}`;
    }
  }
  return `Next: point ${where} ${fieldDown ? 'down' : 'up'}${turn}. ${sum.emptyNear} empty cells lie around there (${pct} % covered, ${target} wanted).`;
}

/** The attitudes that determine each parameter: the axes the field must lie along (or between). */
const DETERMINED_BY = {
  alpha_deg: [0, 2], beta_deg: [1, 2], gamma_deg: [0, 1],
  kx: [0], ox_nt: [0], ky: [1], oy_nt: [1], kz: [2], oz_nt: [2],
};

/**
 * The sentence once the coverage is enough but a σ is not: the parameter furthest above its
 * target (`checks`, from readiness) and the attitudes that determine it (the field along an axis
 * both ways for a gain or an offset; between two axes for the angle that couples them); null when
 * every σ meets its target.
 */
export function sigmaHint(checks, { fieldDown = true } = {}) {
  const bad = checks.filter((c) => !c.ok && DETERMINED_BY[c.name]);
  if (!bad.length) return null;
  const worst = bad.reduce((a, c) => (c.sd / c.target > a.sd / a.target ? c : a));
  const axes = DETERMINED_BY[worst.name].map((i) => AXES[i]);
  const way = fieldDown ? 'down' : 'up';
  const motion = axes.length === 1
    ? `point +${axes[0]} ${way}, then −${axes[0]} ${way}, and hold each a few seconds`
    : `turn slowly through attitudes with the field between ${axes[0]} and ${axes[1]}: point +${axes[0]} and +${axes[1]} ${way} together (halfway), then +${axes[0]} and −${axes[1]}`;
  const unit = worst.unit === '°' ? '°' : worst.unit ? ` ${worst.unit}` : '';
  return `Next: ${motion} — ${worst.label} is not determined well enough yet (σ ${sig(worst.sd, 2)}${unit}, target ${targetText(worst.kind)}).`;
}

/** A level turn's corrected Bz may spread (RMS about its mean, at the fitted tilt) by at most this, nT: more means the base is not level and still. */
export const LEVEL_BZ_STD_NT = 5;
/** Sectors of azimuth a level turn is judged in (30° each). */
export const TURN_SECTORS = 12;

const sectorText = (k) => `${k * 30}–${(k + 1) * 30}°`;

/**
 * The gate and the hint for a serial capture of a level turn (step 2): every sector of azimuth
 * filled (`sectorCounts`, samples per 30°), the live tilt's θ and φ σ below the angle target, and
 * the corrected Bz spread below LEVEL_BZ_STD_NT. `e`: LiveTilt.estimate(), or null.
 */
export function turnReadiness(sectorCounts, e) {
  const missing = [];
  sectorCounts.forEach((c, k) => { if (!c) missing.push(k); });
  const need = [];
  let hint;
  if (missing.length) {
    need.push(`${missing.length} of ${TURN_SECTORS} sectors of azimuth`);
    hint = `Next: keep turning — the azimuth sectors ${missing.slice(0, 6).map(sectorText).join(', ')}${missing.length > 6 ? ', …' : ''} are still empty.`;
  }
  if (!e) need.push('a live tilt (more of the turn)');
  else {
    const bad = [['θ', e.thetaStdErrDeg], ['φ', e.phiStdErrDeg]].filter(([, sd]) => !(sd < TARGETS.angleDeg));
    if (bad.length) need.push(`σ below target: ${bad.map(([l, sd]) => `${l} ${sig(sd, 2)}° (target ${targetText('angleDeg')})`).join(', ')}`);
    if (!(e.bzStdNt <= LEVEL_BZ_STD_NT)) {
      need.push(`a level, still base (Bz spread ${e.bzStdNt.toFixed(1)} nT, at most ${LEVEL_BZ_STD_NT} nT)`);
      hint ??= `The base is not level and still: the corrected Bz spreads ${e.bzStdNt.toFixed(1)} nT (at most ${LEVEL_BZ_STD_NT} nT). Level the base, keep it still, and turn again.`;
    }
  }
  const ready = need.length === 0;
  const text = ready
    ? `Ready (live tilt): all ${TURN_SECTORS} sectors of azimuth, θ ± ${sig(e.thetaStdErrDeg, 2)}°, φ ± ${sig(e.phiStdErrDeg, 2)}°, Bz spread ${e.bzStdNt.toFixed(2)} nT.`
    : `Not ready yet — needs ${need.join('; ')}.`;
  return { ready, text, hint: ready ? 'Enough of the turn: stop the capture and use it for step 2.' : hint || 'Keep turning slowly on the level base.' };
}

// ------------------------------------------------------------------ readiness gate

/** The hint once the gate is open. */
export const READY_HINT = 'Done: the coverage and every σ meet their targets. The fit is kept in the history; print the certificate or download the calibration.';
/** The hint once a capture's live gate is open (no fit yet). */
export const LIVE_READY_HINT = 'Enough: the coverage and every σ of the live estimate meet their targets. Stop the capture and use it for step 1.';

/**
 * Ready when the coverage reaches TARGETS.coverage and a fit of these samples gave every fitted
 * parameter a σ below its target. `fit`: the orthogonality result of these samples, or null;
 * `stale`: the samples grew since that fit; `live`: `fit` is the live estimate of a capture
 * (its σ from the moments), said in the text.
 */
export function readiness(sum, fit, stale = false, { live = false } = {}) {
  const need = [];
  const covOk = !!sum && sum.fraction >= TARGETS.coverage;
  if (!covOk) need.push(`coverage ${sum ? sum.percent : 0} % of ${Math.round(TARGETS.coverage * 100)} %`);
  let checks = [];
  if (!fit) need.push(live ? 'more samples for a live estimate with σ' : 'a fit of these samples (Fit step 1)');
  else if (stale) need.push('a new fit: samples came after the last one');
  else {
    checks = sigmaChecks(fit);
    const bad = checks.filter((c) => !c.ok);
    if (bad.length) need.push(`σ below target: ${bad.map((c) => `${c.label} ${sdText(c)} (target ${targetText(c.kind)})`).join(', ')}`);
  }
  const ready = need.length === 0;
  const worst = checks.length ? checks.reduce((a, c) => (c.sd / c.target > a.sd / a.target ? c : a)) : null;
  // after a fit of these samples the gate says what the fit shows, never "not ready" beside a result
  const text = ready
    ? `Ready${live ? ' (live estimate)' : ''}: ${sum.percent} % of the directions covered, every σ below its target (closest: ${worst.label} ${sig(worst.sd, 2)} of ${targetText(worst.kind)}).`
    : fit && !stale && !live ? `What this fit shows: ${fitShows(sum, checks)}.`
      : `Not ready yet — needs ${need.join('; ')}.`;
  return { ready, text, checks };
}

/** A fit's figures against the targets: the coverage its samples had (null: a turn's), then each σ. */
function fitShows(sum, checks) {
  const parts = [];
  if (sum) parts.push(`coverage ${sum.percent} % of the directions (target ${Math.round(TARGETS.coverage * 100)} %${sum.fraction >= TARGETS.coverage ? ', met' : ', not met'})`);
  for (const c of checks) parts.push(`σ ${c.label} ${sdText(c)} (target ${targetText(c.kind)}${c.ok ? ', met' : ', not met'})`);
  return parts.join('; ');
}

/**
 * What a fit shows, for the result (after any fit: the example, a file, a capture): step 1's
 * coverage and each σ against its target, step 2's σ and its sectors of azimuth.
 * `ortho`/`tilt`: the result's sections (or null); `coverage`: step 1's coverage summary;
 * `sectors`: step 2's sectors of 30° covered (or null). A sentence per step.
 */
export function fitVerdict({ ortho, tilt, coverage, sectors }) {
  const parts = [];
  if (ortho) {
    const gate = readiness(coverage, ortho);
    parts.push(gate.ready ? `Step 1 meets its targets: ${fitShows(coverage, gate.checks)}.` : `Step 1: ${fitShows(coverage, gate.checks)}.`);
  }
  if (tilt) {
    const checks = sigmaChecks(tilt);
    const ok = checks.every((c) => c.ok) && sectors != null && sectors >= TURN_SECTORS;
    const turn = sectors != null ? `${sectors} of ${TURN_SECTORS} sectors of 30° of azimuth covered; ` : '';
    parts.push(`Step 2${ok ? ' meets its targets' : ''}: ${turn}${fitShows(null, checks)}.`);
  }
  return parts;
}

export function renderGate(node, gate) {
  node.dataset.ready = gate.ready ? 'true' : 'false';
  node.className = `gate ${gate.ready ? 'is-ready' : 'not-ready'}`;
  node.textContent = gate.text;
}

/** The site as typed, "lat,lon" (degrees, also "lat lon" or "lat;lon"): { latDeg, lonDeg }, or null. */
export function parseSite(siteText) {
  const m = /^\s*(-?\d+(?:\.\d*)?)\s*[, ;]\s*(-?\d+(?:\.\d*)?)\s*$/.exec(siteText || '');
  return m ? { latDeg: Number(m[1]), lonDeg: Number(m[2]) } : null;
}

/**
 * Which way the Earth's field points at a site: down where WMM gives a positive inclination
 * (the wasm API's geomagneticField), up where negative; down when no site is given.
 */
export function fieldSense(wasm, siteText, date = '') {
  const site = parseSite(siteText);
  if (!site) return { down: true, note: 'down (assumed: north of the magnetic equator; give the site to be sure)' };
  try {
    const f = wasm.geomagneticField(site.latDeg, site.lonDeg, 0, date || new Date().toISOString().slice(0, 10));
    return { down: f.inclinationDeg >= 0, note: `${f.inclinationDeg >= 0 ? 'down' : 'up'} at the site (inclination ${fixed(f.inclinationDeg, 1)}°, ${f.model})` };
  } catch (e) {
    return { down: true, note: `down (assumed; the site: ${message(e)})` };
  }
}

// ------------------------------------------------------------------ planner

/**
 * "Plan a session": PLAN_RUNS simulated sessions (wasm simulate, seeds 1..N, an ideal sensor)
 * fitted in the worker (fitOrthogonality, series: false); each parameter's spread over the fits
 * (the Monte Carlo σ) beside the mean σ the fits reported.
 */
export function setupPlanner({ engine, $ }) {
  const out = $('plan-result');
  const button = $('plan-run');
  button.addEventListener('click', async () => {
    const samples = Math.round(Number($('plan-attitudes').value));
    const noiseNt = Number($('plan-noise').value);
    const model = $('plan-model').value;
    out.textContent = '';
    out.removeAttribute('data-done');
    if (!(samples >= 1) || !(noiseNt >= 0)) { out.append(el('p', { class: 'bad', text: 'Give a number of attitudes (at least 1) and a noise of 0 nT or more.' })); return; }
    button.disabled = true;
    const status = el('p', { class: 'muted', text: `simulating session 1 of ${PLAN_RUNS}…` });
    out.append(status);
    const runs = [], refusals = [];
    try {
      for (let seed = 1; seed <= PLAN_RUNS; seed++) {
        status.textContent = `simulating and fitting session ${seed} of ${PLAN_RUNS}…`;
        const sim = await engine.call('simulate', { run: 'attitudes', samples, noiseNt, seed, orthogonality: { model, alphaDeg: 0, betaDeg: 0, gammaDeg: 0 } });
        try {
          runs.push(await engine.callSlim('fitOrthogonality', sim.x, sim.y, sim.z, { model, series: false, compareWithFull: false }));
        } catch (e) { refusals.push(message(e)); }
      }
    } catch (e) {
      status.textContent = `Could not simulate: ${message(e)}`;
      button.disabled = false;
      return;
    }
    status.remove();
    renderPlan(out, { samples, noiseNt, model, runs, refusals });
    button.disabled = false;
  });
}

function renderPlan(out, { samples, noiseNt, model, runs, refusals }) {
  out.dataset.runs = String(runs.length);
  if (!runs.length) {
    out.append(el('p', { class: 'bad', text: `Every simulated session was refused: ${refusals[0]}` }));
    out.dataset.done = 'true';
    return;
  }
  const names = fitted(runs[0]);
  const table = el('table', { class: 'plan-table' });
  table.append(el('tr', {}, ...['parameter', 'spread of the fits (1σ)', 'mean reported σ', 'target', ''].map((t) => el('th', { text: t }))));
  let allOk = true;
  for (const name of names) {
    const p = PARAMS[name];
    const v = runs.map((r) => p.value(r)), s = runs.map((r) => p.sd(r));
    const mean = v.reduce((a, b) => a + b, 0) / v.length;
    const spread = v.length > 1 ? Math.sqrt(v.reduce((a, b) => a + (b - mean) ** 2, 0) / (v.length - 1)) : NaN;
    const reported = s.reduce((a, b) => a + b, 0) / s.length;
    const ok = Math.max(spread, reported) < TARGETS[p.kind];
    allOk &&= ok;
    const unit = p.unit ? (p.unit === '°' ? '°' : ` ${p.unit}`) : '';
    table.append(el('tr', { 'data-testid': `plan-row-${name}`, 'data-param': name },
      el('td', { text: p.label }),
      el('td', { class: 'num', 'data-testid': `plan-sd-${name}`, text: `${sig(spread)}${unit}` }),
      el('td', { class: 'num', 'data-testid': `plan-reported-${name}`, text: `${sig(reported)}${unit}` }),
      el('td', { class: 'num', text: targetText(p.kind) }),
      el('td', { class: ok ? 'good' : 'bad', text: ok ? 'meets it' : 'above' })));
  }
  out.append(el('p', { class: 'small', text: `${runs.length} simulated sessions of ${samples} random attitudes, ${noiseNt} nT noise, ${model} model${refusals.length ? ` (${refusals.length} refused: ${refusals[0]})` : ''}:` }), table,
    el('p', { class: allOk ? 'good small' : 'bad small', text: allOk ? 'Such a session would meet every σ target.' : 'Such a session would miss a σ target: take more attitudes, or a quieter sensor.' }));
  out.dataset.done = 'true';
}

// ------------------------------------------------------------------ certificate

/** The statement that ends a certificate (GUM; JCGM 100:2008). */
export const UNCERTAINTY_STATEMENT = 'The expanded uncertainty U is the standard uncertainty u multiplied by the coverage factor k, which for a t-distribution with ν degrees of freedom gives a coverage probability of about 95 %.';

/** A parameter's row of the certificate's table: value and u rounded to u (GUM 7.2.6), U with its k. */
function certRow(round, label, value, u, unc, key, unit, testid) {
  if (!(u > 0)) return el('tr', { 'data-testid': testid }, el('th', { scope: 'row', text: label }), el('td', { class: 'num', text: `${fixed(value, 6)}${unit}` }), el('td', { colSpan: 2, text: 'fixed (not fitted)' }));
  // (a document without an uncertainty statement, fluxcal/1's, has no U)
  const { value: v, u: su, big: sU } = withUncertainty(round, value, u, unc, key);
  return el('tr', { 'data-testid': testid },
    el('th', { scope: 'row', text: label }),
    el('td', { class: 'num', 'data-testid': `${testid}-value`, text: `${v}${unit}` }),
    el('td', { class: 'num', 'data-testid': `${testid}-u`, text: `${su}${unit}` }),
    el('td', { class: 'num', 'data-testid': `${testid}-U`, text: `${sU}${unit}` }));
}

/** A step's table: each parameter with u (k = 1) and U (k, ν). */
function certTable(round, caption, rows, unc) {
  const k = unc ? unc.coverageFactor : null;
  const head = k != null
    ? `U (k = ${k.toFixed(2)}, ν = ${unc.dof}, ≈${Math.round(unc.coverageProbability * 100)} %)`
    : 'U (no uncertainty statement in this document)';
  const t = el('table', { class: 'params cert-params' },
    el('caption', { text: caption }),
    el('tr', {}, el('th', { scope: 'col', text: 'parameter' }), el('th', { scope: 'col', text: 'value' }), el('th', { scope: 'col', text: 'u (k = 1)' }), el('th', { scope: 'col', text: head })));
  for (const [label, value, u, key, unit, testid] of rows) t.append(certRow(round, label, value, u, unc, key, unit, testid));
  return t;
}

/**
 * The printed certificate of a fitted calibration (never of a live estimate): its ID, the
 * sensor's identity, the UTC dates, the reference and its traceability, the validity range,
 * each parameter with u and U (k, ν), whether the session met its targets, the uncertainty
 * statement, and lines for the operator and the authorizing person. `round` is the wasm API's
 * roundToUncertainty (one GUM 7.2.6 rule for the CLI, the page and the certificate).
 */
export function renderCertificate(box, { doc, gate, coverage, site, round }) {
  box.textContent = '';
  const row = (k, v, testid) => { const d = el('dd', { text: v == null || v === '' ? '—' : String(v) }); if (testid) d.setAttribute('data-testid', testid); return [el('dt', { text: k }), d]; };
  const id = doc.identification || {};
  const sensor = id.sensor || {};
  const session = doc.session || {};
  const ref = doc.reference;
  const prov = doc.provenance || {};
  const val = doc.validity || {};
  const o = doc.orthogonality, t = doc.tilt;
  const utc = (s) => (s ? s.replace('T', ' ').replace(/Z$/, ' UTC') : null);
  const refText = ref
    ? [ref.kind, ref.instrument, ref.serial && `serial ${ref.serial}`, ref.certificateId && `certificate ${ref.certificateId}`, ref.uNt != null && `u ${sig(ref.uNt, 2)} nT`].filter(Boolean).join(', ')
    : (o && o.referenceFieldNt == null ? 'none: the gains are relative to Z (kz = 1), |B| in Z-axis units' : null);
  const range = (a, b, unit) => (a != null && b != null ? `${sig(a, 5)} – ${sig(b, 5)} ${unit}` : null);
  const inputs = (prov.inputs || []).map((f) => `${f.name} (${f.bytes} bytes, SHA-256 ${f.sha256.slice(0, 16)}…)`).join('; ');
  const steps = [];
  if (o) steps.push(`step 1: ${o.samples} samples, ${o.model} model`);
  if (t) steps.push(`step 2: ${t.samples} samples of a turn`);
  // Only a fitted result is certified; where it missed its targets, it says so in words.
  const met = gate && gate.ready;
  const targets = !gate ? null
    : met ? `Targets met: ${gate.text.replace(/^Ready: /, '')}`
      : `Targets not met: ${gate.text.replace(/^Not ready yet — needs |^What this fit shows: /, '').replace(/\.$/, '')}. The values below are the fit's, with their uncertainties; the session did not reach the coverage and σ it aimed for.`;
  box.append(
    el('h2', { text: 'Calibration certificate' }),
    el('dl', { class: 'cert' },
      ...row('Certificate ID', id.certificateId, 'cert-id'),
      ...row('Sensor', [sensor.make, sensor.model].filter(Boolean).join(' ') || null, 'cert-sensor-type'),
      ...row('Serial', sensor.serial || '(unnamed)', 'cert-sensor'),
      ...row('Customer', id.customer, 'cert-customer-out'),
      ...row('Laboratory', id.laboratory, 'cert-laboratory-out'),
      ...row('Site', session.location || site, 'cert-site'),
      ...row('Measured', session.measuredStartUtc ? `${utc(session.measuredStartUtc)} – ${utc(session.measuredEndUtc)}` : 'the samples have no clock times', 'cert-measured'),
      ...row('Issued', utc(session.issuedUtc), 'cert-date'),
      ...row('Reference', refText, 'cert-reference'),
      ...row('Valid for', [range(val.fieldMinNt, val.fieldMaxNt, 'nT (|B| of the samples)'), range(val.temperatureMinC, val.temperatureMaxC, '°C')].filter(Boolean).join('; ') || null, 'cert-validity'),
      ...row('Samples', steps.join('; ')),
      ...row('Coverage (step 1)', coverage != null ? `${coverage} % of 120 equal-area direction cells` : null),
      ...row('Software', `${prov.software || 'fluxcal'} ${prov.version || ''}${prov.gitCommit ? ` (${prov.gitCommit.slice(0, 12)})` : ''}, format ${doc.format}`),
      ...row('Inputs', inputs || null, 'cert-inputs')));
  if (targets) box.append(el('p', { class: met ? 'good' : 'bad', 'data-testid': 'cert-ready', text: targets }));
  if (o) {
    const e = o.stdErr;
    const rows = [
      ['α', o.alphaDeg, e.alphaDeg, 'alphaDeg', '°', 'cert-alpha'],
      ['β', o.betaDeg, e.betaDeg, 'betaDeg', '°', 'cert-beta'],
      ['γ', o.gammaDeg, e.gammaDeg, 'gammaDeg', '°', 'cert-gamma'],
    ];
    if (o.model !== 'angles') {
      ['kx', 'ky', 'kz'].forEach((n, i) => rows.push([n, o.gains[i], e.gains[i], ['gains', i], '', `cert-${n}`]));
      ['ox', 'oy', 'oz'].forEach((n, i) => rows.push([`${n}, nT`, o.offsetsNt[i], e.offsetsNt[i], ['offsetsNt', i], '', `cert-${n}`]));
    }
    box.append(certTable(round, 'Orthogonality correction (step 1)', rows, o.uncertainty));
    // |B| is absolute only against a reference (a field, or an absolute series)
    const absolute = o.referenceFieldNt != null || (ref && ref.kind !== 'series');
    const field = o.fieldUNt > 0
      ? (() => { const [v, u] = round(o.fieldNt, o.fieldUNt); return `|B| ${v} nT, u ${u} nT (the reference's)`; })()
      : absolute ? `|B| ${sig(o.fieldNt, 6)} nT, the reference's (no uncertainty was given for it)`
        : `|B| ${sig(o.fieldNt, 6)} in Z-axis units (kz = 1): no reference field, so not an absolute field`;
    box.append(el('p', { class: 'small', 'data-testid': 'cert-field', text: field }));
  }
  if (t) {
    const e = t.stdErr;
    box.append(certTable(round, 'Tilt correction (step 2), against the turn axis', [
      ['θ', t.thetaDeg, e.thetaDeg, 'thetaDeg', '°', 'cert-theta'],
      ['φ', t.phiDeg, e.phiDeg, 'phiDeg', '°', 'cert-phi'],
    ], t.uncertainty));
    const level = doc.frame && doc.frame.levelUDeg;
    box.append(el('p', { class: 'small', text: `θ and φ are measured against the turn axis${level != null ? `; the base's levelness (u ${level}°) is in their u` : '; the base\'s levelness is not in their u (none was given)'}.` }));
  }
  const sign = (who, name, testid) => el('p', { class: 'cert-sign' }, `${who}: `, el('span', { 'data-testid': testid, text: name || '' }), el('span', { class: 'cert-line', text: ' ' }), ' signature and date');
  const p = (o && o.uncertainty) || (t && t.uncertainty);
  const statement = p && Math.round(p.coverageProbability * 100) !== 95
    ? UNCERTAINTY_STATEMENT.replace('about 95 %', `about ${Math.round(p.coverageProbability * 100)} %`)
    : UNCERTAINTY_STATEMENT;
  box.append(
    el('p', { 'data-testid': 'cert-statement', text: statement }),
    sign('Operator', id.operator, 'cert-operator-out'),
    sign('Authorized by', id.authorizedBy, 'cert-authorized-out'));
}
