// End-to-end tests of the field page in headless Chromium (playwright-core, no bundled browser).
//
//   npm test            (= node tests/page/run.mjs)
//
// Starts scripts/serve.mjs on a free port, drives www/ and dist/fluxcal.html, and fails a test on
// any console.error, pageerror or request that leaves the page. Screenshots go to
// target/page-artifacts/. Prints "N passed, N failed" last; exits 1 on any failure.
// CHROMIUM=/path/to/chromium overrides /usr/bin/chromium. `node tests/page/run.mjs WORD…` runs only
// the tests whose names contain one of the words.
//
// Besides the tests below, it runs tests/page/large.mjs (a 10⁶-sample file, a file over the size
// cap), tests/page/serial.mjs (a fake port at 10 000 lines/s and its faults) and
// tests/page/bad-inputs.mjs (tests/corpus/bad/cases.tsv through the file inputs) and
// tests/page/offline.mjs (the service worker and the manifest: the page with no network and no
// server after one visit) and tests/page/guided.mjs (coverage hint, readiness gate, planner,
// history, certificate) and tests/page/field.mjs (a field session: model auto, drift, outliers, a
// reference series, temperature terms, the site check), each given the helpers here.
import { startServer, launchChromium, nodePkg, revealControls } from './harness.mjs';
import { execFileSync } from 'node:child_process';
import http from 'node:http';
import zlib from 'node:zlib';
import { readFile, writeFile, mkdir, readdir } from 'node:fs/promises';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import assert from 'node:assert/strict';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const art = path.join(root, 'target', 'page-artifacts');
const data = (f) => path.join(root, 'data', f);
await mkdir(art, { recursive: true });

const PAPER = { alpha: 0.5974, beta: -0.7875, gamma: -0.1035, theta: 0.3128, phi: -0.0937 };
const TOL = 0.001;
const T = 20000; // ms for any wait

// ------------------------------------------------------------------ tiny runner

let passed = 0, failed = 0;
const only = process.argv.slice(2);
async function test(name, fn) {
  if (only.length && !only.some((o) => name.includes(o))) return;
  const t0 = Date.now();
  try {
    await fn();
    passed++;
    console.log(`ok   ${name} (${Date.now() - t0} ms)`);
  } catch (e) {
    failed++;
    console.log(`FAIL ${name} (${Date.now() - t0} ms)\n     ${String(e && e.stack || e).split('\n').slice(0, 6).join('\n     ')}`);
  }
}

// ------------------------------------------------------------------ server and browser


const server = await startServer(root);
const origin = new URL(server.url).origin;
const browser = await launchChromium();

const localUrl = (u) => u.startsWith(origin + '/') || u.startsWith('file:') || u.startsWith('data:') || u.startsWith('blob:');

/** A fresh context and page that record every problem the tests must fail on. */
async function open(url = server.url, { viewport = { width: 1366, height: 768 }, init = null, initArg = undefined, longtasks = false, before = null } = {}) {
  const context = await browser.newContext({ viewport, acceptDownloads: true, ...(before ? { serviceWorkers: 'block' } : {}) });
  if (before) await before(context); // routes set before the page (and its worker) load
  if (init) await context.addInitScript(init, initArg);
  if (longtasks) await context.addInitScript(watchMainThread);
  const page = revealControls(await context.newPage());
  const problems = [];
  const requests = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console.error: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  page.on('worker', (w) => w.on('console', (m) => { if (m.type() === 'error') problems.push(`worker console.error: ${m.text()}`); }));
  const pageRequests = []; // the page's and its workers' (not the service worker's precache)
  context.on('request', (r) => {
    requests.push(r.url());
    if (!r.serviceWorker()) pageRequests.push(r.url());
    if (!localUrl(r.url())) problems.push(`request that leaves the page: ${r.url()}`);
  });
  await page.goto(url);
  await page.waitForSelector('body[data-ready="true"]', { timeout: T });
  return {
    page, context, requests, pageRequests, problems,
    async close() {
      await context.close();
      assert.deepEqual(problems, [], 'console errors, page errors or outside requests');
    },
  };
}

/**
 * Init script: records main-thread long tasks (PerformanceObserver 'longtask', tasks over 50 ms)
 * and the longest gap of a 10 ms interval timer (an upper bound on every task, long or not).
 * window.__main.reset() starts a new measurement; window.__main.report() returns it.
 */
function watchMainThread() {
  const m = { longtasks: [], maxGap: 0, last: performance.now() };
  m.reset = () => { m.longtasks = []; m.maxGap = 0; m.last = performance.now(); };
  m.report = () => ({ longest: Math.max(0, ...m.longtasks), count: m.longtasks.length, maxGap: m.maxGap });
  window.__main = m;
  try {
    new PerformanceObserver((list) => { for (const e of list.getEntries()) m.longtasks.push(e.duration); }).observe({ type: 'longtask', buffered: true });
  } catch { /* no longtask timing: the timer gap still tells */ }
  setInterval(() => { const now = performance.now(); m.maxGap = Math.max(m.maxGap, now - m.last - 10); m.last = now; }, 10);
}

const text = (page, testid) => page.locator(`[data-testid="${testid}"]`).first().textContent();

async function waitResults(page) {
  await page.waitForFunction(() => {
    const a = document.querySelector('[data-testid="result-alpha"]');
    const e = document.querySelector('[data-testid="error"]');
    const done = /^done in/.test(document.querySelector('[data-testid="run-status"]').textContent); // charts drawn
    return (a && /\d/.test(a.textContent) && done) || (e && !e.hidden);
  }, null, { timeout: T });
  const err = await page.locator('[data-testid="error"]').evaluate((e) => (e.hidden ? '' : e.textContent));
  assert.equal(err, '', 'an error was shown');
}

/** The paper's figures are those of its angles model: the page's default model is auto (held-out error). */
const anglesModel = (page) => page.selectOption('[data-testid="ortho-model"]', 'angles');

async function readFigures(page) {
  const out = {};
  for (const k of Object.keys(PAPER)) {
    const s = (await text(page, `result-${k}`)).trim();
    assert.match(s, /^-?\d+\.\d+$/, `result-${k} is a plain number, got "${s}"`);
    out[k] = Number(s);
  }
  return out;
}

function assertPaper(fig, label = '') {
  for (const [k, want] of Object.entries(PAPER)) {
    assert.ok(Math.abs(fig[k] - want) <= TOL, `${label}${k}: ${fig[k]} is not ${want} ± ${TOL}`);
  }
}

async function waitError(page) {
  await page.waitForSelector('[data-testid="error"]:not([hidden])', { timeout: T });
  return text(page, 'error');
}

async function shot(page, name, fullPage = true) {
  const file = path.join(art, name);
  await page.screenshot({ path: file, fullPage });
  return file;
}

async function downloadText(page, testid) {
  const [dl] = await Promise.all([page.waitForEvent('download', { timeout: T }), page.click(`[data-testid="${testid}"]`)]);
  const file = path.join(art, `download-${dl.suggestedFilename()}`);
  await dl.saveAs(file);
  return { name: dl.suggestedFilename(), text: await readFile(file, 'utf8'), file };
}

// Table 1 as the lines a sensor would send: "x,y,z\n".
const table1Rows = (await readFile(data('paper_table1.csv'), 'utf8')).split('\n')
  .filter((l) => /^\d/.test(l)).map((l) => l.split(',').slice(1).map(Number));

// ------------------------------------------------------------------ tests

