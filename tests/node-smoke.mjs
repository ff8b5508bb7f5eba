// Node smoke test of the committed pkg/: import it as a package, fit Table 1 and Table 2.
// Run: node tests/node-smoke.mjs   (prints "N passed, N failed")
import { readFile } from 'node:fs/promises';
import init, { paperTables, fitOrthogonality, fitTilt, calibrate, serializeCalibration, parseCalibration, version, TableReader, SampleStore, applyCalibration, readTableFile } from '../pkg/fluxcal.js';

const wasm = await readFile(new URL('../pkg/fluxcal_bg.wasm', import.meta.url));
await init({ module_or_path: wasm });

let passed = 0, failed = 0;
function check(name, ok, detail = '') {
  if (ok) { passed++; console.log(`ok   ${name}`); }
  else { failed++; console.log(`FAIL ${name} ${detail}`); }
}

const t = paperTables();
const o = fitOrthogonality(t.table1.x, t.table1.y, t.table1.z);
check('alpha 0.5974', Math.abs(o.alphaDeg - 0.5974) < 1e-3, o.alphaDeg);
check('beta -0.7875', Math.abs(o.betaDeg + 0.7875) < 1e-3, o.betaDeg);
check('gamma -0.1035', Math.abs(o.gammaDeg + 0.1035) < 1e-3, o.gammaDeg);
check('|B| std 269.8 -> 37.5', Math.abs(o.before.stdNt - 269.8) < 0.05 && Math.abs(o.after.stdNt - 37.5) < 0.05);
check('series are Float64Array', o.magnitudeAfterNt instanceof Float64Array && o.magnitudeAfterNt.length === 20);
const tilt = fitTilt(t.table2.x, t.table2.y, t.table2.z, { orthogonality: o });
check('theta 0.3128', Math.abs(tilt.thetaDeg - 0.3128) < 1e-3, tilt.thetaDeg);
check('phi -0.0937', Math.abs(tilt.phiDeg + 0.0937) < 1e-3, tilt.phiDeg);
const both = calibrate({ orthogonality: t.table1, tilt: t.table2 });
const text = serializeCalibration(both.document);
check('document round trip', parseCalibration(text).tilt.thetaDeg === both.document.tilt.thetaDeg);
try {
  fitOrthogonality(new Float64Array(3), new Float64Array(3), new Float64Array(3));
  check('refusal throws', false);
} catch (e) {
  check('refusal throws an Error with the core message', e instanceof Error && e.message === 'fewer samples than parameters: the angles model needs at least 5 samples, got 3', e.message);
  check('the Error has a kind', e.kind === 'too-few-samples', e.kind);
}
// The streaming reader: a file in slices cut inside a line and inside a character.
const bytes = new TextEncoder().encode('bx [µT],by [µT],bz [µT]\n20,26,35\n21,26,36\n');
const reader = new TableReader({ units: 'uT' });
for (const [a, b] of [[0, 4], [4, 23], [23, bytes.length]]) reader.push(bytes.subarray(a, b));
const parsed = reader.finish();
reader.free();
check('TableReader in slices', parsed.x.length === 2 && parsed.x[1] === 21000 && parsed.lines[1] === 3, JSON.stringify([...parsed.x]));
// A Blob read by the wasm itself (readTableFile, web-sys): in slices of 7 bytes (cut inside lines
// and inside the µ), with the progress and the input's record, as the TableReader gives
{
  const progress = [];
  const got = await readTableFile(new Blob([bytes]), { units: 'uT' }, { sliceBytes: 7, name: 'b.csv' }, (f) => progress.push(f));
  const x = got.store.column('x');
  check('readTableFile reads a Blob in slices into a store', got.count === 2 && x[1] === 21000 && got.store.column('lines')[1] === 3 && got.head.startsWith('bx [µT]'), JSON.stringify({ count: got.count, head: got.head }));
  check('readTableFile reports progress from 0 to 1', progress[0] === 0 && progress[progress.length - 1] === 1 && progress.length >= 3, JSON.stringify(progress));
  check("readTableFile's input record is the bytes' size and SHA-256", got.input.name === 'b.csv' && got.input.bytes === bytes.length && /^[0-9a-f]{64}$/.test(got.input.sha256), JSON.stringify(got.input));
  got.store.free();
  try {
    await readTableFile(new Blob([bytes]), { units: 'uT' }, { maxSamples: 1, tooManyMessage: 'too many for this test' }, null);
    check('readTableFile refuses more samples than maxSamples', false);
  } catch (e) {
    check('readTableFile refuses more samples than maxSamples, in its words', e.message === 'too many for this test' && e.kind === 'too-many-samples', `${e.message} ${e.kind}`);
  }
}
// Samples kept in wasm memory: a TableReader's store and a store of columns give calibrate the
// same fit as the columns themselves, and nothing is copied out unless asked for.
const csv = ['x,y,z', ...Array.from(t.table1.x, (x, i) => `${x},${t.table1.y[i]},${t.table1.z[i]}`)].join('\n');
const r2 = new TableReader();
r2.push(new TextEncoder().encode(csv));
const stored = r2.finishStore();
r2.free();
check('finishStore keeps the samples in a store', stored.store instanceof SampleStore && stored.count === 20 && stored.store.count === 20 && !('x' in stored) && stored.first.x.length === 5 && stored.first.lines[0] === 2, JSON.stringify(Object.keys(stored)));
const fromStore = calibrate({ orthogonality: stored.store, tilt: new SampleStore(t.table2.x, t.table2.y, t.table2.z) });
check('calibrate on stores equals calibrate on columns', fromStore.document.orthogonality.alphaDeg === both.document.orthogonality.alphaDeg && fromStore.document.tilt.thetaDeg === both.document.tilt.thetaDeg, `${fromStore.document.orthogonality.alphaDeg} vs ${both.document.orthogonality.alphaDeg}`);
const col = stored.store.column('y');
check('a store column is a copy of the samples', col instanceof Float64Array && col.length === 20 && col[3] === t.table1.y[3] && stored.store.column('lines', 2, 4)[0] === 4 && stored.store.column('timeS') === null);
const applied = stored.store.applyCalibration(both.document), appliedCols = applyCalibration(both.document, t.table1.x, t.table1.y, t.table1.z);
check('applyCalibration on a store equals it on columns, to the bit', applied.total.every((v, i) => v === appliedCols.total[i]) && applied.x.every((v, i) => v === appliedCols.x[i]), `${applied.total[0]} vs ${appliedCols.total[0]}`);
// The coverage bins made in wasm equal the directions binned as the worker used to in JS
// (charts.js binOf's rule), on a simulated sphere of attitudes
{
  const { simulate } = await import('../pkg/fluxcal.js');
  const sim = simulate({ samples: 20000, seed: 9 });
  const st = new SampleStore(sim.x, sim.y, sim.z);
  const bins = st.coverageBins(), d = st.directions();
  const grid = new Uint32Array(180 * 120), degrees = new Uint8Array(360);
  for (let i = 0; i < d.azimuthDeg.length; i++) {
    const a = d.azimuthDeg[i], e = d.elevationDeg[i];
    if (!(a >= 0) || !(e >= -90)) continue;
    grid[Math.min(119, Math.max(0, Math.floor((1 - Math.sin((e * Math.PI) / 180)) * 60))) * 180 + Math.min(179, Math.floor(a / 2))]++;
    degrees[Math.min(359, Math.floor(a))] = 1;
  }
  const differ = grid.reduce((k, v, i) => k + (v !== bins.grid[i]), 0);
  check('coverageBins equals the directions binned in JS', bins.grid instanceof Uint32Array && bins.grid.length === 21600 && differ === 0 && bins.azimuthDegrees.every((v, i) => v === degrees[i]) && bins.grid.reduce((a, b) => a + b, 0) === 20000, `${differ} bins differ`);
  st.free();
}
const part = stored.store.applyCalibration(both.document, 5, 12);
check('applyCalibration of a range of a store is that range of the whole, to the bit', part.x.length === 7 && part.total.every((v, i) => v === applied.total[5 + i]) && part.z.every((v, i) => v === applied.z[5 + i]) && stored.store.applyCalibration(both.document, 18, 99).x.length === 2, `${part.x.length}`);
stored.store.free();
try {
  calibrate({ orthogonality: stored.store });
  check('a freed store is refused', false);
} catch (e) {
  check('a freed store is refused in words', e.message === 'these samples were released (the SampleStore was freed); load them again', e.message);
}
try {
  calibrate({ tilt: t.table1 });
  check('calibrate refusal', false);
} catch (e) {
  check('a pipeline refusal names its step', e.step === 'tilt' && e.message.startsWith('tilt step: '), e.message);
}
// The charts' data decimated in wasm (chartColumns): a long simulated run with a spike, cut to
// 2 points per column; the same fit as with the per-sample series, which are then absent.
{
  const { simulate } = await import('../pkg/fluxcal.js');
  const a = simulate({ samples: 5000, seed: 3 });
  a.x[1234] *= 1.02;
  const turn = simulate({ run: 'level-turn', samples: 3000, seed: 4 });
  const full = calibrate({ orthogonality: a, tilt: turn });
  const c = calibrate({ orthogonality: a, tilt: turn }, { chartColumns: 300 });
  const oc = c.orthogonality.chart, tc = c.tilt.chart;
  check('chartColumns: the same fit, no per-sample series', c.document.orthogonality.alphaDeg === full.document.orthogonality.alphaDeg && !('magnitudeAfterNt' in c.orthogonality) && !('bzAfterNt' in c.tilt));
  check('chartColumns: 2 points per column standing for every sample', oc.x.length === 600 && oc.magnitudeAfterNt.length === 600 && oc.samples === 5000 && tc.azimuth.x.length === 600 && tc.samples === 3000 && !oc.xIsTime, `${oc.x.length} ${oc.samples}`);
  const max = (v) => v.reduce((m, x) => (x > m ? x : m), -Infinity);
  check('chartColumns: each column keeps its extremes (the spike)', max(oc.magnitudeBeforeNt) === max(full.orthogonality.magnitudeBeforeNt) && max(oc.outlierMagnitudeNt) === full.orthogonality.magnitudeAfterNt[1234], `${max(oc.outlierMagnitudeNt)}`);
  const sum = (v) => v.reduce((s, x) => s + x, 0);
  check('chartColumns: one histogram range, each step\'s kept residuals counted', oc.histogram.centresNt.length === 20 && oc.histogram.centresNt[0] === tc.histogram.centresNt[0] && sum(oc.histogram.counts) === 5000 - c.orthogonality.outliers.length && sum(tc.histogram.counts) === 3000 && c.orthogonality.outliers.some((q) => q.sample === 1235), `${sum(oc.histogram.counts)} ${JSON.stringify(c.orthogonality.outliers.map((q) => q.sample))}`);
  check('chartColumns: the corrected turn covers every 30° of azimuth', tc.azimuthDegrees.length === 360 && [...Array(12).keys()].every((s) => tc.azimuthDegrees.subarray(30 * s, 30 * s + 30).some(Boolean)));
  try {
    calibrate({ orthogonality: a }, { chartColumns: 2.5 });
    check('a bad chartColumns is refused', false);
  } catch (e) {
    check('a bad chartColumns is refused in words', e.message === 'calibrate options: chartColumns must be a whole number of pixel columns from 1 to 16384, not 2.5', e.message);
  }
}
// The serial capture in wasm memory: the port's bytes cut inside a line and a character, a
// paused chunk, the live estimate fed where the samples are, copies of a range, the end.
{
  const { SerialCapture, LiveFit, simulate } = await import('../pkg/fluxcal.js');
  const cap = new SerialCapture({ units: 'uT' });
  const bytes = new TextEncoder().encode('20,26,35\r\n21,26,36 °\nbad line\n22,27,3');
  let rejected = 0;
  for (const [a, b] of [[0, 3], [3, 21], [21, 22], [22, bytes.length]]) rejected += cap.push(bytes.subarray(a, b), 1.7e12 + a, true).rejectedLines.length;
  const c = cap.columns();
  check('SerialCapture: the samples of bytes cut anywhere, nT, strictly later arrivals', cap.count === 1 && c.x[0] === 20000 && c.arrivalS.length === 1 && rejected === 2 && cap.unfinished === '22,27,3', `${cap.count} ${rejected} ${JSON.stringify(cap.unfinished)}`);
  const paused = cap.push(new TextEncoder().encode('7\n'), 1.7e12 + 99, false);
  check('SerialCapture: paused, a line is read and dropped', paused.added === 0 && paused.read === 1 && cap.count === 1 && paused.nextLineNumber === 5);
  const end = cap.endOfStream(true);
  check('SerialCapture: the end of the stream has no unfinished line left', end.unfinished === null && end.added === 0);
  const sim = simulate({ samples: 600, seed: 5 });
  const big = new SerialCapture();
  big.appendStored({ x: sim.x, y: sim.y, z: sim.z });
  const live = new LiveFit();
  live.pushCapture(big, 0);
  const ref = new LiveFit();
  ref.push(sim.x, sim.y, sim.z);
  check('SerialCapture: LiveFit.pushCapture reads the samples where they are', live.samples === 600 && JSON.stringify(live.estimate(true)) === JSON.stringify(ref.estimate(true)));
  const part = big.columns(590, 9999);
  check('SerialCapture: columns(from, to) copies the range, clamped', part.x.length === 10 && part.x[0] === sim.x[590] && Number.isNaN(part.arrivalS[0]));
  try {
    big.appendStored({ x: [1, 2], y: [1], z: [1, 2] });
    check('SerialCapture: a bad stored batch is refused', false);
  } catch (e) {
    check('SerialCapture: a bad stored batch is refused in words', e.message === 'a stored batch has columns of 2 and 1 values' && big.count === 600, e.message);
  }
  cap.free(); big.free(); live.free(); ref.free();
}
{
  // Hobby firmware's records through the same core reader: JSON lines and checksummed sentences.
  const { parseSerial } = await import('../pkg/fluxcal.js');
  const json = parseSerial('', '{"x":20,"y":26,"z":35,"temp_c":24.5}\n[1,2,3]\n{"x":1,"y":2}\n', { units: 'uT' });
  check('parseSerial: a JSON line, its temperature, and the lines that are not one, in words',
    json.detected === 'json-lines' && json.x[0] === 20000 && json.temperatureC[0] === 24.5 &&
    json.rejectedLines[0].reason.endsWith('; got an array') &&
    json.rejectedLines[1].reason.startsWith('the JSON object has no z key (found keys: x, y)'), JSON.stringify(json.rejectedLines));
  const sum = (body) => body.split('').reduce((a, c) => a ^ c.charCodeAt(0), 0).toString(16).toUpperCase().padStart(2, '0');
  const good = `$MAG,20,26,35*${sum('MAG,20,26,35')}`;
  const bad = `$MAG,29,26,35*${sum('MAG,20,26,35')}`;
  const s = parseSerial('', `${good}\n${bad}\n`, { units: 'uT', xyzFields: [1, 2, 3] });
  check('parseSerial: a sentence is read, and a bad checksum is a rejected line that says so',
    s.detected === 'sentence' && s.x.length === 1 && s.z[0] === 35000 && s.rejectedLines.length === 1 &&
    s.rejectedLines[0].line === 2 && s.rejectedLines[0].reason.includes('checksum'), JSON.stringify(s.rejectedLines));
}
check('version', typeof version() === 'string');
console.log(`node smoke (pkg ${version()}): ${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
