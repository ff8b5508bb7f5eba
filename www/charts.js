// Charts (uPlot, vendored) and the two coverage views (canvas). Every value plotted comes from
// the wasm API or from the raw samples; the only arithmetic here is chart geometry (axis
// ordering, histogram bins, pixel positions) and decimation for display: a long series is cut to
// its minimum and maximum per pixel column, so uPlot never gets more than 2 points per column.
import uPlot from './vendor/uplot/uPlot.esm.js';

const C = {
  x: '#c0392b', y: '#1e8449', z: '#1f5fbf',
  before: '#d35400', after: '#1f5fbf', other: '#7d3c98', grid: '#e3e6ec',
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
  const u = new uPlot({ width, height: opts.height || 230, legend: { live: true }, cursor: { drag: { x: true, y: false } }, ...opts }, data, el);
  charts.set(el, u);
  if (observer) observer.observe(el);
  el.dataset.points = String(data[0].length);
  el.dataset.samples = String(samples);
  return u;
}

/** Pixel columns of a chart in el (its width; the plot area is narrower). */
const columnsOf = (el) => Math.max(100, Math.floor(el.clientWidth || 480));

/**
 * Min–max decimation of series over the sample number: for n > 2·cols samples, each of cols
 * buckets gives its first and last sample number as x and, per series, its minimum and maximum in
 * the order they occur. Non-finite values are skipped (a bucket with none is a gap). Fewer
 * samples pass unchanged.
 */
export function decimate(ys, cols, x0 = 1) {
  const n = ys.length ? ys[0].length : 0;
  if (n <= 2 * cols) return [seq(n, x0), ...ys];
  const xs = new Float64Array(2 * cols);
  const outs = ys.map(() => new Array(2 * cols).fill(null));
  for (let b = 0; b < cols; b++) {
    const lo = Math.floor((b * n) / cols), hi = Math.floor(((b + 1) * n) / cols);
    xs[2 * b] = lo + x0;
    xs[2 * b + 1] = hi - 1 + x0;
    for (let s = 0; s < ys.length; s++) {
      const a = ys[s];
      let mn = Infinity, mx = -Infinity, imn = -1, imx = -1;
      for (let i = lo; i < hi; i++) {
        const v = a[i];
        if (v < mn) { mn = v; imn = i; }
        if (v > mx) { mx = v; imx = i; }
      }
      if (imn < 0) continue;
      const o = outs[s];
      if (imn <= imx) { o[2 * b] = mn; o[2 * b + 1] = mx; } else { o[2 * b] = mx; o[2 * b + 1] = mn; }
    }
  }
  return [xs, ...outs];
}

function seq(n, start = 1) {
  const a = new Float64Array(n);
  for (let i = 0; i < n; i++) a[i] = i + start;
  return a;
}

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
  update(x, y, z) {
    const n = x.length;
    const from = Math.max(0, n - this.keep);
    const data = decimate([x.subarray ? x.subarray(from) : x.slice(from), y.subarray ? y.subarray(from) : y.slice(from), z.subarray ? z.subarray(from) : z.slice(from)], columnsOf(this.el), from + 1);
    if (!this.u || !this.el.isConnected || charts.get(this.el) !== this.u) {
      this.u = render(this.el, {
        height: 210,
        scales: sampleScale,
        axes: [countAxis('sample'), axis('nT', { size: 64 })],
        series: [{ label: 'sample' }, line('Bx', C.x, { points: { show: false } }), line('By', C.y, { points: { show: false } }), line('Bz', C.z, { points: { show: false } })],
      }, data, n - from);
    } else {
      this.u.setData(data);
      this.el.dataset.points = String(data[0].length);
      this.el.dataset.samples = String(n - from);
    }
  }
}

// ------------------------------------------------------------------ result charts

