// Charts (uPlot, vendored), the history chart and the two coverage views (canvas). Every value plotted comes from
// the wasm API or from the raw samples; the only arithmetic here is chart geometry (axis
// ordering, histogram bins, pixel positions) and decimation for display: a long series is cut to
// its minimum and maximum per pixel column, so uPlot never gets more than 2 points per column
// (capture-core.js decimate, which the worker also uses for the live serial chart).
// Each chart's numbers are also text: its figure's caption holds them (`numbersOf`), written
// when the chart is drawn, from the result it is drawn from or the arrays it plots (their
// ranges survive the min–max decimation exactly); and its legend shows the last point (each
// series' last value) whenever no pointer is over it, the point nearest the pointer while one is.
import uPlot from './vendor/uplot/uPlot.esm.min.js';
import { decimate, gapsAsNull, seq } from './capture-core.js';
import { roundToUncertainty } from '../pkg/fluxcal.js';
import { fixed, sig } from './dom.js';
import { PARAMS } from './guided.js';

const C = {
  x: '#c0392b', y: '#1e8449', z: '#1f5fbf',
  before: '#d35400', after: '#1f5fbf', other: '#7d3c98', grid: '#e3e6ec', outlier: '#c2185b',
};

const charts = new Map(); // element -> uPlot
const observer = typeof ResizeObserver !== 'undefined' ? new ResizeObserver((entries) => {
  for (const e of entries) {
    const u = charts.get(e.target);
    const w = Math.floor(e.contentRect.width);
    if (u && w > 0 && Math.abs(u.width - w) > 1) u.setSize({ width: w, height: u.height });
  }
}) : null;

function axis(label, extra = {}) {
  return { label, stroke: '#394150', grid: { stroke: C.grid, width: 1 }, ticks: { stroke: C.grid, width: 1 }, labelSize: 22, size: 56, ...extra };
}

/** Create or replace the chart in el. `samples`: how many samples the (decimated) data stand for. */
function render(el, opts, data, samples = data[0].length) {
  const old = charts.get(el);
  if (old) old.destroy();
  el.textContent = '';
  const width = Math.max(260, Math.floor(el.clientWidth || 480));
  const u = new uPlot({
    width, height: opts.height || 230, legend: { live: true },
    // (the hover skips a series' gaps: it shows each series' value nearest the pointer)
    cursor: { drag: { x: true, y: false }, hover: { skip: [null, undefined] } },
    ...opts,
    hooks: { setLegend: [legendAtLast] },
  }, data, el);
  charts.set(el, u);
  if (observer) observer.observe(el);
  el.dataset.points = String(data[0].length);
  el.dataset.samples = String(samples);
  legendAtLast(u);
  return u;
}

/** Each series' last point (its last finite value; the x's: the last of those), or null for a series with none. */
function lastPoints(u) {
  const idxs = u.data.map((ys, s) => {
    if (s === 0) return null;
    for (let i = ys.length - 1; i >= 0; i--) if (Number.isFinite(ys[i])) return i;
    return null;
  });
  const found = idxs.filter((i) => i !== null);
  idxs[0] = found.length ? Math.max(...found) : u.data[0].length ? u.data[0].length - 1 : null;
  return idxs;
}

/**
 * The legend without a pointer over the chart (after a draw, new data, a resize, the pointer
 * gone): each series' last point. uPlot's setLegend hook; the call does not fire it again.
 */
function legendAtLast(u) {
  if (u.cursor.idx == null) u.setLegend({ idxs: lastPoints(u) }, false);
}

/**
 * The element of el's figure caption that states the chart's numbers (data-testid
 * "<chart's testid>-numbers"), made if the caption has none; a chart outside a figure is put
 * in one first, captioned `title`.
 */
function numbersOf(el, title = '') {
  const id = `${el.dataset.testid || el.id}-numbers`;
  let fig = el.closest('figure');
  if (!fig) {
    fig = document.createElement('figure');
    fig.className = 'chart-figure';
    el.before(fig);
    fig.append(el);
  }
  let cap = fig.querySelector(':scope > figcaption');
  if (!cap) {
    cap = document.createElement('figcaption');
    cap.textContent = title;
    fig.prepend(cap);
  }
  let out = cap.querySelector(`[data-testid="${id}"]`);
  if (!out) {
    out = document.createElement('span');
    out.className = 'chart-numbers';
    out.setAttribute('data-testid', id);
    cap.append(out);
  }
  return out;
}
const setNumbers = (el, text, title) => { numbersOf(el, title).textContent = text; };

/** The smallest and largest finite value of a plotted series (the samples': decimation keeps each column's extremes). */
function rangeOf(ys) {
  let lo = Infinity, hi = -Infinity;
  for (const v of ys) if (Number.isFinite(v)) { if (v < lo) lo = v; if (v > hi) hi = v; }
  return lo <= hi ? [lo, hi] : null;
}
const rangeWords = (ys, d = 1) => { const r = rangeOf(ys); return r ? `${fixed(r[0], d)} to ${fixed(r[1], d)}` : '—'; };
/** A fit's spreads (the results table's "before/after std" and "p–p" cells, to 0.1 nT). */
const spreadWords = (what, f) => `${what} std ${fixed(f.before.stdNt, 1)} nT before, ${fixed(f.after.stdNt, 1)} nT after; `
  + `peak to peak ${fixed(f.before.ptpNt, 1)} → ${fixed(f.after.ptpNt, 1)} nT`;
