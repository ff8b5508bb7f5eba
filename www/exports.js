// Downloads (the fluxcal/1 document, corrected data as CSV, the C header) and CSV writing.
// Formatting only: every number is written as the wasm API gave it (String() round-trips f64).

/** Offer text (a string, or a Blob) as a file download. */
export function download(name, text, type = 'text/plain') {
  const blob = text instanceof Blob ? text : new Blob([text], { type: `${type};charset=utf-8` });
  const url = URL.createObjectURL(blob);
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  a.style.display = 'none';
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
}

const num = (v) => (Number.isFinite(v) ? String(v) : '');

/** Unix seconds as ISO 8601 UTC with microseconds (`2026-12-16T16:06:05.613250Z`): a capture's arrival times keep their order. */
export function isoMicros(seconds) {
  const us = Math.round(seconds * 1e6);
  const ms = Math.floor(us / 1000);
  return `${new Date(ms).toISOString().slice(0, -1)}${String(us - ms * 1000).padStart(3, '0')}Z`;
}

/**
 * CSV of samples: `sample,<line?>,<utc?>,<t?>,x_nt,y_nt,z_nt[,total_nt][,temp_c]`; utc: Unix
 * seconds, written as ISO 8601 UTC to the µs; temperatureC: °C (read back as the temperature column).
 */
export function samplesCsv({ x, y, z, total = null, t = null, utc = null, lines = null, temperatureC = null }, comment = '', first = 1) {
  const head = ['sample'];
  if (lines) head.push('line');
  if (utc) head.push('utc');
  if (t) head.push('t');
  head.push('x_nt', 'y_nt', 'z_nt');
  if (total) head.push('total_nt');
  if (temperatureC) head.push('temp_c');
  const out = [];
  if (comment) for (const c of comment.split('\n')) out.push(`# ${c}`);
  out.push(head.join(','));
  for (let i = 0; i < x.length; i++) {
    const row = [String(i + first)];
    if (lines) row.push(num(lines[i]));
    if (utc) row.push(Number.isFinite(utc[i]) ? isoMicros(utc[i]) : '');
    if (t) row.push(num(t[i]));
    row.push(num(x[i]), num(y[i]), num(z[i]));
    if (total) row.push(num(total[i]));
    if (temperatureC) row.push(num(temperatureC[i]));
    out.push(row.join(','));
  }
  return out.join('\n') + '\n';
}

const nextTask = () => new Promise((r) => setTimeout(r, 0));

/**
 * The same CSV as samplesCsv, as a Blob built in parts of `rows` rows with a pause between them,
 * so that a million rows never freeze the page. onProgress(fraction) after each part.
 */
export async function samplesCsvBlob(cols, comment = '', type = 'text/csv', opts = {}) {
  const pick = (a, from, to) => (a ? a.subarray ? a.subarray(from, to) : a.slice(from, to) : null);
  const part = (from, to) => ({ x: pick(cols.x, from, to), y: pick(cols.y, from, to), z: pick(cols.z, from, to), total: pick(cols.total, from, to), t: pick(cols.t, from, to), utc: pick(cols.utc, from, to), lines: pick(cols.lines, from, to), temperatureC: pick(cols.temperatureC, from, to) });
  return samplesCsvBlobOf(cols.x.length, part, comment, type, opts);
}

/**
 * The same CSV for `n` samples whose columns `part(from, to)` gives (or resolves to) a range at
 * a time, as samplesCsv takes them: a long run is never whole in memory (the worker corrects
 * each range of a stored source in turn).
 */
export async function samplesCsvBlobOf(n, part, comment = '', type = 'text/csv', { rows = 20000, onProgress = () => {} } = {}) {
  const parts = [];
  for (let from = 0; from < n || from === 0; from += rows) {
    const to = Math.min(n, from + rows);
    let text = samplesCsv(await part(from, to), from === 0 ? comment : '', from + 1);
    if (from > 0) text = text.slice(text.indexOf('\n') + 1); // the header line once
    parts.push(new Blob([text])); // encoded now, a part at a time, not all at the end
    onProgress(to / Math.max(1, n));
    if (to >= n) break;
    await nextTask();
  }
  return new Blob(parts, { type: `${type};charset=utf-8` });
}