await test('serve.mjs: www/ at /, pkg/ at /pkg/, 404 outside, CSP header', async () => {
  const r = await fetch(server.url);
  assert.equal(r.status, 200);
  assert.match(r.headers.get('content-security-policy'), /script-src 'self' 'wasm-unsafe-eval'/);
  const w = await fetch(`${origin}/pkg/fluxcal_bg.wasm`);
  assert.equal(w.headers.get('content-type'), 'application/wasm');
  assert.equal((await fetch(`${origin}/pkg/../../Cargo.toml`)).status, 404);
  assert.equal((await fetch(`${origin}/%2e%2e/Cargo.toml`)).status, 404);
});

/** A request with exactly these headers (fetch would add its own Accept-Encoding and decode): { status, headers, body }. */
function rawRequest(url, headers = {}, method = 'GET') {
  return new Promise((resolve, reject) => {
    const req = http.request(url, { method, headers }, (res) => {
      const chunks = [];
      res.on('data', (c) => chunks.push(c));
      res.on('end', () => resolve({ status: res.statusCode, headers: res.headers, body: Buffer.concat(chunks) }));
      res.on('error', reject);
    });
    req.on('error', reject);
    req.end();
  });
}

await test('serve.mjs: br or gzip as asked (the exact bytes), ETag and Last-Modified, 304 when unchanged, HEAD', async () => {
  const files = [['/', 'www/index.html'], ['/app.js', 'www/app.js'], ['/style.css', 'www/style.css'],
    ['/vendor/uplot/uPlot.esm.min.js', 'www/vendor/uplot/uPlot.esm.min.js'], ['/pkg/fluxcal_bg.wasm', 'pkg/fluxcal_bg.wasm']];
  for (const [url, file] of files) {
    const bytes = await readFile(path.join(root, file));
    const tags = new Set();
    for (const [ae, coding, decode] of [
      ['gzip, deflate, br', 'br', zlib.brotliDecompressSync], ['gzip;q=1, br;q=0.5', 'gzip', zlib.gunzipSync],
      ['gzip', 'gzip', zlib.gunzipSync], ['identity', undefined, (b) => b], [undefined, undefined, (b) => b],
    ]) {
      const r = await rawRequest(origin + url, ae === undefined ? {} : { 'Accept-Encoding': ae });
      const what = `${url} with Accept-Encoding ${ae}`;
      assert.equal(r.status, 200, what);
      assert.equal(r.headers['content-encoding'], coding, what);
      assert.equal(r.headers.vary, 'Accept-Encoding', what);
      assert.equal(Number(r.headers['content-length']), r.body.length, `${what}: Content-Length`);
      assert.ok(decode(r.body).equals(bytes), `${what}: the body is not the file's bytes`);
      if (coding) assert.ok(r.body.length < bytes.length, `${what}: ${r.body.length} B compressed of ${bytes.length}`);
      const etag = r.headers.etag;
      assert.match(etag ?? '', /^"[^"]+"$/, `${what}: a strong ETag`);
      tags.add(etag);
      assert.ok(!Number.isNaN(Date.parse(r.headers['last-modified'])), `${what}: Last-Modified`);
      assert.equal(r.headers['cache-control'], 'no-cache', what);
      // the same request again, with the validator it got: 304, no body, the same ETag
      const again = await rawRequest(origin + url, { ...(ae === undefined ? {} : { 'Accept-Encoding': ae }), 'If-None-Match': etag });
      assert.equal(again.status, 304, `${what}: If-None-Match ${etag}`);
      assert.equal(again.body.length, 0, `${what}: a 304 with a body`);
      assert.equal(again.headers.etag, etag, what);
      // a HEAD: the GET's headers, no body
      const head = await rawRequest(origin + url, ae === undefined ? {} : { 'Accept-Encoding': ae }, 'HEAD');
      assert.equal(head.status, 200, `HEAD ${what}`);
      assert.equal(head.headers['content-length'], r.headers['content-length'], `HEAD ${what}`);
      assert.equal(head.headers.etag, etag, `HEAD ${what}`);
      assert.equal(head.body.length, 0, `HEAD ${what}`);
    }
    assert.equal(tags.size, 3, `${url}: one ETag per body (br, gzip, identity): ${[...tags]}`);
    // another body's ETag, or a changed file's, is not a match
    const other = await rawRequest(origin + url, { 'Accept-Encoding': 'gzip', 'If-None-Match': '"not-this-one"' });
    assert.equal(other.status, 200, `${url}: If-None-Match of another ETag`);
    // If-Modified-Since when there is no If-None-Match
    const { headers: h } = await rawRequest(origin + url, {}, 'HEAD');
    assert.equal((await rawRequest(origin + url, { 'If-Modified-Since': h['last-modified'] })).status, 304, `${url}: If-Modified-Since`);
    const before = new Date(Date.parse(h['last-modified']) - 1000).toUTCString();
    assert.equal((await rawRequest(origin + url, { 'If-Modified-Since': before })).status, 200, `${url}: If-Modified-Since a second before`);
    assert.equal((await rawRequest(origin + url, { 'If-Modified-Since': h['last-modified'], 'If-None-Match': '"x"' })).status, 200,
      `${url}: If-None-Match decides over If-Modified-Since`);
  }
  // the wasm compressed is still application/wasm, and the browser compiles it streaming
  const w = await rawRequest(`${origin}/pkg/fluxcal_bg.wasm`, { 'Accept-Encoding': 'br' }, 'HEAD');
  assert.equal(w.headers['content-type'], 'application/wasm');
  const s = await open();
  const compiled = await s.page.evaluate(async () => {
    const m = await WebAssembly.compileStreaming(fetch('/pkg/fluxcal_bg.wasm'));
    return WebAssembly.Module.exports(m).length;
  });
  assert.ok(compiled > 10, `compileStreaming of the served wasm: ${compiled} exports`);
  // a path that is not one (it once threw in the server and stopped it): a 404, and the server goes on
  for (const odd of ['//', '//example.com/index.html', '/%', '/a//b']) {
    assert.equal((await rawRequest(origin + odd)).status, 404, `GET ${odd}`);
  }
  assert.equal((await rawRequest(server.url)).status, 200, 'the server still answers');
  const png = await rawRequest(`${origin}/icon-192.png`, { 'Accept-Encoding': 'br, gzip' });
  assert.equal(png.headers['content-encoding'], undefined, 'a PNG is sent as it is');
  await s.close();
});

await test("example: one click shows the paper's figures (fits in a worker)", async () => {
  const s = await open();
  assert.equal(await s.page.locator('[data-testid="engine"]').getAttribute('data-mode'), 'worker');
  await s.page.click('[data-testid="load-example"]');
  await waitResults(s.page);
  assertPaper(await readFigures(s.page));
  // one download of the engine for the page and its worker (one compiled Module, posted)
  const wasmRequests = s.pageRequests.filter((u) => /fluxcal_bg\.wasm$/.test(u));
  assert.equal(wasmRequests.length, 1, `the wasm was requested ${wasmRequests.length} times: ${wasmRequests.join(', ')}`);
  console.log(`     the engine: ${wasmRequests.length} wasm request for the page and its worker`);
  for (const id of ['chart-magnitude', 'chart-trace', 'chart-params', 'chart-bz', 'chart-components', 'chart-histogram']) {
    assert.ok(await s.page.locator(`[data-testid="${id}"] canvas`).count() > 0, `${id} drew nothing`);
  }
  // both methods are in the trace chart, and the σ cells are filled
  assert.match(await s.page.locator('[data-testid="chart-trace"]').textContent(), /gradient search/);
  assert.match(await text(s.page, 'result-alpha-sd'), /^0\.0\d+/);
  assert.match(await text(s.page, 'warnings'), /full model/);
  await shot(s.page, '01-example-1366x768-full.png');
  await shot(s.page, '01-example-1366x768-viewport.png', false);
  await s.page.locator('#results').scrollIntoViewIfNeeded();
  await shot(s.page, '01-example-1366x768-results.png', false);
  await s.close();
});