/** A value ± its 1σ rounded to the σ (the wasm API's roundToUncertainty), or to `digits` decimals without one. */
function plusMinus(v, sd, digits) {
  if (!Number.isFinite(v)) return '—';
  if (!(sd > 0)) return fixed(v, digits);
  const [a, b] = roundToUncertainty(v, sd);
  return `${a} ± ${b}`;
}
const counted = (n, one, many = `${one}s`) => `${n} ${n === 1 ? one : many}`;

/** Pixel columns of a chart in el (its width; the plot area is narrower). */
const columnsOf = (el) => Math.max(100, Math.floor(el.clientWidth || 480));

const sampleScale = { x: { time: false } };
// whole-number ticks for sample and iteration axes
const countIncrs = [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 1e4, 2e4, 5e4, 1e5, 2e5, 5e5, 1e6];
const countAxis = (label) => axis(label, { incrs: countIncrs });
// points: uPlot's default shows them only where they fit (a 200 000-sample series draws as a line)
const line = (label, stroke, extra = {}) => ({ label, stroke, width: 1.5, points: { size: 5 }, ...extra });

// ------------------------------------------------------------------ live serial chart

export class LiveChart {
  /** The last `keep` samples, decimated to the chart's width. */
  constructor(el, keep = 5000) {
    this.el = el; this.keep = keep; this.u = null;
  }
  /** The pixel columns the chart's data are decimated to (its width). */
  get columns() { return columnsOf(this.el); }
  /** Show the capture's samples x, y, z from its sample `first` (0-based) on: its last ones. */
  update(x, y, z, first = 0) {
    const from = Math.max(0, x.length - this.keep);
    const shown = x.length - from;
    const cut = (a) => (from ? a.subarray(from) : a);
    const n = x.length, last = n ? { n: first + n, x: x[n - 1], y: y[n - 1], z: z[n - 1] } : null;
    this.show(decimate([cut(x), cut(y), cut(z)], this.columns, first + from + 1), shown, last);
  }
  /**
   * Show data decimated elsewhere (the worker): [sample numbers, Bx, By, Bz], standing for
   * `shown` samples; `last`: the capture's last sample { n (its number from 1), x, y, z, nT }
   * (a decimated series ends on its last column's extreme, not on that sample).
   */
  show(data, shown, last = null) {
    if (!this.u || !this.el.isConnected || charts.get(this.el) !== this.u) {
      this.u = render(this.el, {
        height: 210,
        scales: sampleScale,
        axes: [countAxis('sample'), axis('nT', { size: 64 })],
        series: [{ label: 'sample' }, line('Bx', C.x, { points: { show: false } }), line('By', C.y, { points: { show: false } }), line('Bz', C.z, { points: { show: false } })],
      }, data, shown);
    } else {
      this.u.setData(data);
      this.el.dataset.points = String(data[0].length);
      this.el.dataset.samples = String(shown);
    }
    const lastWords = last ? `; the last, sample ${last.n}: Bx ${fixed(last.x, 1)}, By ${fixed(last.y, 1)}, Bz ${fixed(last.z, 1)} nT` : '';
    setNumbers(this.el, `${counted(last ? last.n : shown, 'sample')} (the chart shows the last ${shown})${lastWords}`, 'Incoming Bx, By, Bz');
  }
}

// ------------------------------------------------------------------ result charts

/**
 * The x axis of a per-sample chart: the sample number, or the samples' time when `time` is given
 * ({ x: seconds, clock }): clock time (UTC) when `clock` (the times are since 1970, e.g. ISO
 * 8601), else seconds from the first sample.
 */
function xAxisOf(time) {
  if (!time) return { scales: sampleScale, axis: countAxis('sample'), label: 'sample', x: null, kind: 'sample' };
  if (time.clock) {
    return {
      scales: { x: { time: true } }, axis: axis('time (UTC)', { size: 60, values: utcTicks }), label: 'time (UTC)', x: time.x, kind: 'clock',
      tzDate: (ts) => uPlot.tzDate(new Date(ts * 1e3), 'Etc/UTC'),
    };
  }
  return { scales: sampleScale, axis: axis('seconds from the first sample'), label: 's', x: time.x, kind: 'seconds' };
}

/**
 * UTC tick labels, 24 h: hh:mm (hh:mm:ss when the ticks are less than a minute apart), with the
 * date under the first tick and wherever the day changes.
 */
function utcTicks(u, splits) {
  const step = splits.length > 1 ? splits[1] - splits[0] : 60;
  let day = '';
  return splits.map((t) => {
    const iso = new Date(t * 1000).toISOString();
    const d = iso.slice(0, 10);
    const hm = step < 60 ? iso.slice(11, 19) : iso.slice(11, 16);
    const label = step >= 86400 ? d : d !== day ? `${hm}\n${d}` : hm;
    day = d;
    return label;
  });
}

/** A series drawn as points only (no line between them). */
const dots = (label, stroke, size = 7) => ({ label, stroke, fill: stroke, width: 1, paths: () => null, points: { show: true, size, stroke, fill: stroke } });

/** The x of a step's chart data (the wasm API's `chart`): its timeline's, else the sample numbers. */
const xOf = (chart, ax) => ax.x || chart.x;

/**
 * Fig. 2: |B| before and after the orthogonality correction, per sample or against time
 * (`time`: the timeline of chart.x). `chart`: the orthogonality result's chart data (decimated in
 * wasm to the page's width); the samples the robust fit left out are marked on the after series.
 * `fit`: the orthogonality result, whose spreads and outliers the caption states.
 */
