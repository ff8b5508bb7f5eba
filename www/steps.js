// Each step's samples: a file (or pasted text) read in the worker with its progress and the live
// estimate of what was read so far, the preview with its column and unit choice, and the step's
// coverage view with its readiness gate and hint. The samples stay in the worker (engine.js);
// here are their count, first lines and coverage bins.
import { MAX_FILE_BYTES, tooBigMessage } from './engine.js';
import * as charts from './charts.js';
import * as guided from './guided.js';
import { $, el, message, sig, showError, clearError, nextTask, setText } from './dom.js';
import { page, hooks, countsScale } from './state.js';

function setProgress(step, frac, text) {
  const box = $(`${step.key}-progress`);
  if (frac === null) { box.hidden = true; return; }
  box.hidden = false;
  box.querySelector('progress').value = frac;
  box.querySelector('span').textContent = text;
}

/** The live estimate of a file as it streams in (from the worker's TableReader, each slice). */
function showFileLive(box, e, frac) {
  const se = e.stdErr;
  const pm = (v, s) => `${v.toFixed(4)}${se ? ` ± ${sig(s, 2)}` : ''}°`;
  box.textContent = `Live estimate from the ${e.samples} samples read${frac < 1 ? ' so far' : ''} (the moments, ±1σ): `
    + `α ${pm(e.alphaDeg, se && se.alphaDeg)}, β ${pm(e.betaDeg, se && se.betaDeg)}, γ ${pm(e.gammaDeg, se && se.gammaDeg)}`
    + (Number.isFinite(e.residualStdNt) ? `; |B| residual ${e.residualStdNt.toFixed(2)} nT` : '') + '.';
  box.dataset.updates = String(Number(box.dataset.updates) + 1);
  box.dataset.samples = String(e.samples);
  box.hidden = false;
}

/** Read a file (or pasted text as a File) into a step, in the worker, with progress. */
export function loadFile(step, file, options = {}) {
  const p = loadFileNow(step, file, options);
  step.loading = p;
  p.finally(() => { if (step.loading === p) step.loading = null; });
  return p;
}

async function loadFileNow(step, file, options) {
  clearError();
  // Raw counts: the sensor's scale (nT per count of x, y, z) replaces the units.
  let scale;
  try { scale = countsScale(); } catch (e) { showError(`${step.label}, ${file.name}: ${e.message}`); return false; }
  if (scale) options = { ...options, scaleNtPerCount: scale };
  const token = (step.token = (step.token || 0) + 1);
  const name = file.name;
  const fail = (msg) => {
    setProgress(step, null);
    const label = $(`${step.key}-source`);
    label.textContent = `${name}: not read — ${msg}`;
    label.className = 'source failed';
    showError(`${step.label}, ${name}: ${msg}`);
    return false;
  };
  if (file.size > MAX_FILE_BYTES) { setSource(step, null); return fail(tooBigMessage(file.size)); }
  setProgress(step, 0, `reading ${name}… 0 %`);
  let got;
  const liveBox = step.key === 'ortho' ? $('ortho-live') : null;
  if (liveBox) { liveBox.hidden = true; liveBox.dataset.updates = '0'; }
  try {
    got = await page.engine.load(file, options, (f, e) => {
      if (step.token !== token) return;
      setProgress(step, f, `reading ${name}… ${Math.floor(f * 100)} %`);
      if (liveBox && e) showFileLive(liveBox, e, f);
    }, { live: liveBox ? ($('ortho-model').value === 'angles' ? 'angles' : 'full') : null });
  } catch (e) {
    if (step.token !== token) return false;
    if (options && Object.keys(options).length && step.source && step.source.file === file) {
      // another column or unit choice failed: keep the file so that others can be tried
      const src = step.source;
      page.engine.release(src.source);
      step.source = { ...src, source: null, count: 0, failed: true };
      step.fit = null;
      renderPreview(step);
      drawCoverage(step);
      hooks.updateButtons();
      return fail(message(e));
    }
    setSource(step, null);
    return fail(message(e));
  }
  if (step.token !== token) { page.engine.release(got.source); return false; }
  if (step.key === 'ortho') hooks.dateFromSamples(got.first && got.first.timeS);
  setProgress(step, 1, `${name}: ${got.count} samples read, drawing…`);
  await nextTask();
  setProgress(step, null);
  setSource(step, {
    kind: 'file', name, file, options, parsed: got, source: got.source, count: got.count, input: got.input,
    rejectedLines: got.rejectedLines, rejectedCount: got.rejectedCount,
    hasTime: !!got.hasTime, hasTemperature: !!got.hasTemperature, unitsSource: got.unitsSource,
    liveEstimateShown: !!(liveBox && !liveBox.hidden),
    ...coverage(got),
  });
  return true;
}