/** A chart's legend values (uPlot's .u-legend .u-value cells), its series' labels with them. */
const legendOf = (page, testid) => page.locator(`[data-testid="${testid}"] .u-legend tr`).evaluateAll((trs) => trs.map((tr) => ({
  label: (tr.querySelector('.u-label') || {}).textContent, value: (tr.querySelector('.u-value') || {}).textContent,
})));

await test("example: every chart states its numbers in its caption (the results table's figures, the paper's), and its legend shows the last point without hover", async () => {
  const s = await open();
  const { page } = s;
  await page.click('[data-testid="load-example"]');
  await waitResults(page);
  const numbers = (id) => text(page, `${id}-numbers`);
  const charts = ['chart-magnitude', 'chart-trace', 'chart-params', 'chart-bz', 'chart-components', 'chart-histogram', 'history-chart'];
  // every legend shows a value for every series, without a pointer over the chart
  for (const id of charts) {
    const legend = await legendOf(page, id);
    assert.ok(legend.length >= 2, `${id}: a legend`);
    for (const l of legend) assert.ok(l.value && l.value !== '--', `${id}: "${l.label}" shows "${l.value}"`);
  }
  const cells = async (testid) => (await page.locator(`[data-testid="${testid}"] td`).allTextContents()).slice(1);
  // Fig. 2: the spreads table's |B| cells, which are the paper's (angles model)
  const [bs, as, bp, ap] = await cells('spread-ortho');
  const mag = await numbers('chart-magnitude');
  assert.equal(mag, `|B| std ${bs} before, ${as} after; peak to peak ${bp.replace(/ nT$/, '')} → ${ap}`);
  assert.equal(mag, '|B| std 269.8 nT before, 37.5 nT after; peak to peak 807.6 → 127.8 nT');
  // Fig. 4: the table's Bz cells (124.9 nT before, as the paper's; after, fluxcal's tilt angles)
  const [zbs, zas, zbp, zap] = await cells('spread-tilt');
  const bz = await numbers('chart-bz');
  assert.equal(bz, `Bz std ${zbs} before, ${zas} after; peak to peak ${zbp.replace(/ nT$/, '')} → ${zap}`);
  assert.match(bz, /^Bz std 124\.9 nT before, 0\.7 nT after; peak to peak 389\.0 → 3\.0 nT$/);
  // Fig. 3: each method's iterations (the fit-info line's for the main one) and its objective first → last
  const info = await page.locator('#fit-info').textContent();
  const iterations = /step 1: Levenberg–Marquardt, 20 samples, (\d+) iterations/.exec(info)[1];
  const trace = await numbers('chart-trace');
  assert.match(trace, new RegExp(`^Levenberg–Marquardt: ${iterations} iterations, objective [\\d.e+]+ → [\\d.e+]+ nT²; paper's gradient search: \\d+ iterations, objective [\\d.e+]+ → [\\d.e+]+ nT²$`));
  // the objective is the variance of |B| (the paper's eq. 3): its last value is the after std squared
  const lastObjective = Number(/→ ([\d.e+]+) nT²/.exec(trace)[1]);
  assert.ok(Math.abs(lastObjective - parseFloat(as) ** 2) / lastObjective < 0.01, `last objective ${lastObjective}, std after ${as}`);
  // the parameters' last iteration: the fitted angles
  const params = await numbers('chart-params');
  const last = (name) => Number(new RegExp(`^Levenberg–Marquardt, iteration ${iterations}: .*${name} -?[\\d.]+ → (-?[\\d.]+)°`).exec(params)[1]);
  for (const [name, key] of [['α', 'alpha'], ['β', 'beta'], ['γ', 'gamma']]) {
    assert.ok(Math.abs(last(name) - PAPER[key]) <= TOL, `${name} ${last(name)} in "${params}"`);
  }
  // the residuals: the steps' sample counts and after std, as the table's
  const hist = await numbers('chart-histogram');
  assert.match(hist, new RegExp(`^step 1: 20 residuals, mean ≈ -?\\d+\\.\\d nT \\(of the bins\\), std ${as}; step 2: 30 residuals, mean ≈ -?\\d+\\.\\d nT \\(of the bins\\), std ${zas}; bins of [\\d.]+ nT$`));
  // the components of step 2 (both corrections): its 30 samples
  assert.match(await numbers('chart-components'), /^30 samples; corrected Bx -?\d+\.\d to -?\d+\.\d, By -?\d+\.\d to -?\d+\.\d, Bz -?\d+\.\d to -?\d+\.\d nT$/);
  // the history's chart: its one fit, with the list's date and angles
  const row = await page.locator('[data-testid="history-entry"]').first().locator('td').allTextContents();
  assert.equal(await numbers('history-chart'), `1 fit, ${row[1]}: α ${row[4]}°, β ${row[5]}°, γ ${row[6]}°, θ ${row[7]}°, φ ${row[8]}°`);
  // the caption's title stays its first part
  assert.match(await page.locator('[data-testid="chart-magnitude-numbers"]').evaluate((n) => n.parentElement.textContent), /^\|B\| before and after the orthogonality correction \(Fig\. 2\)/);
  console.log(`     magnitude: "${mag}"\n     bz: "${bz}"\n     trace: "${trace}"\n     histogram: "${hist}"`);
  // the legend follows the pointer, and goes back to the last point when it leaves
  await page.locator('[data-testid="chart-magnitude"]').scrollIntoViewIfNeeded();
  const box = await page.locator('[data-testid="chart-magnitude"] .u-over').boundingBox();
  const atEnd = await legendOf(page, 'chart-magnitude');
  await page.mouse.move(box.x + 2, box.y + box.height / 2);
  await page.waitForFunction(() => document.querySelector('[data-testid="chart-magnitude"] .u-legend .u-value').textContent === '1', null, { timeout: T });
  const hovered = await legendOf(page, 'chart-magnitude');
  assert.ok(hovered.every((l) => l.value && l.value !== '--'), JSON.stringify(hovered));
  assert.notDeepEqual(hovered, atEnd);
  await page.mouse.move(box.x + box.width / 2, box.y - 40);
  await page.waitForFunction(() => document.querySelector('[data-testid="chart-magnitude"] .u-legend .u-value').textContent === '20', null, { timeout: T });
  assert.deepEqual(await legendOf(page, 'chart-magnitude'), atEnd);
  await page.locator('#charts').scrollIntoViewIfNeeded();
  await shot(page, '01-example-charts-numbers-1366.png', false);
  await page.setViewportSize({ width: 390, height: 844 });
  await page.locator('[data-testid="chart-magnitude"]').scrollIntoViewIfNeeded();
  await shot(page, '01-example-charts-numbers-390.png', false);
  await s.close();
});

/** An init script: window.__fitWorkers, the fit workers the page made (not the hash worker). */
function trackWorkers() {
  window.__fitWorkers = [];
  const W = window.Worker;
  window.Worker = class extends W {
    constructor(...a) {
      super(...a);
      if (!(a[1] && a[1].name === 'fluxcal-hash')) window.__fitWorkers.push(this);
    }
  };
}