export function magnitudeChart(el, chart, time = null, fit = null) {
  const ax = xAxisOf(time);
  const ys = [chart.magnitudeBeforeNt, chart.magnitudeAfterNt];
  const series = [{ label: ax.label }, line('before', C.before), line('after', C.after)];
  if (chart.outlierMagnitudeNt.some(Number.isFinite)) {
    ys.push(chart.outlierMagnitudeNt);
    series.push(dots('outlier (left out)', C.outlier));
  }
  render(el, {
    scales: ax.scales, ...(ax.tzDate ? { tzDate: ax.tzDate } : {}),
    axes: [ax.axis, axis('|B|, nT', { size: 64 })],
    series,
  }, decimate(ys, columnsOf(el), 1, xOf(chart, ax)), chart.samples);
  el.dataset.x = ax.kind;
  const left = fit && fit.outliers.length ? `; ${counted(fit.outliers.length, 'outlier')} left out` : '';
  setNumbers(el, fit ? `${spreadWords('|B|', fit)}${left}` : `|B| before ${rangeWords(chart.magnitudeBeforeNt)} nT, after ${rangeWords(chart.magnitudeAfterNt)} nT`);
}

/**
 * The drift view against time (`time`: the timeline of chart.x), the outliers not drawn. Without a
 * reference: the |B| residual of each sample (after the correction, minus its level). With one
 * (`ref`: its times on the same axis as `time`, and its values): |B| after the correction and the
 * reference's F, on one axis (uPlot.join puts the two time grids together). `trend`: the core's
 * residualTrend, whose rate the caption states.
 */
export function driftChart(el, chart, time, ref = null, trend = null) {
  const ax = xAxisOf(time);
  const cols = columnsOf(el);
  const mine = decimate([ref ? chart.magnitudeAfterKeptNt : chart.residualKeptNt], cols, 1, xOf(chart, ax));
  let data = mine, lines = [line(ref ? '|B| after' : 'residual', C.after, { spanGaps: true })];
  if (ref) {
    const theirs = decimate([ref.values], cols, 1, ref.x);
    data = uPlot.join([mine, theirs]);
    lines = [...lines, line('reference F', C.before, { spanGaps: true, dash: [5, 3] })];
  }
  render(el, {
    scales: ax.scales, ...(ax.tzDate ? { tzDate: ax.tzDate } : {}),
    axes: [ax.axis, axis(ref ? '|B|, F, nT' : '|B| residual, nT', { size: 64 })],
    series: [{ label: ax.label }, ...lines],
  }, data, chart.samples);
  el.dataset.x = ax.kind;
  el.dataset.reference = ref ? 'true' : 'false';
  // (signed as the drift-trend sentence beside it: + or −)
  const rateText = trend ? plusMinus(trend.rateNtPerS * 60, trend.rateStdErrNtPerS * 60, 3).replace(/^(?!-)/, '+').replace(/^-/, '−') : '';
  const rate = trend ? `slope ${rateText} nT/min (±1σ); ` : '';
  setNumbers(el, ref
    ? `${rate}|B| after ${rangeWords(chart.magnitudeAfterKeptNt)} nT, reference F ${rangeWords(ref.values)} nT`
    : `${rate}residual ${rangeWords(chart.residualKeptNt)} nT`);
}

function alignTraces(traces, pick) {
  let n = 0;
  for (const t of traces) n = Math.max(n, t.trace.length);
  const x = seq(n, 0);
  const cols = traces.map((t) => {
    const a = new Array(n).fill(null);
    for (const s of t.trace) if (s.iteration < n) a[s.iteration] = pick(s);
    return a;
  });
  return { x, cols, n };
}

/** Fig. 3: the objective per iteration (log scale), one series per method. */
export function traceChart(el, traces) {
  const { x, cols } = alignTraces(traces, (s) => (s.objectiveNt2 > 0 ? s.objectiveNt2 : null));
  render(el, {
    scales: { x: { time: false }, y: { distr: 3 } },
    axes: [countAxis('iteration'), axis('objective, nT²', { size: 70 })],
    series: [{ label: 'iteration' }, ...traces.map((t, i) => line(t.label, i === 0 ? C.after : C.other, { spanGaps: false, dash: i ? [6, 4] : undefined }))],
  }, [x, ...cols]);
  setNumbers(el, traces.map((t) => {
    const s = t.trace;
    if (!s.length) return `${t.label}: no iterations`;
    return `${t.label}: ${counted(s[s.length - 1].iteration, 'iteration')}, objective ${sig(s[0].objectiveNt2, 4)} → ${sig(s[s.length - 1].objectiveNt2, 4)} nT²`;
  }).join('; '));
}

/** A y axis's width for its tick labels (uPlot asks again when they change): "-0.000002" needs more than "50". */
function ticksWidth(u, values) {
  const chars = values ? Math.max(0, ...values.map((v) => String(v ?? '').length)) : 0;
  return Math.max(64, 22 + 7 * chars);
}

/** Tick labels with as many decimals as the tick spacing needs (tiny angles are not all "0"). */
function tickLabels(u, splits) {
  const step = splits.length > 1 ? Math.abs(splits[1] - splits[0]) : Math.abs(splits[0] || 1);
  const d = step > 0 ? Math.max(0, Math.ceil(-Math.log10(step))) : 0;
  return splits.map((v) => (d > 6 ? v.toExponential(1) : v.toFixed(d)));
}