/** The coverage views' bins of a loaded source (made in wasm by its store's coverageBins). */
export const coverage = (got) => ({ grid: charts.DirectionGrid.of(got.grid, got.count), azimuthDegrees: got.azimuthDegrees });

export const textFile = (name, text) => new File([text], name, { type: 'text/plain' });

export function setSource(step, src) {
  if (step.source && step.source.source != null && (!src || src.source !== step.source.source)) page.engine.release(step.source.source);
  // the live estimate of a file as it was read belongs to that file only
  if (step.key === 'ortho' && !(src && src.liveEstimateShown)) $('ortho-live').hidden = true;
  step.source = src;
  step.fit = null;
  const label = $(`${step.key}-source`);
  if (!src) {
    label.textContent = 'no samples yet: connect a sensor or choose a file above';
    label.className = 'source';
    $(`${step.key}-preview`).hidden = true;
  } else {
    label.textContent = `${src.name}: ${src.count} samples${src.rejectedCount ? `, ${src.rejectedCount} lines rejected` : ''}`;
    label.className = 'source ready';
    renderPreview(step);
  }
  drawCoverage(step);
  hooks.updateButtons();
}

function renderPreview(step) {
  const box = $(`${step.key}-preview`);
  box.textContent = '';
  const src = step.source;
  if (!src || !src.parsed) {
    if (src && src.kind === 'serial') {
      box.append(el('p', { class: 'muted', text: `From the serial capture (format ${src.detected || 'auto'}), nT · time: ${src.hasTime ? src.timeColumn : 'none'} · temperature: ${src.temperatureColumn || 'none'}.` }));
      box.hidden = false;
    } else box.hidden = true;
    return;
  }
  const p = src.parsed;
  box.hidden = false;
  // how the file was read, in one line; its columns, units and first lines behind it (open when it failed)
  // (kept open across a re-read when the user had opened it, say to change a column)
  const read = el('details', { class: 'file-read', open: !!src.failed || !!box.dataset.readOpen });
  read.addEventListener('toggle', () => { if (read.open) box.dataset.readOpen = '1'; else delete box.dataset.readOpen; });
  box.append(read);
  read.append(el('summary', {
    'data-testid': `${step.key}-detected`,
    text: `Columns x, y, z: ${p.columns.join(', ')} · units ${p.units} · ${String(p.delimiter).toLowerCase()} separated · ${p.hasHeader ? 'with' : 'no'} header`
      + ` · time: ${p.hasTime ? p.timeColumn : 'none'} · temperature: ${p.hasTemperature ? p.temperatureColumn : 'none'}`,
  }));

  // column and unit selectors -> re-parse with parseTable
  const listId = `${step.key}-colnames`;
  const dl = el('datalist', { id: listId });
  for (const c of p.columns) dl.append(el('option', { value: c }));
  for (let i = 1; i <= 8; i++) dl.append(el('option', { value: String(i) }));
  const inputs = ['x', 'y', 'z'].map((axisName, i) => el('input', {
    type: 'text', value: p.columns[i], list: listId, 'aria-label': `${axisName} column`, 'data-testid': `${step.key}-col-${axisName}`,
  }));
  const units = el('select', { 'data-testid': `${step.key}-units`, 'aria-label': 'units' });
  for (const [v, t] of [['auto', 'from header'], ['nT', 'nT'], ['uT', 'µT'], ['mG', 'mG'], ['G', 'G']]) {
    units.append(el('option', { value: v, text: t }));
  }
  units.value = src.options.units || 'auto';
  const reparse = async () => {
    clearError();
    const opts = {};
    const cols = inputs.map((inp) => inp.value.trim());
    if (cols.some((c, i) => c !== p.columns[i]) || src.options.columns) {
      opts.columns = cols.map((c) => (/^\d+$/.test(c) ? Number(c) : c));
    }
    if (units.value !== 'auto') opts.units = units.value;
    await loadFile(step, src.file, opts);
  };
  units.addEventListener('change', reparse);
  const apply = el('button', { type: 'button', text: 'Re-read with these columns', 'data-testid': `${step.key}-reparse` });
  apply.addEventListener('click', reparse);
  read.append(dl, el('div', { class: 'fields' },
    el('label', {}, 'x column', inputs[0]), el('label', {}, 'y column', inputs[1]), el('label', {}, 'z column', inputs[2]),
    el('label', {}, 'units', units), apply));

  if (src.failed) return;
  // the first lines of the file as text, then the first samples as read (nT)
  const head = p.head.split('\n').slice(0, 6).join('\n');
  read.append(el('pre', { text: head, 'aria-label': 'first lines of the file', tabIndex: 0 }));
  const table = el('table', { 'data-testid': `${step.key}-preview-table` });
  const f = p.first;
  const tT = f.timeS ? 'time, s' : null, tC = f.temperatureC ? 'temperature, °C' : null;
  table.append(el('tr', {}, el('th', { text: 'line' }), tT && el('th', { text: tT }), el('th', { text: 'x, nT' }), el('th', { text: 'y, nT' }), el('th', { text: 'z, nT' }), tC && el('th', { text: tC })));
  for (let i = 0; i < f.x.length; i++) {
    table.append(el('tr', {}, el('td', { text: String(f.lines[i]) }), tT && el('td', { text: String(f.timeS[i]) }),
      el('td', { text: String(f.x[i]) }), el('td', { text: String(f.y[i]) }), el('td', { text: String(f.z[i]) }), tC && el('td', { text: String(f.temperatureC[i]) })));
  }
  read.append(el('div', { class: 'table-scroll', tabIndex: 0, role: 'region', 'aria-label': 'the first samples as read' }, table));
  if (p.rejectedCount) {
    const det = el('details', { open: p.rejectedCount <= 5 });
    det.append(el('summary', { text: `${p.rejectedCount} lines rejected` }));
    const ul = el('ul', { class: 'rejected', 'data-testid': `${step.key}-rejected` });
    for (const r of p.rejectedLines.slice(0, 200)) ul.append(el('li', { text: `line ${r.line}: ${r.reason}` }));
    if (p.rejectedCount > 200) ul.append(el('li', { text: `… and ${p.rejectedCount - 200} more` }));
    det.append(ul);
    box.append(det);
  }
}

