// The bad-input corpus (tests/corpus/bad/cases.tsv) replayed through the wasm API of the
// committed pkg/, in Node: the API must refuse with the same core message the CLI prints
// (after its "fluxcal: FILE: " prefix), or read the same number of samples and rejected lines.
// Run: node tests/corpus-wasm.mjs   (prints "N passed, N failed")
import { readFile } from 'node:fs/promises';
import init, { parseTable, fitOrthogonality, fitTilt, parseCalibration, applyCalibration } from '../pkg/fluxcal.js';

await init({ module_or_path: await readFile(new URL('../pkg/fluxcal_bg.wasm', import.meta.url)) });
const dir = new URL('./corpus/bad/', import.meta.url);
const table1 = parseTable(await readFile(new URL('../data/paper_table1.csv', import.meta.url), 'utf8'));
const cases = (await readFile(new URL('cases.tsv', dir), 'utf8')).split('\n')
  .filter((l) => l.trim() && !l.startsWith('#'))
  .map((l) => { const [file, command, exit, expected = ''] = l.split('\t'); return { file, command, exit: Number(exit), expected }; });

// The CLI and the page decode files the same way: UTF-8, invalid bytes replaced.
const decode = (bytes) => new TextDecoder('utf-8').decode(bytes);

function run(c, text) {
  if (c.command === 'apply') {
    const doc = parseCalibration(text);
    const out = applyCalibration(doc, table1.x, table1.y, table1.z);
    return `works: ${out.x.length} samples, 0 rejected`;
  }
  const t = parseTable(text);
  const works = `works: ${t.x.length} samples, ${t.rejectedLines.length} rejected`;
  if (c.command === 'fit-ortho') fitOrthogonality(t.x, t.y, t.z);
  else if (c.command === 'fit-tilt') fitTilt(t.x, t.y, t.z);
  else throw new Error(`unknown command ${c.command}`);
  return works;
}

let passed = 0, failed = 0;
for (const c of cases) {
  const text = decode(await readFile(new URL(c.file, dir)));
  let got;
  try { got = run(c, text); } catch (e) { got = e instanceof Error ? `error: ${e.message}` : `not an Error: ${e}`; }
  const ok = c.exit === 0 ? got === c.expected : got.startsWith(`error: ${c.expected.trimEnd()}`);
  if (ok) passed++;
  else { failed++; console.log(`FAIL ${c.file} (${c.command}): got "${got}", want ${c.exit === 0 ? '' : 'an error starting '}"${c.expected}"`); }
}
console.log(`wasm API on the bad-input corpus (${cases.length} cases): ${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
