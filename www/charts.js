// Charts (uPlot, vendored) and the two coverage views (canvas). Every value plotted comes from
// the wasm API or from the raw samples; the only arithmetic here is chart geometry (axis
// ordering, histogram bins, pixel positions).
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

/** Create or replace the chart in el. */
function render(el, opts, data) {
  const old = charts.get(el);
  if (old) old.destroy();
  el.textContent = '';
  const width = Math.max(260, Math.floor(el.clientWidth || 480));
  const u = new uPlot({ width, height: opts.height || 230, legend: { live: true }, cursor: { drag: { x: true, y: false } }, ...opts }, data, el);
  charts.set(el, u);
  if (observer) observer.observe(el);
  return u;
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
  constructor(el, keep = 600) {
    this.el = el; this.keep = keep; this.u = null;
  }
  update(x, y, z) {
    const n = x.length;
    const from = Math.max(0, n - this.keep);
    const data = [seq(n - from, from + 1), x.slice(from), y.slice(from), z.slice(from)];
    if (!this.u || !this.el.isConnected || charts.get(this.el) !== this.u) {
      this.u = render(this.el, {
        height: 210,
        scales: sampleScale,
        axes: [countAxis('sample'), axis('nT', { size: 64 })],
        series: [{ label: 'sample' }, line('Bx', C.x, { points: { show: false } }), line('By', C.y, { points: { show: false } }), line('Bz', C.z, { points: { show: false } })],
      }, data);
    } else {
      this.u.setData(data);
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
  }, [seq(before.length), before, after]);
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
    axes: [countAxis('iteration'), axis('degrees (or gain, nT)', { size: 64 })],
    series,
  }, [xs, ...data]);
}

/** Fig. 4: Bz before and after the tilt correction against azimuth (samples in azimuth order). */
export function bzChart(el, azimuthDeg, before, after) {
  const order = Array.from(azimuthDeg, (_, i) => i).sort((a, b) => azimuthDeg[a] - azimuthDeg[b]);
  const pick = (arr) => Float64Array.from(order, (i) => arr[i]);
  render(el, {
    scales: { x: { time: false, range: [0, 360] } },
    axes: [axis('azimuth, degrees', { incrs: [30, 45, 90] }), axis('Bz, nT', { size: 64 })],
    series: [{ label: 'azimuth °' }, line('before', C.before), line('after', C.after)],
  }, [pick(azimuthDeg), pick(before), pick(after)]);
}

/** The corrected components per sample. */
export function componentsChart(el, x, y, z) {
  render(el, {
    scales: sampleScale,
    axes: [countAxis('sample'), axis('nT', { size: 64 })],
    series: [{ label: 'sample' }, line('Bx', C.x), line('By', C.y), line('Bz', C.z)],
  }, [seq(x.length), x, y, z]);
}