await test('a fit worker that stops: the fit fails in words, a new worker takes over, the next fit works', async () => {
  const s = await open(undefined, { init: trackWorkers });
  await s.page.click('[data-testid="load-example"]');
  await waitResults(s.page);
  // the watchdog's patience while a fit is pending, shortened for the test (60 s by default)
  await s.page.evaluate(async () => { (await import('./state.js')).page.engine.busySilentMs = 3000; });
  // the worker goes (as if it had crashed), then a fit is asked of it
  await s.page.evaluate(() => window.__fitWorkers[window.__fitWorkers.length - 1].terminate());
  await s.page.click('[data-testid="run"]');
  await s.page.waitForSelector('[data-testid="error"]:not([hidden])', { timeout: 20000 });
  await s.page.waitForFunction(() => window.__fitWorkers.length === 2, null, { timeout: 20000 });
  await s.page.waitForFunction(() => /load them again/.test(document.querySelector('[data-testid="error"]').textContent), null, { timeout: 20000 });
  const said = await text(s.page, 'error');
  console.log(`     ${said}`);
  assert.match(said, /^The background worker stopped \(it did not answer for 3 s\) and a new one was started\. Samples loaded into step 1 or step 2 were in the stopped worker: load them again\./);
  // the new worker fits the example again
  await s.page.click('#error-close');
  await s.page.click('[data-testid="load-example"]');
  await waitResults(s.page);
  assertPaper(await readFigures(s.page));
  await s.close();
});

await test('tablet (820×1180): one column, nothing wider than the screen', async () => {
  const s = await open(server.url, { viewport: { width: 820, height: 1180 } });
  await s.page.click('[data-testid="load-example"]');
  await waitResults(s.page);
  const over = await s.page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
  assert.ok(over <= 0, `the page is ${over}px wider than the viewport`);
  await shot(s.page, '02-tablet-820x1180.png');
  for (const [id, name] of [['step-ortho', 'steps'], ['results', 'results'], ['charts', 'charts']]) {
    await s.page.locator(`#${id}`).evaluate((e) => e.scrollIntoView());
    await shot(s.page, `02-tablet-820x1180-${name}.png`, false);
  }
  await s.close();
});

await test('files: paper_table1.csv and paper_table2.csv through the pickers', async () => {
  const s = await open();
  await s.page.setInputFiles('[data-testid="ortho-file"]', data('paper_table1.csv'));
  await s.page.waitForFunction(() => /20 samples/.test(document.querySelector('[data-testid="ortho-source"]').textContent), null, { timeout: T });
  assert.match(await text(s.page, 'ortho-detected'), /bx, by, bz · units nT/);
  assert.equal(await s.page.locator('[data-testid="ortho-preview-table"] tr').count(), 6);
  await s.page.setInputFiles('[data-testid="tilt-file"]', data('paper_table2.csv'));
  await s.page.waitForFunction(() => /30 samples/.test(document.querySelector('[data-testid="tilt-source"]').textContent), null, { timeout: T });
  await anglesModel(s.page);
  await s.page.click('[data-testid="run"]');
  await waitResults(s.page);
  assertPaper(await readFigures(s.page));
  await s.close();
});

await test('files: a browser without BYOB stream readers reads a file by File.slice, to the same samples and fit', async () => {
  // 9 MB: lines cut at the 4 MiB chunks' seams either way
  const file = path.join(art, 'slices.csv');
  const rows = ['bx,by,bz'];
  const pkg = await nodePkg();
  const sim = pkg.simulate({ samples: 300000, seed: 11, orthogonality: { alphaDeg: 0.4, betaDeg: -0.3, gammaDeg: 0.2 } });
  for (let i = 0; i < sim.x.length; i++) rows.push(`${sim.x[i].toFixed(3)},${sim.y[i].toFixed(3)},${sim.z[i].toFixed(3)}`);
  await writeFile(file, rows.join('\n') + '\n');
  const fitted = async (s) => {
    await s.page.setInputFiles('[data-testid="ortho-file"]', file);
    await s.page.waitForFunction(() => /300000 samples/.test(document.querySelector('[data-testid="ortho-source"]').textContent), null, { timeout: 60000 });
    await anglesModel(s.page);
    await s.page.click('[data-testid="run"]');
    await waitResults(s.page);
    return [await text(s.page, 'ortho-source'), await text(s.page, 'result-alpha'), await text(s.page, 'result-beta'), await text(s.page, 'result-gamma')];
  };
  let served = 0;
  const withoutByob = await open(undefined, {
    before: (context) => context.route('**/worker.js', async (route) => {
      const res = await route.fetch();
      served++;
      // a File without stream(): the worker's fileBytes takes File.slice
      await route.fulfill({ response: res, body: `Blob.prototype.stream = undefined;\n${await res.text()}` });
    }),
  });
  const a = await fitted(withoutByob);
  assert.ok(served >= 1, 'the worker without stream() was served');
  await withoutByob.close();
  const withByob = await open();
  const b = await fitted(withByob);
  await withByob.close();
  assert.deepEqual(a, b);
  assert.ok(Math.abs(Number(a[1]) - 0.4) < 0.01, `alpha ${a[1]}`);
});

await test('files: a µT file with a bad line; units and columns can be changed', async () => {
  const lines = ['t,Bx [uT],By [uT],Bz [uT]'];
  table1Rows.forEach(([x, y, z], i) => {
    lines.push(`${i * 0.5},${x / 1000},${y / 1000},${z / 1000}`);
    if (i === 4) lines.push('2.2,oops,1,2');
  });
  const file = path.join(art, 'table1_uT.csv');
  await writeFile(file, lines.join('\n') + '\n');
  const s = await open();
  await s.page.setInputFiles('[data-testid="ortho-file"]', file);
  await s.page.waitForFunction(() => /20 samples, 1 lines rejected/.test(document.querySelector('[data-testid="ortho-source"]').textContent), null, { timeout: T });
  assert.match(await text(s.page, 'ortho-detected'), /Bx \[uT\], By \[uT\], Bz \[uT\] · units uT/);
  assert.match(await text(s.page, 'ortho-rejected'), /line 7: .*"oops"/);
  // µT read as nT: the preview shows 1000× smaller values (column 1 is the line, 2 the time "t")
  assert.match(await text(s.page, 'ortho-detected'), /time: t · temperature: none/);
  const firstX = () => s.page.locator('[data-testid="ortho-preview-table"] tr').nth(1).locator('td').nth(2).textContent();
  assert.equal(Number(await firstX()), -21080);
  await s.page.selectOption('[data-testid="ortho-units"]', 'nT');
  await s.page.waitForFunction(() => /units nT/.test(document.querySelector('[data-testid="ortho-detected"]')?.textContent), null, { timeout: T });
  assert.equal(Number(await firstX()), -21.08);
  await s.page.selectOption('[data-testid="ortho-units"]', 'uT');
  await s.page.waitForFunction(() => /units uT/.test(document.querySelector('[data-testid="ortho-detected"]')?.textContent), null, { timeout: T });
  // an explicit column by number: column 2 is Bx
  await s.page.fill('[data-testid="ortho-col-x"]', '2');
  await s.page.click('[data-testid="ortho-reparse"]');
  await s.page.waitForFunction(() => /^Columns x, y, z: Bx \[uT\]/.test(document.querySelector('[data-testid="ortho-detected"]')?.textContent), null, { timeout: T });
  await s.page.setInputFiles('[data-testid="tilt-file"]', data('paper_table2.csv'));
  await s.page.waitForFunction(() => /30 samples/.test(document.querySelector('[data-testid="tilt-source"]').textContent), null, { timeout: T });
  await anglesModel(s.page);
  await s.page.click('[data-testid="run"]');
  await waitResults(s.page);
  assertPaper(await readFigures(s.page), 'µT file: ');
  await shot(s.page, '03-upload-uT.png');
  await s.close();
});