/** Fig. 2: |B| before and after the orthogonality correction, per sample. */
export function magnitudeChart(el, before, after) {
  render(el, {
    scales: sampleScale,
    axes: [countAxis('sample'), axis('|B|, nT', { size: 64 })],
    series: [{ label: 'sample' }, line('before', C.before), line('after', C.after)],
  }, decimate([before, after], columnsOf(el)), before.length);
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
      series.push(line(`${names[p]} (${t.label})`, colors[p % colors.length], { dash: ti ? [6, 4] : undefined, points: { size: 4 } }));
    }
  });
  if (!xs) xs = seq(0);
  render(el, {
    scales: sampleScale,
    axes: [countAxis('iteration'), axis('degrees (or gain, nT)', { size: 64, values: tickLabels })],
    series,
  }, [xs, ...data]);
}

/**
 * Fig. 4: Bz before and after the tilt correction against azimuth. Up to 2 samples per pixel
 * column they are drawn in azimuth order; more are cut to each column's minimum and maximum.
 */
export function bzChart(el, azimuthDeg, before, after) {
  const n = azimuthDeg.length, cols = columnsOf(el);
  let data;
  if (n <= 2 * cols) {
    const order = Array.from(azimuthDeg, (_, i) => i).sort((a, b) => azimuthDeg[a] - azimuthDeg[b]);
    const pick = (arr) => Float64Array.from(order, (i) => arr[i]);
    data = [pick(azimuthDeg), pick(before), pick(after)];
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
  }, data, n);
}

/** The corrected components per sample. */
export function componentsChart(el, x, y, z) {
  render(el, {
    scales: sampleScale,
    axes: [countAxis('sample'), axis('nT', { size: 64 })],
    series: [{ label: 'sample' }, line('Bx', C.x), line('By', C.y), line('Bz', C.z)],
  }, decimate([x, y, z], columnsOf(el)), x.length);
}