/** The parameters per iteration, for each method's trace. */
export function paramsChart(el, traces, names) {
  const series = [{ label: 'iteration' }];
  const data = [];
  let xs = null;
  const colors = ['#c0392b', '#1e8449', '#1f5fbf', '#b7950b', '#7d3c98', '#117a65', '#6e2c00', '#2e4053', '#a93226'];
  traces.forEach((t, ti) => {
    const k = t.trace.length ? t.trace[0].params.length : 0;
    for (let p = 0; p < k && p < names.length; p++) {
      const { x, cols } = alignTraces(traces, (s) => s.params[p]);
      xs = x;
      data.push(cols[ti]);
      // (the legend to 4 significant digits: uPlot's own shows a tiny angle as "-0")
      series.push(line(`${names[p]} (${t.label})`, colors[p % colors.length], { dash: ti ? [6, 4] : undefined, points: { size: 4 }, value: (u, v, s, i) => (i == null ? '--' : sig(v, 4)) }));
    }
  });
  if (!xs) xs = seq(0);
  render(el, {
    scales: sampleScale,
    axes: [countAxis('iteration'), axis('degrees (or gain, nT)', { size: ticksWidth, values: tickLabels })],
    series,
  }, [xs, ...data]);
  // each method's start and last iteration (its result): to 4 decimals, as the history's angles, or
  // to 3 significant digits where those would show nothing (an ideal sensor's angles)
  const degrees = (v) => (Math.abs(v) >= 0.01 || v === 0 ? fixed(v, 4) : sig(v, 3));
  const label = (n) => (PARAMS[`${n}_deg`] ? PARAMS[`${n}_deg`].label : n);
  setNumbers(el, traces.filter((t) => t.trace.length).map((t) => {
    const a = t.trace[0], b = t.trace[t.trace.length - 1];
    const k = Math.min(names.length, b.params.length);
    return `${t.label}, iteration ${b.iteration}: ${names.slice(0, k).map((n, p) => `${label(n)} ${degrees(a.params[p])} → ${degrees(b.params[p])}°`).join(', ')}`;
  }).join('; '));
}

/**
 * Fig. 4: Bz before and after the tilt correction against azimuth (`az`: the tilt result's
 * chart.azimuth, decimated in wasm to the page's width). Up to 2 points per pixel column are
 * drawn in azimuth order; more are cut to each column's minimum and maximum. `fit`: the tilt
 * result, whose spreads the caption states.
 */
export function bzChart(el, az, fit = null) {
  const { x: azimuthDeg, bzBeforeNt: before, bzAfterNt: after } = az;
  const n = azimuthDeg.length, cols = columnsOf(el);
  let data;
  if (n <= 2 * cols) {
    const order = Array.from(azimuthDeg, (_, i) => i).sort((a, b) => azimuthDeg[a] - azimuthDeg[b]);
    const pick = (arr) => Float64Array.from(order, (i) => arr[i]);
    data = [pick(azimuthDeg), gapsAsNull(pick(before)), gapsAsNull(pick(after))];
  } else {
    const w = 360 / cols;
    const xs = new Float64Array(2 * cols);
    for (let b = 0; b < cols; b++) { xs[2 * b] = (b + 0.25) * w; xs[2 * b + 1] = (b + 0.75) * w; }
    const series = [before, after].map((arr) => {
      const mn = new Float64Array(cols).fill(Infinity), mx = new Float64Array(cols).fill(-Infinity);
      const amn = new Float64Array(cols), amx = new Float64Array(cols);
      for (let i = 0; i < n; i++) {
        const a = azimuthDeg[i], v = arr[i];
        const b = Math.min(cols - 1, Math.max(0, Math.floor(a / w)));
        if (v < mn[b]) { mn[b] = v; amn[b] = a; }
        if (v > mx[b]) { mx[b] = v; amx[b] = a; }
      }
      const out = new Array(2 * cols).fill(null);
      for (let b = 0; b < cols; b++) {
        if (mn[b] === Infinity) continue;
        if (amn[b] <= amx[b]) { out[2 * b] = mn[b]; out[2 * b + 1] = mx[b]; } else { out[2 * b] = mx[b]; out[2 * b + 1] = mn[b]; }
      }
      return out;
    });
    data = [xs, ...series];
  }
  render(el, {
    scales: { x: { time: false, range: [0, 360] } },
    axes: [axis('azimuth, degrees', { incrs: [30, 45, 90] }), axis('Bz, nT', { size: 64 })],
    series: [{ label: 'azimuth °' }, line('before', C.before), line('after', C.after)],
  }, data, az.samples);
  setNumbers(el, fit ? spreadWords('Bz', fit) : `Bz before ${rangeWords(before)} nT, after ${rangeWords(after)} nT`);
}

/** The corrected components per sample, or against time (`chart` and `time` as for magnitudeChart). */
export function componentsChart(el, chart, time = null) {
  const ax = xAxisOf(time);
  render(el, {
    scales: ax.scales, ...(ax.tzDate ? { tzDate: ax.tzDate } : {}),
    axes: [ax.axis, axis('nT', { size: 64 })],
    series: [{ label: ax.label }, line('Bx', C.x), line('By', C.y), line('Bz', C.z)],
  }, decimate([chart.correctedX, chart.correctedY, chart.correctedZ], columnsOf(el), 1, xOf(chart, ax)), chart.samples);
  el.dataset.x = ax.kind;
  setNumbers(el, `${counted(chart.samples, 'sample')}; corrected Bx ${rangeWords(chart.correctedX)}, By ${rangeWords(chart.correctedY)}, Bz ${rangeWords(chart.correctedZ)} nT`);
}

