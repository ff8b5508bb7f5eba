// The wasm benchmarks in headless Chromium (playwright-core, no bundled browser).
//
//   node tests/page/bench.mjs DATA_DIR [--max-n N] [--runs K] [--page-only]   (scripts/bench.sh runs it)
//
// Starts scripts/serve.mjs on a free port and opens www/bench.html, which times the JS API of
// pkg/ on the page's MAIN THREAD (parseTable, fitOrthogonality, fitTilt, applyCalibration,
// paper-cg) over the CSV files of DATA_DIR. The files reach the page by fetch('/bench-data/F'),
// answered by a Playwright route from DATA_DIR (serve.mjs itself never serves them).
// Prints one JSON line per case: {case, n, label, seconds (median of K batches), …}, then a
// {case: "memory", route} line for each route (the page's: the file's stream in chunks into a TableReader's store, then
// calibrate on it; the columns': parseTable of the text, fitOrthogonality) of the largest attitudes
// file, read and fitted (full model) in a fresh page: the JS heap (performance.memory, precise), the wasm linear memory (it only
// grows, so its last size is its peak) and the renderer process's peak RSS (VmHWM) growth.
// Then, at the largest size, {case: 'route_ortho_full' | 'route_tilt'} (the wasm API by the page's route: readTableFile
// of the file's Blob, calibrate on the store) and {case: 'page_e2e'} (www/index.html itself: the file chosen, full
// model, to the result shown; median of 3 fresh pages, with the wasm requests a load made).
// CHROMIUM=/path/to/chromium overrides /usr/bin/chromium. Exits 1 if anything cannot run.
import { startServer, launchChromium } from './harness.mjs';
import { readFile } from 'node:fs/promises';
import { existsSync, readFileSync, readdirSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const argv = process.argv.slice(2);
const opt = (name, dflt) => {
  const i = argv.indexOf(name);
  return i >= 0 ? argv[i + 1] : dflt;
};
const dataDir = path.resolve(argv.find((a, i) => !a.startsWith('--') && !(i > 0 && argv[i - 1].startsWith('--'))) ?? path.join(root, 'target', 'bench', 'data'));
const maxN = Number(opt('--max-n', 1e6));
const fixedRuns = Number(opt('--runs', 0));
// --page-only: only the page-route and page cases (what issue 25's goals read), at the largest size
const pageOnly = argv.includes('--page-only');
const T = 600000;
/** The page case: ms from the page's ready to the file chosen (a user's time to choose it). */
const PAGE_CHOOSE_MS = 2000;


/** Peak RSS (VmHWM, bytes) of each renderer process under the browser. */
function renderers(browserPid) {
  const all = {};
  for (const d of readdirSync('/proc')) {
    if (!/^\d+$/.test(d)) continue;
    try {
      const stat = readFileSync(`/proc/${d}/stat`, 'utf8');
      const ppid = Number(stat.slice(stat.lastIndexOf(')') + 2).split(' ')[1]);
      all[d] = { ppid, cmd: readFileSync(`/proc/${d}/cmdline`, 'utf8') };
    } catch { /* gone */ }
  }
  const under = (pid) => {
    for (let p = pid, k = 0; p && k < 10; p = all[p]?.ppid, k++) if (Number(p) === browserPid) return true;
    return false;
  };
  const out = {};
  for (const [pid, { cmd }] of Object.entries(all)) {
    if (!cmd.includes('--type=renderer') || !under(pid)) continue;
    try {
      const m = /VmHWM:\s+(\d+) kB/.exec(readFileSync(`/proc/${pid}/status`, 'utf8'));
      if (m) out[pid] = Number(m[1]) * 1024;
    } catch { /* gone */ }
  }
  return out;
}


const sizes = [['paper', 'paper_table1.csv', 'paper_table2.csv']];
for (const n of [1000, 100000, 1000000]) if (n <= maxN) sizes.push([String(n), `attitudes-${n}.csv`, `level-turn-${n}.csv`]);

const server = await startServer(root);
const origin = new URL(server.url).origin;
let browser;
let status = 0;
try {
  // --expose-gc: the memory bench collects garbage before each reading (the live heap, not
  // what the collector has not got to yet)
  browser = await launchChromium(['--enable-precise-memory-info', '--js-flags=--expose-gc']);
  const browserPid = process.pid; // Chromium is a child of this process, its renderers grandchildren
  console.log(JSON.stringify({ case: 'browser', version: browser.version() }));

  const open = async () => {
    const context = await browser.newContext();
    await context.route(`${origin}/bench-data/**`, async (route) => {
      const name = decodeURIComponent(new URL(route.request().url()).pathname.slice('/bench-data/'.length));
      const file = path.join(dataDir, path.basename(name));
      if (!existsSync(file)) return route.fulfill({ status: 404, body: `no ${name}\n` });
      return route.fulfill({ status: 200, contentType: 'text/csv; charset=utf-8', body: await readFile(file) });
    });
    const page = await context.newPage();
    const problems = [];
    page.on('console', (m) => { if (m.type() === 'error') problems.push(m.text()); });
    page.on('pageerror', (e) => problems.push(e.message));
    await page.goto(`${origin}/bench.html`);
    await page.waitForSelector('body[data-ready="true"]', { timeout: 30000 });
    return { context, page, problems };
  };

  // Memory first, each route in a fresh page: the largest attitudes file, read + full fit.
  const largest = [...sizes].reverse().find(([label, fa]) => label !== 'paper' && existsSync(path.join(dataDir, fa)));
  for (const route of largest && !pageOnly ? ['store', 'columns'] : []) {
    const before = renderers(browserPid);
    const { context, page, problems } = await open();
    const base = renderers(browserPid);
    const m = await page.evaluate((a) => window.fluxcalBench.memory(a), { fa: largest[1], route });
    const after = renderers(browserPid);
    let growth = 0, rss = 0;
    for (const [pid, hwm] of Object.entries(after)) {
      const g = hwm - (base[pid] ?? before[pid] ?? 0);
      if (g > growth) { growth = g; rss = hwm; }
    }
    const heapPeak = Math.max(...m.points.map((p) => p.heap));
    const wasmPeak = Math.max(...m.points.map((p) => p.wasm));
    console.log(JSON.stringify({
      case: 'memory', route, n: m.n, label: largest[0], parseSeconds: m.parseSeconds, fitSeconds: m.fitSeconds,
      jsHeapPeakBytes: heapPeak, jsHeapStartBytes: m.points[0].heap, wasmMemoryBytes: wasmPeak,
      rendererPeakRssBytes: rss, rendererPeakRssGrowthBytes: growth, points: m.points,
    }));
    await context.close();
    if (problems.length) throw new Error(`page errors: ${problems.join('; ')}`);
  }

  for (const [label, fa, ft] of pageOnly ? [] : sizes) {
    if (!existsSync(path.join(dataDir, fa)) || !existsSync(path.join(dataDir, ft))) {
      console.error(`bench.mjs: skipping ${label}: ${fa} or ${ft} missing in ${dataDir}`);
      continue;
    }
    const n = label === 'paper' ? 20 : Number(label);
    const runs = fixedRuns || (n >= 1e6 ? 5 : n >= 1e5 ? 7 : 15);
    const { context, page, problems } = await open();
    page.setDefaultTimeout(T);
    const rows = await page.evaluate((a) => window.fluxcalBench.size(a), { label, fa, ft, runs });
    for (const r of rows) console.log(JSON.stringify(r));
    await context.close();
    if (problems.length) throw new Error(`page errors: ${problems.join('; ')}`);
  }
  // The largest size by the page's route (issue 25): the wasm API as the worker calls it, and
  // the page itself, from choosing the file to the result shown.
  const [label, fa, ft] = sizes[sizes.length - 1];
  if (label !== 'paper' && existsSync(path.join(dataDir, fa)) && existsSync(path.join(dataDir, ft))) {
    const runs = fixedRuns || 5;
    {
      const { context, page, problems } = await open();
      page.setDefaultTimeout(T);
      for (const r of await page.evaluate((a) => window.fluxcalBench.pageRoute(a), { fa, ft, runs })) console.log(JSON.stringify({ ...r, label }));
      await context.close();
      if (problems.length) throw new Error(`page errors: ${problems.join('; ')}`);
    }
    const e2e = [];
    let requests = null;
    for (let i = 0; i < Math.min(runs, 3); i++) {
      const context = await browser.newContext();
      const page = await context.newPage();
      page.setDefaultTimeout(T);
      const wasmRequests = [];
      context.on('request', (r) => { if (/\.wasm$/.test(new URL(r.url()).pathname) && !r.serviceWorker()) wasmRequests.push(r.url()); });
      await page.goto(`${origin}/`);
      await page.waitForSelector('body[data-ready="true"]', { timeout: 60000 });
      // a user's two seconds to choose the file (the worker's warm-up, worker.js warmUp, runs then)
      await page.waitForTimeout(PAGE_CHOOSE_MS);
      await page.selectOption('#ortho-model', 'full');
      const t0 = Date.now();
      await page.setInputFiles('[data-testid="ortho-file"]', path.join(dataDir, fa));
      await page.waitForFunction((n) => new RegExp(`${n} samples`).test(document.querySelector('[data-testid="ortho-source"]').textContent), label, { timeout: T, polling: 10 });
      const readMs = Date.now() - t0;
      const t1 = Date.now();
      await page.click('[data-testid="run"]');
      await page.waitForFunction(() => /\d/.test(document.querySelector('[data-testid="result-alpha"]')?.textContent || ''), null, { timeout: T, polling: 10 });
      const fitMs = Date.now() - t1;
      // the page's own marks of a fit's phases (app.js run): the worker's calibrate and the
      // result's transfer, keeping it in the history, the results drawn (until the charts' tasks)
      const marks = await page.evaluate(() => {
        const at = (n) => performance.getEntriesByName(`fluxcal:${n}`).at(-1)?.startTime;
        const d = (a, b) => (at(a) != null && at(b) != null ? Math.round(at(b) - at(a)) : null);
        return { calibrateMs: d('fit-start', 'fit-calibrated'), historyMs: d('fit-calibrated', 'fit-kept'), renderMs: d('fit-kept', 'fit-shown') };
      });
      e2e.push({ readMs, fitMs, ms: readMs + fitMs, ...marks });
      requests = wasmRequests.length;
      await context.close();
    }
    e2e.sort((a, b) => a.ms - b.ms);
    const m = e2e[e2e.length >> 1];
    console.log(JSON.stringify({ case: 'page_e2e', label, n: Number(label), seconds: m.ms / 1000, readSeconds: m.readMs / 1000, fitSeconds: m.fitMs / 1000, calibrateMs: m.calibrateMs, historyMs: m.historyMs, renderMs: m.renderMs, runs: e2e.length, wasmRequests: requests }));
  }
} catch (e) {
  console.error(`bench.mjs: ${e.stack || e}`);
  status = 1;
} finally {
  if (browser) await browser.close();
  server.proc.kill();
}
process.exit(status);
