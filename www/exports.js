// Downloads (the fluxcal/1 document, corrected data as CSV, the C header) and CSV writing.
// Formatting only: every number is written as the wasm API gave it (String() round-trips f64).

/** Offer text as a file download. */
export function download(name, text, type = 'text/plain') {
  const blob = new Blob([text], { type: `${type};charset=utf-8` });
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

/** CSV of samples: `sample,<line?>,x_nt,y_nt,z_nt[,total_nt]`. */
export function samplesCsv({ x, y, z, total = null, t = null, lines = null }, comment = '') {
  const head = ['sample'];
  if (lines) head.push('line');
  if (t) head.push('t');
  head.push('x_nt', 'y_nt', 'z_nt');
  if (total) head.push('total_nt');
  const out = [];
  if (comment) for (const c of comment.split('\n')) out.push(`# ${c}`);
  out.push(head.join(','));
  for (let i = 0; i < x.length; i++) {
    const row = [String(i + 1)];
    if (lines) row.push(num(lines[i]));
    if (t) row.push(num(t[i]));
    row.push(num(x[i]), num(y[i]), num(z[i]));
    if (total) row.push(num(total[i]));
    out.push(row.join(','));
  }
  return out.join('\n') + '\n';
}