/**
 * Histogram of the residuals after step 1 (|B| − F, outliers left out) and step 2 (Bz − mean Bz):
 * each step's chart.histogram (binned in wasm, 20 bins over both steps' range), or null.
 * `fits`: { ortho, tilt }, the steps' results, whose "after" std the caption states (the std of
 * these residuals: |B| − F and Bz − mean have the spread of |B| and Bz after).
 */
export function histogramChart(el, step1, step2, unit = 'nT', fits = {}) {
  const h = step1 || step2;
  const centres = h ? h.centresNt : new Float64Array(0);
  const width = h ? h.widthNt : 1;
  const lo = centres.length ? centres[0] - width / 2 : 0, hi = centres.length ? centres[centres.length - 1] + width / 2 : 1;
  const count = (s) => (s ? Array.from(s.counts) : new Array(centres.length).fill(0));
  const total = (s) => (s ? s.counts.reduce((a, b) => a + b, 0) : 0);
  const bars = uPlot.paths.bars;
  render(el, {
    scales: { x: { time: false, range: [lo - width * 0.1, hi + width * 0.1] }, y: { range: (u, min, max) => [0, Math.max(1, max) * 1.1] } },
    axes: [axis(`residual, ${unit}`), axis('samples', { size: 64, incrs: countIncrs })],
    series: [
      { label: 'residual bin centre' },
      { label: 'step 1: |B| − F', stroke: C.before, fill: 'rgba(211,84,0,0.35)', paths: bars({ size: [0.9, 60] }), points: { show: false } },
      { label: 'step 2: Bz − mean', stroke: C.after, fill: 'rgba(31,95,191,0.45)', paths: bars({ size: [0.5, 40] }), points: { show: false } },
    ],
  }, [centres, count(step1), count(step2)], total(step1) + total(step2));
  // the mean of the bins (bin centres weighted by their counts): the histogram's, not the samples'
  const binMean = (s) => s.counts.reduce((a, k, i) => a + k * centres[i], 0) / total(s);
  const words = (name, s, f) => {
    const n = total(s);
    const std = f ? `, std ${fixed(f.after.stdNt, 1)} ${unit}` : '';
    const mean = fixed(binMean(s), 1).replace(/^-(0\.0)$/, '$1'); // (a mean that rounds to zero has no sign)
    return `${name}: ${n} ${n === 1 ? 'residual' : 'residuals'}${n ? `, mean ≈ ${mean} ${unit} (of the bins)${std}` : ''}`;
  };
  const parts = [];
  if (step1) parts.push(words('step 1', step1, fits.ortho));
  if (step2) parts.push(words('step 2', step2, fits.tilt));
  if (h) parts.push(`bins of ${sig(width, 3)} ${unit}`);
  setNumbers(el, parts.join('; '));
}

// ------------------------------------------------------------------ coverage views (canvas)

function prepCanvas(canvas) {
  const dpr = window.devicePixelRatio || 1;
  const w = canvas.clientWidth || canvas.width;
  const h = canvas.clientHeight || canvas.height;
  canvas.width = Math.round(w * dpr);
  canvas.height = Math.round(h * dpr);
  const ctx = canvas.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, w, h);
  ctx.font = '11px system-ui, sans-serif';
  return { ctx, w, h };
}

/**
 * One sensor's calibrations over time: each angle (degrees) per saved fit. `rows`: { t (seconds
 * since 1970), values: { name: degrees or null } }, oldest first; `names`: the series in order.
 */
export function historyChart(el, rows, names) {
  const colors = ['#c0392b', '#1e8449', '#1f5fbf', '#b7950b', '#7d3c98'];
  const xs = Float64Array.from(rows, (r) => r.t);
  const cols = names.map((n) => rows.map((r) => (Number.isFinite(r.values[n]) ? r.values[n] : null)));
  render(el, {
    height: 200,
    // a day either side of a lone fit (uPlot would otherwise span years around one point)
    scales: { x: { time: true, range: (u, lo, hi) => (hi - lo < 3600 ? [lo - 86400, hi + 86400] : [lo - (hi - lo) * 0.05, hi + (hi - lo) * 0.05]) } },
    axes: [axis('date of the fit', { size: 44 }), axis('degrees', { size: ticksWidth, values: tickLabels })],
    series: [{ label: 'saved' }, ...names.map((n, i) => line(n, colors[i % colors.length], { points: { show: true, size: 6 } }))],
  }, [xs, ...cols], rows.length);
  // the first and the last fit (dates as the history's list shows them, angles to 4 decimals as it does)
  const when = (t) => new Date(t * 1000).toLocaleString();
  const [a, b] = [rows[0], rows[rows.length - 1]];
  const values = (n) => (rows.length > 1 ? `${fixed(a.values[n], 4)} → ${fixed(b.values[n], 4)}°` : `${fixed(a.values[n], 4)}°`);
  setNumbers(el, !rows.length ? 'no fits'
    : `${counted(rows.length, 'fit')}, ${rows.length > 1 ? `${when(a.t)} to ${when(b.t)}` : when(a.t)}: ${names.map((n) => `${n} ${values(n)}`).join(', ')}`);
}

/**
 * The live estimate's convergence: each parameter and its ±1σ band against the number of
 * samples. `rows`: { n, values: { name: value }, sd: { name: σ or null } }, in capture order;
 * `names`: the series, in order; `unit`: the y axis label.
 */