await test('errors: a header-only file, an unknown column, a refused tilt run', async () => {
  const s = await open();
  const headerOnly = path.join(art, 'header_only.csv');
  await writeFile(headerOnly, 'sample,bx,by,bz\n');
  await s.page.setInputFiles('[data-testid="ortho-file"]', headerOnly);
  assert.match(await waitError(s.page), /header_only\.csv: the file has a header but no data rows/);
  await shot(s.page, '04-error-header-only.png', false);
  // a column that is not there: the file stays, the reason is shown, another column can be tried
  await s.page.setInputFiles('[data-testid="ortho-file"]', data('paper_table1.csv'));
  await s.page.waitForFunction(() => document.querySelector('[data-testid="error"]').hidden, null, { timeout: T });
  await s.page.fill('[data-testid="ortho-col-x"]', 'nope');
  await s.page.click('[data-testid="ortho-reparse"]');
  assert.match(await waitError(s.page), /there is no column "nope": the header has 4 columns/);
  assert.ok(await s.page.locator('[data-testid="run"]').isDisabled(), 'run is enabled without samples');
  await s.page.fill('[data-testid="ortho-col-x"]', 'bx');
  await s.page.click('[data-testid="ortho-reparse"]');
  await s.page.waitForFunction(() => document.querySelector('[data-testid="error"]').hidden, null, { timeout: T });
  // table 1 as a level turn: the core refuses it, the page says why
  await s.page.setInputFiles('[data-testid="ortho-file"]', data('paper_table1.csv'));
  await s.page.waitForFunction(() => document.querySelector('[data-testid="error"]').hidden, null, { timeout: T });
  await s.page.setInputFiles('[data-testid="tilt-file"]', data('paper_table1.csv'));
  await s.page.waitForFunction(() => /20 samples/.test(document.querySelector('[data-testid="tilt-source"]').textContent), null, { timeout: T });
  await s.page.click('[data-testid="run"]');
  assert.match(await waitError(s.page), /tilt step: the tilt run is not a rotation about Z/);
  await s.close();
});

await test('the full model with a reference field: gains and offsets with their σ', async () => {
  const s = await open();
  await s.page.setInputFiles('[data-testid="ortho-file"]', data('paper_table1.csv'));
  await s.page.waitForFunction(() => /20 samples/.test(document.querySelector('[data-testid="ortho-source"]').textContent), null, { timeout: T });
  await s.page.selectOption('[data-testid="ortho-model"]', 'full');
  await s.page.fill('[data-testid="ortho-ref"]', '49240');
  await s.page.click('[data-testid="run"]');
  await waitResults(s.page);
  // (each value rounded to its u, GUM 7.2.6: an offset with u ≥ 10 nT has no decimals)
  for (const id of ['kx', 'ky', 'kz', 'ox', 'oy', 'oz']) assert.match(await text(s.page, `result-${id}`), /^-?\d+(\.\d+)?$/, id);
  assert.match(await text(s.page, 'result-theta'), /^—$/);
  assert.match(await text(s.page, 'warnings'), /strongly correlated/);
  await s.close();
});

await test('paste and drag-and-drop of a file into the step boxes', async () => {
  const s = await open();
  const t1 = await readFile(data('paper_table1.csv'), 'utf8');
  const t2 = await readFile(data('paper_table2.csv'), 'utf8');
  await s.page.locator('[data-testid="ortho-drop"]').evaluate((zone, csv) => {
    const dt = new DataTransfer();
    dt.setData('text/plain', csv);
    zone.focus();
    zone.dispatchEvent(new ClipboardEvent('paste', { clipboardData: dt, bubbles: true, cancelable: true }));
  }, t1);
  await s.page.waitForFunction(() => /pasted text: 20 samples/.test(document.querySelector('[data-testid="ortho-source"]').textContent), null, { timeout: T });
  await s.page.locator('[data-testid="tilt-drop"]').evaluate((zone, csv) => {
    const dt = new DataTransfer();
    dt.items.add(new File([csv], 'turn.csv', { type: 'text/csv' }));
    zone.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
  }, t2);
  await s.page.waitForFunction(() => /turn\.csv: 30 samples/.test(document.querySelector('[data-testid="tilt-source"]').textContent), null, { timeout: T });
  await anglesModel(s.page);
  await s.page.click('[data-testid="run"]');
  await waitResults(s.page);
  assertPaper(await readFigures(s.page), 'paste/drop: ');
  await s.close();
});

await test('a 200 000-line file: parsed and fitted in the worker while the page keeps running', async () => {
  const rows = ['sample,bx,by,bz'];
  for (let k = 0; k < 10000; k++) table1Rows.forEach(([x, y, z], i) => rows.push(`${k * 20 + i + 1},${x},${y},${z}`));
  const file = path.join(art, 'big.csv');
  await writeFile(file, rows.join('\n') + '\n');
  const s = await open();
  await s.page.evaluate(() => { window.__ticks = 0; window.__tick = setInterval(() => window.__ticks++, 20); });
  await s.page.setInputFiles('[data-testid="ortho-file"]', file);
  await s.page.waitForFunction(() => /200000 samples/.test(document.querySelector('[data-testid="ortho-source"]').textContent), null, { timeout: 60000 });
  const t0 = Date.now();
  const ticks0 = await s.page.evaluate(() => window.__ticks);
  await anglesModel(s.page);
  await s.page.click('[data-testid="run"]');
  await s.page.waitForFunction(() => /\d/.test(document.querySelector('[data-testid="result-alpha"]')?.textContent || ''), null, { timeout: 60000 });
  const dt = Date.now() - t0;
  const ticks = (await s.page.evaluate(() => window.__ticks)) - ticks0;
  assert.ok(Math.abs(Number(await text(s.page, 'result-alpha')) - PAPER.alpha) <= TOL);
  console.log(`     200 000 samples: fit in ${dt} ms; the page's 20 ms timer ran ${ticks} times meanwhile`);
  if (dt > 500) assert.ok(ticks > dt / 20 / 2, `the page froze during the fit (${ticks} ticks in ${dt} ms)`);
  await s.close();
});