export function drawCoverage(step) {
  const src = step.source && step.source.count ? step.source : null;
  if (step.key === 'ortho') {
    const c = charts.sphereCoverage($('ortho-coverage'), src ? src.grid : new charts.DirectionGrid());
    step.coverage = src ? c : null;
    showCoverage('ortho', c, !src);
    const gate = guided.readiness(src ? c : null, step.fit);
    guided.renderGate($('ortho-ready'), gate);
    // a hint is for the next attitudes: once these samples are fitted, the gate says what the fit shows
    if (src && step.fit && !gate.ready) setText($('ortho-coverage-hint'), '');
    else if (src) showGateHint('ortho', gate, c, guided.READY_HINT);
    // nothing to map before there are samples: the step stays short
    $('ortho-coverage-row').hidden = !src;
    $('ortho-coverage-text').textContent = src
      ? `${c.filled} of ${c.cells} equal-area cells hold a sample (a cell is the field's direction in the sensor's frame)${c.target ? '; the ring marks the emptiest region' : ''}.`
      : 'Directions covered appear here: the two halves of the sphere, 120 cells of equal area; a filled cell holds a sample.';
  } else {
    const az = step.fit && step.fit.chart ? step.fit.chart.azimuthDegrees : null;
    const c = charts.azimuthCoverage($('tilt-coverage'), src ? src.azimuthDegrees : new Uint8Array(360), az);
    $('tilt-coverage-row').hidden = !src;
    step.sectorsCovered = src && az ? c.filled : null;
    $('tilt-coverage-text').textContent = !src
      ? 'The horizontal direction of each sample appears here; after a fit, the 30° sectors of azimuth covered are filled.'
      : az ? `${c.filled} of ${c.sectors} sectors of 30° of azimuth covered (after the orthogonality correction).`
        : `${src.count} horizontal directions (raw). Fit to see the azimuth sectors covered.`;
  }
}

/**
 * The hint once the gate is judged: `readyHint` when it is open; with the coverage met and a σ
 * above its target, the attitudes that σ needs; else the coverage hint stays.
 */
export function showGateHint(which, gate, c, readyHint) {
  const hint = gate.ready ? readyHint
    : c.fraction >= guided.TARGETS.coverage ? guided.sigmaHint(gate.checks, { fieldDown: page.field.down }) : null;
  setText($(`${which}-coverage-hint`), hint || guided.coverageHint(c, { fieldDown: page.field.down }));
}

/**
 * The percentage and (unless a gate's hint follows: `withHint` false) the hint under a coverage
 * map (`which`: 'ortho' or 'serial'); each written only when it changes.
 */
export function showCoverage(which, c, withHint = true) {
  setText($(`${which}-coverage-percent`), String(c.filled ? c.percent : 0));
  if (withHint) setText($(`${which}-coverage-hint`), guided.coverageHint(c, { fieldDown: page.field.down }));
}