export function convergenceChart(el, rows, names, unit) {
  const colors = ['#c0392b', '#1e8449', '#1f5fbf'];
  const xs = Float64Array.from(rows, (r) => r.n);
  const data = [xs];
  const series = [{ label: 'samples' }];
  const bands = [];
  names.forEach((name, i) => {
    const v = rows.map((r) => (Number.isFinite(r.values[name]) ? r.values[name] : null));
    const sd = rows.map((r) => (Number.isFinite(r.sd[name]) ? r.sd[name] : null));
    const at = data.length;
    data.push(v, v.map((x, k) => (x === null || sd[k] === null ? null : x + sd[k])), v.map((x, k) => (x === null || sd[k] === null ? null : x - sd[k])));
    const c = colors[i % colors.length];
    series.push(line(name, c, { points: { show: false } }),
      { label: `${name} +1σ`, stroke: 'transparent', points: { show: false } },
      { label: `${name} −1σ`, stroke: 'transparent', points: { show: false } });
    bands.push({ series: [at + 1, at + 2], fill: `${c}33` });
  });
  render(el, {
    height: 170,
    scales: sampleScale, bands,
    legend: { show: false },
    axes: [countAxis('samples'), axis(unit, { size: ticksWidth, values: tickLabels })],
    series,
  }, data, rows.length ? rows[rows.length - 1].n : 0);
  // the last estimate of each, ± its σ rounded to the σ
  const label = (n) => (PARAMS[n] ? PARAMS[n].label : n);
  const unitText = (n) => (PARAMS[n] && PARAMS[n].unit ? (PARAMS[n].unit === '°' ? '°' : ` ${PARAMS[n].unit}`) : '');
  const last = rows[rows.length - 1];
  setNumbers(el, !last ? 'no estimate yet'
    : `after ${counted(last.n, 'sample')}: ${names.map((n) => `${label(n)} ${plusMinus(last.values[n], last.sd[n], PARAMS[n] ? PARAMS[n].digits : 4)}${unitText(n)}`).join(', ')}`,
  `Live estimate of ${names.map(label).join(', ')} ± 1σ against the samples`);
}

// ------------------------------------------------------------------ equal-area coverage
//
// The scheme ("equal area by bands"). On the unit sphere the area between two heights z0 < z1
// (z = sin elevation) is 2π(z1 − z0), whatever the elevation (Archimedes), so bands of equal
// height in z have equal area. The sphere is cut into 10 bands whose heights are proportional
// to how many cells they hold, BAND_CELLS = 3, 9, 12, 18, 18 | 18, 18, 12, 9, 3 from +Z to −Z
// (120 cells): band b spans z from 1 − cum[b]/60 down to 1 − cum[b+1]/60, cum = the cells above
// it, i.e. elevations 90°, 71.8°, 53.1°, 36.9°, 17.5°, 0° (and the same below), and each band is
// cut into equal slices of azimuth (360°/n). Every cell is then 4π/120 sr (≈ 344 square degrees,
// ≈ 18.5° × 18.5°); the counts follow cos(elevation), so cells are roughly square (the caps are
// three 120° wedges of an 18° cap).
//
// The worker and DirectionGrid bin the directions finely in the same equal-area coordinates:
// 2° of azimuth × 1/60 of z (180 × 120 bins). Each cell is an exact union of these bins (every
// band edge is a multiple of 1/60 in z, and 180 is a multiple of every band's count), so the
// cells are counted from the bins, and a million samples are drawn as one dot per filled bin.
//
// The drawing: the two hemispheres in Lambert's azimuthal equal-area projection, each centred
// on its pole (radius ∝ √(1 − |z|)), +X to the right and +Y up in both (the −Z half is seen
// through the sensor from +Z), so equal areas on the sphere are equal areas on the screen.

export const AZ_BINS = 180;
export const Z_BINS = 120;
/** Cells per band, from the +Z pole to the −Z pole. */
export const BAND_CELLS = [3, 9, 12, 18, 18, 18, 18, 12, 9, 3];
const BAND_START = BAND_CELLS.reduce((a, n) => (a.push(a[a.length - 1] + n), a), [0]); // cells (= z bins) above each band
export const CELLS = BAND_START[BAND_CELLS.length];
const zOfBin = (e) => 1 - e / 60; // z at the upper edge of z bin e

/** The fine bin of a direction (degrees), or -1: the rule the core's geometry::coverage_bins repeats (a live capture is binned here). */
export function binOf(az, el) {
  if (!(az >= 0) || !(el >= -90)) return -1;
  const a = Math.min(AZ_BINS - 1, Math.floor(az / 2));
  const e = Math.min(Z_BINS - 1, Math.max(0, Math.floor((1 - Math.sin((el * Math.PI) / 180)) * 60)));
  return e * AZ_BINS + a;
}

/**
 * Directions binned in 2° of azimuth × 1/60 of z (equal-area bins, see above). add() takes more
 * directions, so a live capture is binned as it grows.
 */
export class DirectionGrid {
  constructor() { this.counts = new Uint32Array(AZ_BINS * Z_BINS); this.samples = 0; }
  /** A grid binned elsewhere (the worker), with the same bins. */
  static of(counts, samples) { const g = new DirectionGrid(); g.counts = counts; g.samples = samples; return g; }
  add({ azimuthDeg, elevationDeg }) {
    const c = this.counts;
    for (let i = 0; i < azimuthDeg.length; i++) {
      const k = binOf(azimuthDeg[i], elevationDeg[i]);
      if (k >= 0) c[k]++;
    }
    this.samples += azimuthDeg.length;
    return this;
  }
}

const bandOfBin = new Uint8Array(Z_BINS);
for (let b = 0; b < BAND_CELLS.length; b++) for (let e = BAND_START[b]; e < BAND_START[b + 1]; e++) bandOfBin[e] = b;