/** Histogram (20 bins over the combined range) of the residuals after step 1 (|B| − F) and step 2 (Bz − mean Bz). */
export function histogramChart(el, before, after, unit = 'nT') {
  let lo = Infinity, hi = -Infinity;
  for (const a of [before, after]) for (const v of a) { if (v < lo) lo = v; if (v > hi) hi = v; }
  const bins = 20;
  const width = hi > lo ? (hi - lo) / bins : 1;
  const centres = new Float64Array(bins);
  for (let i = 0; i < bins; i++) centres[i] = lo + (i + 0.5) * width;
  const count = (arr) => {
    const c = new Array(bins).fill(0);
    for (const v of arr) c[Math.min(bins - 1, Math.max(0, Math.floor((v - lo) / width)))]++;
    return c;
  };
  const bars = uPlot.paths.bars;
  render(el, {
    scales: { x: { time: false, range: [lo - width * 0.1, hi + width * 0.1] }, y: { range: (u, min, max) => [0, Math.max(1, max) * 1.1] } },
    axes: [axis(`residual, ${unit}`), axis('samples', { size: 48, incrs: countIncrs })],
    series: [
      { label: 'residual bin centre' },
      { label: 'step 1: |B| − F', stroke: C.before, fill: 'rgba(211,84,0,0.35)', paths: bars({ size: [0.9, 60] }), points: { show: false } },
      { label: 'step 2: Bz − mean', stroke: C.after, fill: 'rgba(31,95,191,0.45)', paths: bars({ size: [0.5, 40] }), points: { show: false } },
    ],
  }, [centres, count(before), count(after)]);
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
 * The directions of the samples on an azimuth/elevation map (30° cells, 12 × 6).
 * Returns { filled, cells }.
 */
export function sphereCoverage(canvas, { azimuthDeg, elevationDeg }) {
  const { ctx, w, h } = prepCanvas(canvas);
  const cols = 12, rows = 6;
  const left = 30, top = 6, right = 6, bottom = 18;
  const cw = (w - left - right) / cols, ch = (h - top - bottom) / rows;
  const hit = new Uint32Array(cols * rows);
  const n = azimuthDeg.length;
  const pts = [];
  for (let i = 0; i < n; i++) {
    const az = azimuthDeg[i], el = elevationDeg[i];
    const c = Math.min(cols - 1, Math.floor(az / 30));
    const rr = Math.min(rows - 1, Math.floor((90 - el) / 30));
    hit[rr * cols + c]++;
    pts.push([left + (az / 360) * (w - left - right), top + ((90 - el) / 180) * (h - top - bottom)]);
  }
  let filled = 0;
  for (let r = 0; r < rows; r++) for (let c = 0; c < cols; c++) {
    const k = hit[r * cols + c];
    if (k) filled++;
    ctx.fillStyle = k ? `rgba(31,95,191,${Math.min(0.85, 0.3 + 0.15 * k)})` : '#f0f2f6';
    ctx.fillRect(left + c * cw + 0.5, top + r * ch + 0.5, cw - 1, ch - 1);
  }
  ctx.fillStyle = '#111';
  for (const [px, py] of pts) { ctx.beginPath(); ctx.arc(px, py, 1.8, 0, 2 * Math.PI); ctx.fill(); }
  ctx.fillStyle = '#5b6478';
  ctx.textAlign = 'right'; ctx.textBaseline = 'middle';
  for (const [el, yy] of [[90, top], [0, top + 3 * ch], [-90, top + 6 * ch]]) ctx.fillText(`${el}°`, left - 3, yy);
  ctx.textAlign = 'center'; ctx.textBaseline = 'top';
  for (const az of [0, 90, 180, 270, 360]) ctx.fillText(`${az}°`, left + (az / 360) * (w - left - right), h - bottom + 3);
  return { filled, cells: cols * rows, samples: n };
}

/**
 * A polar view of the samples' horizontal directions (dots on a ring); with azimuthDeg from a
 * tilt fit, the 30° sectors covered are filled. Returns { sectors, filled } (after a fit).
 */
export function azimuthCoverage(canvas, rawAzimuthDeg, azimuthDeg = null) {
  const { ctx, w, h } = prepCanvas(canvas);
  const cx = h / 2 + 4, cy = h / 2, R = h / 2 - 14;
  let filled = 0;
  const sectors = 12;
  if (azimuthDeg) {
    const hit = new Uint32Array(sectors);
    for (const a of azimuthDeg) hit[Math.min(sectors - 1, Math.floor(((a % 360) + 360) % 360 / 30))]++;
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
  ctx.fillStyle = '#111';
  for (const a of rawAzimuthDeg) {
    // +X up, +Y right: the same sense as the sectors above
    const t = a * Math.PI / 180;
    const px = cx + Math.sin(t) * R, py = cy - Math.cos(t) * R;
    ctx.beginPath(); ctx.arc(px, py, 2.2, 0, 2 * Math.PI); ctx.fill();
  }
  return { sectors, filled };
}

export function destroyAll() {
  for (const u of charts.values()) u.destroy();
  charts.clear();
}
