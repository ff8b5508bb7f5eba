// The bad-input corpus (tests/corpus/bad/cases.tsv) replayed through the wasm API of the
// committed pkg/, in Node: the API must refuse with the same core message the CLI prints
// (after its "fluxcal: FILE: " prefix), or read the same number of samples and rejected lines.
// Run: node tests/corpus-wasm.mjs   (prints "N passed, N failed")
import { readFile } from 'node:fs/promises';
import init, { parseTable, fitOrthogonality, fitTilt, parseCalibration, applyCalibration, TableReader } from '../pkg/fluxcal.js';

await init({ module_or_path: await readFile(new URL('../pkg/fluxcal_bg.wasm', import.meta.url)) });
const dir = new URL('./corpus/bad/', import.meta.url);
const table1 = parseTable(await readFile(new URL('../data/paper_table1.csv', import.meta.url), 'utf8'));
const cases = (await readFile(new URL('cases.tsv', dir), 'utf8')).split('\n')
  .filter((l) => l.trim() && !l.startsWith('#'))
  .map((l) => { const [file, command, exit, expected = ''] = l.split('\t'); return { file, command, exit: Number(exit), expected }; });

// Tables go in as bytes, through the streaming reader, in slices (as the page's worker reads a
// File and the CLI reads a file): one rule for invalid UTF-8 everywhere. Documents are text.
function readTable(bytes) {
  const r = new TableReader(undefined);
  try {
    for (let i = 0; i < bytes.length; i += 7) r.push(bytes.subarray(i, i + 7));
    return r.finish();
  } finally {
    r.free();
  }
}

function run(c, bytes) {
  if (c.command === 'apply') {
    const doc = parseCalibration(new TextDecoder('utf-8').decode(bytes));
    const out = applyCalibration(doc, table1.x, table1.y, table1.z);
    return `works: ${out.x.length} samples, 0 rejected`;
  }
  const t = readTable(bytes);
  const works = `works: ${t.x.length} samples, ${t.rejectedLines.length} rejected`;
  let fit;
  if (c.command === 'fit-ortho') fit = fitOrthogonality(t.x, t.y, t.z);
  else if (c.command === 'fit-tilt') fit = fitTilt(t.x, t.y, t.z);
  else throw new Error(`unknown command ${c.command}`);
  // "works: …; warns: TEXT": the fit's warning that holds TEXT (the CLI's summary line)
  const text = c.expected.split('; warns: ')[1];
  if (text === undefined) return works;
  const warned = fit.warnings.find((w) => w.includes(text));
  return `${works}; warns: ${warned ? text : `(none holds it: ${JSON.stringify(fit.warnings)})`}`;
}

let passed = 0, failed = 0;
for (const c of cases) {
  const bytes = new Uint8Array(await readFile(new URL(c.file, dir)));
  let got;
  try { got = run(c, bytes); } catch (e) { got = e instanceof Error ? `error: ${e.message}` : `not an Error: ${e}`; }
  const ok = c.exit === 0 ? got === c.expected : got.startsWith(`error: ${c.expected.trimEnd()}`);
  if (ok) passed++;
  else { failed++; console.log(`FAIL ${c.file} (${c.command}): got "${got}", want ${c.exit === 0 ? '' : 'an error starting '}"${c.expected}"`); }
}
console.log(`wasm API on the bad-input corpus (${cases.length} cases): ${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