const unit = (az, z) => {
  const r = Math.sqrt(Math.max(0, 1 - z * z)), p = (az * Math.PI) / 180;
  return [r * Math.cos(p), r * Math.sin(p), z];
};

/** Each cell's band, azimuth span (degrees), z span and centre direction (unit vector). */
export const CELL_GEOMETRY = (() => {
  const out = [];
  BAND_CELLS.forEach((n, b) => {
    const z0 = zOfBin(BAND_START[b]), z1 = zOfBin(BAND_START[b + 1]); // upper, lower
    for (let c = 0; c < n; c++) {
      const a0 = (c * 360) / n, a1 = ((c + 1) * 360) / n;
      out.push({ band: b, a0, a1, zTop: z0, zBottom: z1, centre: unit((a0 + a1) / 2, (z0 + z1) / 2) });
    }
  });
  return out;
})();

/** Samples per cell, from a DirectionGrid. */
export function cellCounts(grid) {
  const out = new Uint32Array(CELLS);
  const g = grid.counts;
  for (let e = 0; e < Z_BINS; e++) {
    const b = bandOfBin[e], n = BAND_CELLS[b], first = BAND_START[b];
    for (let a = 0; a < AZ_BINS; a++) {
      const k = g[e * AZ_BINS + a];
      if (k) out[first + Math.floor((a * n) / AZ_BINS)] += k;
    }
  }
  return out;
}

const dot = (p, q) => p[0] * q[0] + p[1] * q[1] + p[2] * q[2];
const norm = (p) => Math.hypot(p[0], p[1], p[2]);

/**
 * What the coverage map shows, in numbers of cells: { cells, filled, percent (0–100, whole),
 * fraction, target, targetCell, emptyNear, filledMean }. `target` is the centre of the largest
 * empty region: the empty cell nearest the mean of the empty cells' centres, or, when the empty
 * cells are spread evenly (that mean shorter than 0.3), the empty cell farthest from every
 * filled cell; null when no cell or every cell is filled. `emptyNear`: empty cells within 50°
 * of it. `filledMean`: the mean of the filled cells' centres (null when they are spread evenly).
 * Geometry of the cells only; the directions themselves are the wasm API's.
 */
export function coverageSummary(grid) {
  const counts = cellCounts(grid);
  const empty = [], full = [];
  for (let i = 0; i < CELLS; i++) (counts[i] ? full : empty).push(CELL_GEOMETRY[i].centre);
  const filled = full.length;
  const out = { cells: CELLS, filled, fraction: filled / CELLS, percent: Math.round((100 * filled) / CELLS), counts, target: null, targetCell: -1, emptyNear: 0, filledMean: null };
  const mean = (vs) => { const m = [0, 0, 0]; for (const v of vs) { m[0] += v[0]; m[1] += v[1]; m[2] += v[2]; } return m.map((c) => c / Math.max(1, vs.length)); };
  if (filled) { const f = mean(full); if (norm(f) >= 0.3) out.filledMean = f.map((c) => c / norm(f)); }
  if (!filled || !empty.length) return out;
  const m = mean(empty);
  let best = -1, bestScore = -Infinity;
  for (let i = 0; i < CELLS; i++) {
    if (counts[i]) continue;
    const c = CELL_GEOMETRY[i].centre;
    let score;
    if (norm(m) >= 0.3) score = dot(c, m); // nearest the empty cells' mean
    else { score = Infinity; for (const f of full) score = Math.min(score, -dot(c, f)); } // farthest from the filled cells
    if (score > bestScore) { bestScore = score; best = i; }
  }
  out.targetCell = best;
  out.target = CELL_GEOMETRY[best].centre;
  const near = Math.cos((50 * Math.PI) / 180);
  for (const e of empty) if (dot(e, out.target) >= near) out.emptyNear++;
  return out;
}

/**
 * The coverage map: the two hemispheres (Lambert azimuthal equal-area), each cell filled once it
 * holds a sample, a dot per filled fine bin, and a ring on the target cell (the hint's direction).
 * From a DirectionGrid or { azimuthDeg, elevationDeg }. Returns coverageSummary()'s figures.
 */