await test('a file chosen and the example clicked before the engine has started are done once it has', async () => {
  const context = await browser.newContext({ viewport: { width: 1366, height: 768 } });
  let release;
  const gate = new Promise((r) => { release = r; });
  // hold the wasm download back, as a slow connection would
  await context.route('**/fluxcal_bg.wasm', async (route) => { await gate; await route.continue(); });
  const page = revealControls(await context.newPage());
  const problems = [];
  page.on('pageerror', (e) => problems.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') problems.push(m.text()); });
  await page.goto(server.url);
  await page.waitForSelector('[data-testid="ortho-file"]');
  assert.notEqual(await page.evaluate(() => document.body.dataset.ready), 'true', 'the engine started before the wasm arrived');
  await page.setInputFiles('[data-testid="ortho-file"]', data('paper_table1.csv'));
  await page.waitForFunction(() => /waiting for the engine/.test(document.querySelector('[data-testid="ortho-source"]').textContent), null, { timeout: T });
  await page.click('[data-testid="load-example"]');
  release();
  await page.waitForSelector('body[data-ready="true"]', { timeout: T });
  // the queued file was read, then the example (queued after it) replaced it and fitted
  await waitResults(page);
  assertPaper(await readFigures(page), 'queued: ');
  await context.close();
  assert.deepEqual(problems, []);
});

await test('file contents never reach innerHTML', async () => {
  const src = await Promise.all((await readdir(path.join(root, 'www'))).filter((f) => f.endsWith('.js')).map((f) => readFile(path.join(root, 'www', f), 'utf8')));
  for (const s of src) assert.doesNotMatch(s, /innerHTML|outerHTML|insertAdjacentHTML|document\.write/);
  const s = await open();
  const evil = path.join(art, 'evil.csv');
  await writeFile(evil, '<img src=x onerror="window.__pwned=1">,<b>y</b>,z\n1,2,3\n<script>window.__pwned=2</script>,5,6\n');
  await s.page.setInputFiles('[data-testid="ortho-file"]', evil);
  // wait until the file has been read (and refused, or shown), not a fixed time
  await s.page.waitForFunction(() => {
    const e = document.querySelector('[data-testid="error"]');
    // (the label's own "no samples yet" must not count: it says "evil.csv: …" once read)
    return (e && !e.hidden) || /evil\.csv: .*(samples|not read)/.test(document.querySelector('[data-testid="ortho-source"]').textContent);
  }, null, { timeout: T });
  assert.match(await text(s.page, 'ortho-source'), /evil\.csv/);
  assert.equal(await s.page.evaluate(() => window.__pwned), undefined);
  assert.equal(await s.page.locator('main img, main b, main script').count(), 0);
  await s.close();
});

const fakeSerial = ({ lines, chunkSizes }) => {
  const text = lines.map((l) => `${l}\n`).join('');
  const bytes = new TextEncoder().encode(text);
  window.__fakeSerial = { opened: [], requested: 0 };
  const makePort = () => {
    let readable = null;
    return {
      async open(opts) { window.__fakeSerial.opened.push(opts); readable = makeStream(); },
      get readable() { return readable; },
      writable: null,
      async close() { readable = null; },
      getInfo() { return { usbVendorId: 0x1234, usbProductId: 0x5678 }; },
      addEventListener() {}, removeEventListener() {},
    };
  };
  function makeStream() {
    let pos = 0, k = 0;
    return new ReadableStream({
      async pull(ctrl) {
        if (pos >= bytes.length) { ctrl.close(); return; }
        await new Promise((r) => setTimeout(r, 4));
        const n = chunkSizes[k++ % chunkSizes.length];
        ctrl.enqueue(bytes.slice(pos, pos + n));
        pos += n;
      },
    });
  }
  const serial = {
    async requestPort() { window.__fakeSerial.requested++; return makePort(); },
    async getPorts() { return []; },
    addEventListener() {}, removeEventListener() {},
  };
  Object.defineProperty(navigator, 'serial', { value: serial, configurable: true });
};

await test('Web Serial: a fake port streams Table 1 in uneven chunks; capture, fit, reload, reconnect', async () => {
  const lines = table1Rows.map((r) => r.join(','));
  // a boot banner first, as real sensors send: rejected, in plain words, and not counted
  const s = await open(server.url, { init: fakeSerial, initArg: { lines: ['fluxgate v1.2 ready', ...lines], chunkSizes: [1, 7, 13, 3, 29, 2, 50, 5] } });
  await s.page.selectOption('#serial-baud', '9600');
  await s.page.click('[data-testid="serial-connect"]');
  await s.page.waitForFunction(() => document.querySelector('[data-testid="serial-count"]').textContent === '20'
    && document.querySelector('[data-testid="serial-status"]').dataset.state === 'disconnected', null, { timeout: T });
  assert.equal(await text(s.page, 'serial-detected'), 'delimited');
  // the live estimate followed the capture (the moments of all 20 samples, no refit)
  assert.equal(await text(s.page, 'live-samples'), '20');
  assert.match(await text(s.page, 'live-alpha'), /^-?\d+\.\d{4}$/);
  assert.match(await s.page.locator('#serial-rejected').textContent(), /line 1: not a recognised record: "fluxgate v1\.2 ready"/);
  const opened = await s.page.evaluate(() => window.__fakeSerial.opened[0]);
  assert.equal(opened.baudRate, 9600);
  assert.equal(opened.dataBits, 8);
  assert.equal(opened.parity, 'none');
  assert.equal(opened.stopBits, 1);
  assert.ok(await s.page.locator('[data-testid="chart-live"] canvas').count() > 0, 'no live chart');
  await shot(s.page, '05-serial-captured.png', false);
  // the raw capture as CSV
  const raw = await downloadText(s.page, 'serial-download');
  const rows = raw.text.split('\n').filter((l) => /^\d/.test(l));
  assert.equal(rows.length, 20);
  // sample, its arrival time (UTC, read back as the time column), the values as sent
  assert.match(raw.text, /^sample,utc,x_nt,y_nt,z_nt$/m);
  const iso = '\\d{4}-\\d\\d-\\d\\dT\\d\\d:\\d\\d:\\d\\d\\.\\d{6}Z';
  assert.match(rows[0], new RegExp(`^1,${iso},${lines[0]}$`));
  assert.match(rows[19], new RegExp(`^20,${iso},${lines[19]}$`));
  // the arrival times increase strictly (µs), so the table reader takes every line back
  const times = rows.map((r) => r.split(',')[1]);
  assert.ok(times.every((t, i) => i === 0 || t > times[i - 1]), `arrival times: ${times.join(' ')}`);
  // use it for step 1, a file for step 2, fit
  await s.page.click('[data-testid="serial-use-ortho"]');
  await s.page.setInputFiles('[data-testid="tilt-file"]', data('paper_table2.csv'));
  await s.page.waitForFunction(() => /30 samples/.test(document.querySelector('[data-testid="tilt-source"]').textContent), null, { timeout: T });
  await anglesModel(s.page);
  await s.page.click('[data-testid="run"]');
  await waitResults(s.page);
  assertPaper(await readFigures(s.page), 'serial: ');
  // a reload keeps the capture (IndexedDB)
  await s.page.reload();
  await s.page.waitForSelector('body[data-ready="true"]', { timeout: T });
  await s.page.waitForFunction(() => document.querySelector('[data-testid="serial-count"]').textContent === '20', null, { timeout: T });
  assert.match(await text(s.page, 'serial-status'), /restored the capture/);
  await s.page.click('[data-testid="serial-use-ortho"]');
  await s.page.setInputFiles('[data-testid="tilt-file"]', data('paper_table2.csv'));
  await s.page.waitForFunction(() => /30 samples/.test(document.querySelector('[data-testid="tilt-source"]').textContent), null, { timeout: T });
  await anglesModel(s.page);
  await s.page.click('[data-testid="run"]');
  await waitResults(s.page);
  assertPaper(await readFigures(s.page), 'serial after reload: ');
  // reconnecting continues the same capture
  await s.page.click('[data-testid="serial-connect"]');
  await s.page.waitForFunction(() => document.querySelector('[data-testid="serial-count"]').textContent === '40', null, { timeout: T });
  await shot(s.page, '05-serial-after-reload-reconnect.png');
  await s.close();
});

await test('Web Serial: the live estimate converges to the sensor the stand-in port simulates', async () => {
  // A known sensor (α 0.6°, β −0.8°, γ −0.1°, 20 nT noise), simulated by the committed pkg in
  // this process and streamed by the stand-in port in 512-byte chunks.
  const pkg = await nodePkg();
  const truth = { alphaDeg: 0.6, betaDeg: -0.8, gammaDeg: -0.1 };
  const sim = pkg.simulate({ samples: 1500, orthogonality: truth, noiseNt: 20, seed: 5 });
  const lines = Array.from(sim.x, (x, i) => `${x.toFixed(3)},${sim.y[i].toFixed(3)},${sim.z[i].toFixed(3)}`);
  const s = await open(server.url, { init: fakeSerial, initArg: { lines, chunkSizes: [512] } });
  await anglesModel(s.page);
  // every value the live sample count shows while the capture runs
  await s.page.evaluate(() => {
    window.__liveSeen = [];
    const el = document.querySelector('[data-testid="live-samples"]');
    new MutationObserver(() => window.__liveSeen.push(el.textContent)).observe(el, { childList: true, characterData: true, subtree: true });
  });
  await s.page.click('[data-testid="serial-connect"]');
  await s.page.waitForFunction(() => document.querySelector('[data-testid="serial-count"]').textContent === '1500'
    && document.querySelector('[data-testid="serial-status"]').dataset.state === 'disconnected', null, { timeout: T });
  assert.equal(await text(s.page, 'live-samples'), '1500');
  const seen = (await s.page.evaluate(() => window.__liveSeen)).map(Number);
  assert.ok(seen.some((n) => n > 0 && n < 1500), `the estimate was not refreshed during the capture: ${seen}`);
  // σ(α) at 1500 samples and 20 nT is about 0.0025°: the estimate is within 0.01° of the truth.
  for (const [id, key] of [['live-alpha', 'alphaDeg'], ['live-beta', 'betaDeg'], ['live-gamma', 'gammaDeg']]) {
    const got = Number(await text(s.page, id));
    assert.ok(Math.abs(got - truth[key]) < 0.01, `${id} ${got}, truth ${truth[key]}`);
  }
  // the live chart's numbers: the sample count and the last sample as sent (to 0.1 nT); its legend at the last point
  const f1 = (v) => v.toFixed(1);
  assert.equal(await text(s.page, 'chart-live-numbers'),
    `1500 samples (the chart shows the last 1500); the last, sample 1500: Bx ${f1(sim.x[1499])}, By ${f1(sim.y[1499])}, Bz ${f1(sim.z[1499])} nT`);
  const live = await legendOf(s.page, 'chart-live');
  assert.ok(live.length === 4 && live.every((l) => l.value && l.value !== '--'), JSON.stringify(live));
  assert.equal(live[0].value, '1,500');
  // the convergence's last row: the live estimate shown beside it, ± σ rounded to σ
  const conv = await text(s.page, 'chart-convergence-angles-numbers');
  const m = /^after 1500 samples: α (-?[\d.]+) ± ([\d.]+)°, β (-?[\d.]+) ± ([\d.]+)°, γ (-?[\d.]+) ± ([\d.]+)°$/.exec(conv);
  assert.ok(m, conv);
  for (const [k, id] of [[1, 'live-alpha'], [3, 'live-beta'], [5, 'live-gamma']]) {
    assert.ok(Math.abs(Number(m[k]) - Number(await text(s.page, id))) <= 1e-4, `${id}: "${conv}"`);
    assert.equal(Number(m[k + 1]), Number(await text(s.page, `${id}-sd`)), `${id}-sd: "${conv}"`);
  }
  console.log(`     live chart: "${await text(s.page, 'chart-live-numbers')}"\n     convergence: "${conv}"`);
  await s.page.locator('#serial').scrollIntoViewIfNeeded();
  await shot(s.page, '05-serial-live-numbers.png', false);
  await s.close();
});

await test('Web Serial: a capture carries its samples\' arrival times, so a session\'s drift is found', async () => {
  // |B| grows by 80 nT from the first sample to the last (a drifting field), 2 nT noise
  const pkg = await nodePkg();
  const n = 1500;
  const sim = pkg.simulate({ samples: n, orthogonality: { alphaDeg: 0.6, betaDeg: -0.8, gammaDeg: -0.1 }, noiseNt: 2, seed: 3 });
  const lines = Array.from(sim.x, (x, i) => {
    const k = 1 + (80 / 48000) * (i / (n - 1)); // the simulated field is 48 000 nT
    return `${(k * x).toFixed(3)},${(k * sim.y[i]).toFixed(3)},${(k * sim.z[i]).toFixed(3)}`;
  });
  const s = await open(server.url, { init: fakeSerial, initArg: { lines, chunkSizes: [256] } });
  await anglesModel(s.page);
  await s.page.click('[data-testid="serial-connect"]');
  await s.page.waitForFunction((want) => document.querySelector('[data-testid="serial-count"]').textContent === want
    && document.querySelector('[data-testid="serial-status"]').dataset.state === 'disconnected', String(n), { timeout: T });
  await s.page.click('[data-testid="serial-use-ortho"]');
  await s.page.waitForFunction(() => /time: arrival time/.test(document.querySelector('[data-testid="ortho-source"]').closest('section').textContent), null, { timeout: T });
  await s.page.click('[data-testid="run"]');
  await waitResults(s.page);
  assert.ok(await s.page.locator('[data-testid="chart-drift"]').isVisible(), 'no drift chart for a serial capture');
  assert.equal(await s.page.locator('[data-testid="chart-drift"]').getAttribute('data-samples'), String(n));
  const drift = await text(s.page, 'drift-trend');
  const m = /: ([+−])(\d+\.\d) ± (\d+\.\d) nT over/.exec(drift);
  assert.ok(m, `the drift sentence: "${drift}"`);
  assert.ok(m[1] === '+' && Math.abs(Number(m[2]) - 80) < 25, `a change of about +80 nT: ${drift}`);
  // the raw capture's download keeps the times: loaded back as a file, its time column is found
  const raw = await downloadText(s.page, 'serial-download');
  // every line comes back (the arrival times increase strictly, to the µs): none is rejected
  assert.equal(raw.text.split('\n').filter((l) => /^\d/.test(l)).length, n);
  await s.page.setInputFiles('[data-testid="ortho-file"]', raw.file);
  await s.page.waitForFunction(([want, name]) => document.querySelector('[data-testid="ortho-source"]').textContent.includes(name), [String(n), path.basename(raw.file)], { timeout: T });
  assert.match(await text(s.page, 'ortho-source'), new RegExp(`^${path.basename(raw.file).replace(/\./g, '\\.')}: ${n} samples`));
  assert.match(await text(s.page, 'ortho-detected'), /time: utc/);
  await s.close();
});

await test('Web Serial: a sensor that sends its temperature gets temperature terms, and its capture keeps it', async () => {
  // key-value records `X:… Y:… Z:… temp:…`; the X offset moves by 8 nT/°C as the temperature
  // rises and falls between 10 and 30 °C; 2 nT noise
  const pkg = await nodePkg();
  const n = 1500, omegaX = 8;
  const sim = pkg.simulate({ samples: n, orthogonality: { alphaDeg: 0.6, betaDeg: -0.8, gammaDeg: -0.1 }, noiseNt: 2, seed: 5 });
  const lines = Array.from(sim.x, (x, i) => {
    const temp = 20 + 10 * Math.sin(i / 90);
    return `X:${(x + 100 + omegaX * (temp - 20)).toFixed(3)} Y:${sim.y[i].toFixed(3)} Z:${sim.z[i].toFixed(3)} temp:${temp.toFixed(3)}`;
  });
  const s = await open(server.url, { init: fakeSerial, initArg: { lines, chunkSizes: [300] } });
  await s.page.selectOption('[data-testid="ortho-model"]', 'full');
  await s.page.click('[data-testid="serial-connect"]');
  await s.page.waitForFunction((want) => document.querySelector('[data-testid="serial-count"]').textContent === want
    && document.querySelector('[data-testid="serial-status"]').dataset.state === 'disconnected', String(n), { timeout: T });
  await s.page.click('[data-testid="serial-use-ortho"]');
  await s.page.waitForFunction(() => /temperature: the sensor's temperature key/.test(document.querySelector('[data-testid="ortho-source"]').closest('section').textContent), null, { timeout: T });
  await s.page.click('[data-testid="run"]');
  await waitResults(s.page);
  const omega = Number(await text(s.page, 'result-omega-x')), sd = Number(await text(s.page, 'result-omega-x-sd'));
  assert.ok(sd > 0 && Math.abs(omega - omegaX) < 4 * sd + 0.05, `ωx ${omega} ± ${sd}, truth ${omegaX} nT/°C`);
  // the offset is given at T0, the session's mean temperature
  const t0 = Number(await text(s.page, 'result-t0')), ox = Number(await text(s.page, 'result-ox'));
  assert.ok(Math.abs(ox - (100 + omegaX * (t0 - 20))) < 1, `ox ${ox} at T0 ${t0} °C`);
  // the raw capture's download keeps the temperatures: loaded back as a file, its column is found
  const raw = await downloadText(s.page, 'serial-download');
  assert.match(raw.text, /^sample,utc,x_nt,y_nt,z_nt,temp_c$/m);
  // every line comes back (the arrival times increase strictly, to the µs): none is rejected
  assert.equal(raw.text.split('\n').filter((l) => /^\d/.test(l)).length, n);
  await s.page.setInputFiles('[data-testid="ortho-file"]', raw.file);
  await s.page.waitForFunction(([want, name]) => document.querySelector('[data-testid="ortho-source"]').textContent.includes(name), [String(n), path.basename(raw.file)], { timeout: T });
  assert.match(await text(s.page, 'ortho-source'), new RegExp(`^${path.basename(raw.file).replace(/\./g, '\\.')}: ${n} samples`));
  assert.match(await text(s.page, 'ortho-detected'), /time: utc · temperature: temp_c/);
  await s.close();
});

await test('Web Serial missing: the page says so and points to files', async () => {
  const s = await open(server.url, { init: () => { delete Navigator.prototype.serial; } });
  const note = s.page.locator('#serial-unsupported');
  assert.ok(await note.isVisible());
  assert.match(await note.textContent(), /no Web Serial.*file/);
  assert.ok(await s.page.locator('[data-testid="serial-connect"]').isDisabled());
  await s.close();
});

await test('output: JSON document, corrected CSV, C header; a saved calibration applied to new data', async () => {
  const s = await open();
  await s.page.click('[data-testid="load-example"]');
  await waitResults(s.page);
  const json = await downloadText(s.page, 'export-json');
  const doc = JSON.parse(json.text);
  assert.equal(doc.format, 'fluxcal/2');
  assert.ok(Math.abs(doc.orthogonality.alpha_deg - PAPER.alpha) <= TOL);
  assert.ok(Math.abs(doc.tilt.theta_deg - PAPER.theta) <= TOL);
  const csv = await downloadText(s.page, 'export-csv-tilt');
  const rows = csv.text.split('\n').filter((l) => /^\d/.test(l));
  assert.equal(rows.length, 30);
  assert.match(csv.text, /^sample,line,x_nt,y_nt,z_nt,total_nt$/m);
  const h = await downloadText(s.page, 'export-header');
  assert.match(h.text, /FLUXCAL_MATRIX\[3\]\[3\]/);
  assert.match(h.text, /#ifndef FLUXCAL_CALIBRATION_H/);
  // apply the saved document to new data in a fresh page
  const t = await open();
  await t.page.setInputFiles('[data-testid="load-calibration"]', json.file);
  await t.page.waitForFunction(() => /Loaded .*θ 0\.312/.test(document.querySelector('[data-testid="apply-status"]').textContent), null, { timeout: T });
  await t.page.setInputFiles('[data-testid="apply-file"]', data('paper_table2.csv'));
  await t.page.waitForFunction(() => /30 samples corrected/.test(document.querySelector('[data-testid="apply-status"]').textContent), null, { timeout: T });
  const applied = await downloadText(t.page, 'apply-download');
  const arows = applied.text.split('\n').filter((l) => /^\d/.test(l));
  assert.equal(arows.length, 30);
  assert.deepEqual(arows.map((r) => r.split(',').slice(2)), rows.map((r) => r.split(',').slice(2)), 'the loaded calibration corrects as the fitted one');
  // a file that is not a calibration is refused in plain words
  await t.page.setInputFiles('[data-testid="load-calibration"]', data('paper_table1.csv'));
  assert.match(await waitError(t.page), /^Calibration paper_table1\.csv: /);
  await t.close();
  await s.close();
});

await test('single file: dist/fluxcal.html works from file:// with no request off the page', async () => {
  const out = execFileSync(process.execPath, [path.join(root, 'scripts', 'build-single.mjs')], { cwd: root, encoding: 'utf8' });
  assert.match(out, /wrote .*fluxcal\.html/);
  const url = pathToFileURL(path.join(root, 'dist', 'fluxcal.html')).href;
  const s = await open(url);
  const mode = await s.page.locator('[data-testid="engine"]').getAttribute('data-mode');
  await s.page.click('[data-testid="load-example"]');
  await waitResults(s.page);
  assertPaper(await readFigures(s.page), 'single file: ');
  await s.page.setInputFiles('[data-testid="ortho-file"]', data('paper_table1.csv'));
  await s.page.waitForFunction(() => /paper_table1\.csv: 20 samples/.test(document.querySelector('[data-testid="ortho-source"]').textContent), null, { timeout: T });
  const json = await downloadText(s.page, 'export-json');
  assert.equal(JSON.parse(json.text).format, 'fluxcal/2');
  assert.ok(s.requests.every((u) => u.startsWith('file:') || u.startsWith('blob:') || u.startsWith('data:')), s.requests.join('\n'));
  // no service worker and no manifest from file:// (app.js skips the registration in the single file)
  assert.equal(await s.page.evaluate(() => !!(navigator.serviceWorker && navigator.serviceWorker.controller)), false);
  assert.equal(await s.page.locator('[data-testid="offline-state"]').count(), 0, 'the single file tried to register a service worker');
  assert.doesNotMatch(await readFile(path.join(root, 'dist', 'fluxcal.html'), 'utf8'), /rel="manifest"/);
  await shot(s.page, '06-single-file.png', false);
  console.log(`     single file: fits ${mode === 'worker' ? 'in a Web Worker (classic, blob:)' : 'inline'}`);
  await s.close();
});

await test('timing: calibrate() on Table 1 + Table 2 in Chromium, median of 50', async () => {
  const s = await open();
  const r = await s.page.evaluate(async () => {
    const m = await import(new URL('/pkg/fluxcal.js', location.href).href);
    const t = m.paperTables();
    const run = () => m.calibrate({ orthogonality: t.table1, tilt: t.table2 }, undefined);
    for (let i = 0; i < 5; i++) run();
    const ms = [];
    for (let i = 0; i < 50; i++) { const t0 = performance.now(); run(); ms.push(performance.now() - t0); }
    ms.sort((a, b) => a - b);
    return { median: (ms[24] + ms[25]) / 2, min: ms[0], max: ms[49], alpha: run().orthogonality.alphaDeg };
  });
  assert.ok(Math.abs(r.alpha - PAPER.alpha) <= TOL);
  console.log(`     calibrate(Table 1, Table 2) in Chromium: median ${r.median.toFixed(2)} ms (min ${r.min.toFixed(2)}, max ${r.max.toFixed(2)}) over 50 runs`);
  await s.close();
});

const helpers = { test, open, server, root, art, data, T, TOL, PAPER, text, waitResults, waitError, readFigures, assertPaper, shot, downloadText, table1Rows };
for (const f of ['large.mjs', 'serial.mjs', 'bad-inputs.mjs', 'offline.mjs', 'guided.mjs', 'field.mjs', 'instrument.mjs']) {
  try {
    await (await import(new URL(`./${f}`, import.meta.url))).default(helpers);
  } catch (e) {
    failed++;
    console.log(`FAIL tests/page/${f} did not run: ${String(e && e.stack || e).split('\n').slice(0, 4).join('\n     ')}`);
  }
}

await browser.close();
server.proc.kill();
console.log(`screenshots: ${path.relative(root, art)}/`);
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