/** Histogram (20 bins over the combined range) of the residuals after step 1 (|B| − F) and step 2 (Bz − mean Bz). */
export function histogramChart(el, before, after, unit = 'nT') {
  let lo = Infinity, hi = -Infinity;
  for (const a of [before, after]) for (let i = 0; i < a.length; i++) { const v = a[i]; if (v < lo) lo = v; if (v > hi) hi = v; }
  const bins = 20;
  const width = hi > lo ? (hi - lo) / bins : 1;
  const centres = new Float64Array(bins);
  for (let i = 0; i < bins; i++) centres[i] = lo + (i + 0.5) * width;
  const count = (arr) => {
    const c = new Array(bins).fill(0);
    for (let i = 0; i < arr.length; i++) c[Math.min(bins - 1, Math.max(0, Math.floor((arr[i] - lo) / width)))]++;
    return c;
  };
  const bars = uPlot.paths.bars;
  render(el, {
    scales: { x: { time: false, range: [lo - width * 0.1, hi + width * 0.1] }, y: { range: (u, min, max) => [0, Math.max(1, max) * 1.1] } },
    axes: [axis(`residual, ${unit}`), axis('samples', { size: 64, incrs: countIncrs })],
    series: [
      { label: 'residual bin centre' },
      { label: 'step 1: |B| − F', stroke: C.before, fill: 'rgba(211,84,0,0.35)', paths: bars({ size: [0.9, 60] }), points: { show: false } },
      { label: 'step 2: Bz − mean', stroke: C.after, fill: 'rgba(31,95,191,0.45)', paths: bars({ size: [0.5, 40] }), points: { show: false } },
    ],
  }, [centres, count(before), count(after)], before.length + after.length);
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
 * Directions binned in 2° × 2° of azimuth × elevation, for the coverage map: the 30° cells are
 * exact unions of these bins, and one dot per filled bin draws a million samples as fast as twenty.
 * add() takes more directions, so a live capture is binned as it grows.
 */
export class DirectionGrid {
  constructor() { this.counts = new Uint32Array(180 * 90); this.samples = 0; }
  /** A grid binned elsewhere (the worker), with the same bins. */
  static of(counts, samples) { const g = new DirectionGrid(); g.counts = counts; g.samples = samples; return g; }
  add({ azimuthDeg, elevationDeg }) {
    const c = this.counts;
    for (let i = 0; i < azimuthDeg.length; i++) {
      const az = azimuthDeg[i], el = elevationDeg[i];
      if (!(az >= 0) || !(el >= -90)) continue;
      const a = Math.min(179, Math.floor(az / 2));
      const e = Math.min(89, Math.max(0, Math.floor((90 - el) / 2)));
      c[e * 180 + a]++;
    }
    this.samples += azimuthDeg.length;
    return this;
  }
}

/**
 * The directions of the samples on an azimuth/elevation map (30° cells, 12 × 6), from a
 * DirectionGrid or { azimuthDeg, elevationDeg }. Returns { filled, cells, samples }.
 */
export function sphereCoverage(canvas, dirs) {
  const grid = dirs instanceof DirectionGrid ? dirs : new DirectionGrid().add(dirs);
  const { ctx, w, h } = prepCanvas(canvas);
  const cols = 12, rows = 6;
  const left = 30, top = 6, right = 6, bottom = 18;
  const cw = (w - left - right) / cols, ch = (h - top - bottom) / rows;
  const hit = new Uint32Array(cols * rows);
  const g = grid.counts;
  for (let e = 0; e < 90; e++) for (let a = 0; a < 180; a++) {
    const k = g[e * 180 + a];
    if (k) hit[Math.floor(e / 15) * cols + Math.floor(a / 15)] += k;
  }
  let filled = 0;
  for (let r = 0; r < rows; r++) for (let c = 0; c < cols; c++) {
    const k = hit[r * cols + c];
    if (k) filled++;
    ctx.fillStyle = k ? `rgba(31,95,191,${Math.min(0.85, 0.3 + 0.15 * k)})` : '#f0f2f6';
    ctx.fillRect(left + c * cw + 0.5, top + r * ch + 0.5, cw - 1, ch - 1);
  }
  // one dot per filled 2° bin, at its centre, in one path; where the dots would merge into a
  // black sheet (many bins filled), small faint ones, so that the cells stay readable
  let bins = 0;
  for (let i = 0; i < g.length; i++) if (g[i]) bins++;
  const dense = bins > 300;
  const r = dense ? 0.6 : 1.8;
  ctx.fillStyle = dense ? 'rgba(17,17,17,0.45)' : '#111';
  ctx.beginPath();
  for (let e = 0; e < 90; e++) for (let a = 0; a < 180; a++) {
    if (!g[e * 180 + a]) continue;
    const px = left + ((2 * a + 1) / 360) * (w - left - right), py = top + ((2 * e + 1) / 180) * (h - top - bottom);
    ctx.moveTo(px + r, py);
    ctx.arc(px, py, r, 0, 2 * Math.PI);
  }
  ctx.fill();
  ctx.fillStyle = '#5b6478';
  ctx.textAlign = 'right'; ctx.textBaseline = 'middle';
  for (const [el, yy] of [[90, top], [0, top + 3 * ch], [-90, top + 6 * ch]]) ctx.fillText(`${el}°`, left - 3, yy);
  ctx.textAlign = 'center'; ctx.textBaseline = 'top';
  for (const az of [0, 90, 180, 270, 360]) ctx.fillText(`${az}°`, left + (az / 360) * (w - left - right), h - bottom + 3);
  return { filled, cells: cols * rows, samples: grid.samples };
}

/** Which 1° of azimuth holds a sample: the dots of the polar view. */
export function azimuthDegrees(az) {
  const deg = new Uint8Array(360);
  for (let i = 0; i < az.length; i++) if (az[i] >= 0) deg[Math.min(359, Math.floor(az[i]))] = 1;
  return deg;
}

/**
 * A polar view of the samples' horizontal directions (a dot per degree of azimuth that holds a
 * sample: `degrees` from azimuthDegrees() or the worker); with azimuthDeg from a tilt fit, the 30°
 * sectors covered are filled. Returns { sectors, filled } (after a fit).
 */
export function azimuthCoverage(canvas, degrees, azimuthDeg = null) {
  const { ctx, w, h } = prepCanvas(canvas);
  const cx = h / 2 + 4, cy = h / 2, R = h / 2 - 14;
  let filled = 0;
  const sectors = 12;
  if (azimuthDeg) {
    const hit = new Uint32Array(sectors);
    for (let i = 0; i < azimuthDeg.length; i++) hit[Math.min(sectors - 1, Math.floor(((azimuthDeg[i] % 360) + 360) % 360 / 30))]++;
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