export function sphereCoverage(canvas, dirs) {
  const grid = dirs instanceof DirectionGrid ? dirs : new DirectionGrid().add(dirs);
  const sum = coverageSummary(grid);
  const { ctx, w, h } = prepCanvas(canvas);
  const R = Math.max(20, Math.min((w - 64) / 4, (h - 34) / 2));
  const discs = [{ cx: w / 4 - 4, cy: 16 + R, upper: true }, { cx: (3 * w) / 4 - 8, cy: 16 + R, upper: false }];
  const rOf = (z) => R * Math.sqrt(Math.max(0, 1 - Math.abs(z)));
  const discOf = (z) => discs[z >= 0 ? 0 : 1];
  const at = (az, z) => { const d = discOf(z), r = rOf(z), p = (az * Math.PI) / 180; return [d.cx + r * Math.cos(p), d.cy - r * Math.sin(p)]; };
  CELL_GEOMETRY.forEach((g, i) => {
    const d = discOf((g.zTop + g.zBottom) / 2);
    const r0 = Math.min(rOf(g.zTop), rOf(g.zBottom)), r1 = Math.max(rOf(g.zTop), rOf(g.zBottom));
    const p0 = (-g.a0 * Math.PI) / 180, p1 = (-g.a1 * Math.PI) / 180;
    ctx.beginPath();
    ctx.arc(d.cx, d.cy, r1, p0, p1, true);
    if (r0 > 0) ctx.arc(d.cx, d.cy, r0, p1, p0, false); else ctx.lineTo(d.cx, d.cy);
    ctx.closePath();
    const k = sum.counts[i];
    ctx.fillStyle = k ? `rgba(31,95,191,${Math.min(0.8, 0.3 + 0.1 * k)})` : '#eef0f4';
    ctx.fill();
    ctx.strokeStyle = '#ffffff';
    ctx.lineWidth = 1;
    ctx.stroke();
  });
  // one dot per filled fine bin, at its centre; small faint ones where they would merge
  const gc = grid.counts;
  let bins = 0;
  for (let i = 0; i < gc.length; i++) if (gc[i]) bins++;
  const dense = bins > 300;
  const rr = dense ? 0.6 : 1.6;
  ctx.fillStyle = dense ? 'rgba(17,17,17,0.45)' : '#111';
  ctx.beginPath();
  for (let e = 0; e < Z_BINS; e++) for (let a = 0; a < AZ_BINS; a++) {
    if (!gc[e * AZ_BINS + a]) continue;
    const [px, py] = at(2 * a + 1, 1 - (e + 0.5) / 60);
    ctx.moveTo(px + rr, py);
    ctx.arc(px, py, rr, 0, 2 * Math.PI);
  }
  ctx.fill();
  if (sum.target) {
    const t = sum.target;
    const [px, py] = at(((Math.atan2(t[1], t[0]) * 180) / Math.PI + 360) % 360, t[2]);
    ctx.strokeStyle = '#d35400';
    ctx.lineWidth = 2.5;
    ctx.beginPath(); ctx.arc(px, py, Math.max(6, R / 7), 0, 2 * Math.PI); ctx.stroke();
  }
  ctx.lineWidth = 1;
  ctx.fillStyle = '#394150';
  for (const d of discs) {
    ctx.strokeStyle = '#aab3c2';
    ctx.beginPath(); ctx.arc(d.cx, d.cy, R, 0, 2 * Math.PI); ctx.stroke();
    ctx.textAlign = 'center'; ctx.textBaseline = 'top';
    ctx.fillText(d.upper ? '+Z half (elevation > 0)' : '−Z half (< 0)', d.cx, d.cy + R + 3);
    ctx.textBaseline = 'middle';
    ctx.textAlign = 'left'; ctx.fillText('+X', d.cx + R + 2, d.cy);
    ctx.textAlign = 'center'; ctx.textBaseline = 'bottom'; ctx.fillText('+Y', d.cx, d.cy - R - 1);
  }
  return { ...sum, samples: grid.samples };
}

/**
 * A polar view of the samples' horizontal directions (a dot per degree of azimuth that holds a
 * sample: `degrees`, a store's coverageBins().azimuthDegrees); with `fitDegrees` (a tilt fit's
 * chart.azimuthDegrees: the degrees of corrected azimuth that hold a sample), the 30° sectors
 * covered are filled. Returns { sectors, filled } (after a fit).
 */
export function azimuthCoverage(canvas, degrees, fitDegrees = null) {
  const { ctx, w, h } = prepCanvas(canvas);
  const cx = h / 2 + 4, cy = h / 2, R = h / 2 - 14;
  let filled = 0;
  const sectors = 12;
  if (fitDegrees) {
    const hit = new Uint32Array(sectors);
    for (let d = 0; d < 360; d++) if (fitDegrees[d]) hit[Math.floor(d / 30)]++;
    for (let s = 0; s < sectors; s++) {
      if (hit[s]) filled++;
      ctx.beginPath();
      ctx.moveTo(cx, cy);
      // azimuth measured from +X towards +Y, drawn with +X up and +Y to the right
      const a0 = (s * 30 - 90) * Math.PI / 180, a1 = ((s + 1) * 30 - 90) * Math.PI / 180;
      ctx.arc(cx, cy, R, a0, a1);
      ctx.closePath();
      ctx.fillStyle = hit[s] ? 'rgba(31,95,191,0.35)' : '#f6e1dc';
      ctx.fill();
    }
  }
  ctx.strokeStyle = '#aab3c2';
  ctx.beginPath(); ctx.arc(cx, cy, R, 0, 2 * Math.PI); ctx.stroke();
  ctx.beginPath(); ctx.moveTo(cx - R, cy); ctx.lineTo(cx + R, cy); ctx.moveTo(cx, cy - R); ctx.lineTo(cx, cy + R); ctx.stroke();
  ctx.fillStyle = '#5b6478'; ctx.textAlign = 'center'; ctx.textBaseline = 'bottom';
  ctx.fillText('+X', cx, cy - R - 1);
  ctx.textAlign = 'left'; ctx.textBaseline = 'middle';
  ctx.fillText('+Y', cx + R + 2, cy);
  // one dot per degree of azimuth that holds a sample (+X up, +Y right: as the sectors above)
  const deg = degrees;
  ctx.fillStyle = '#111';
  ctx.beginPath();
  for (let d = 0; d < 360; d++) {
    if (!deg[d]) continue;
    const t = (d + 0.5) * Math.PI / 180;
    const px = cx + Math.sin(t) * R, py = cy - Math.cos(t) * R;
    ctx.moveTo(px + 2.2, py);
    ctx.arc(px, py, 2.2, 0, 2 * Math.PI);
  }
  ctx.fill();
  return { sectors, filled };
}

export function destroyAll() {
  for (const u of charts.values()) u.destroy();
  charts.clear();
}
