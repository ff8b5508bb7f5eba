// Field-grade accuracy on the page: a session file with times and temperatures (model auto and its
// choice, the drift chart and the residual trend, the robust fit's outliers on the |B| chart and
// listed by line), a reference series (the fit against it), the temperature terms, the site check
// against WMM2025 (site, date, "use my location"), robust fitting off; screenshots at 1366×768
// and 390×844. Run by tests/page/run.mjs, which passes its helpers.
import { readFile, writeFile } from 'node:fs/promises';
import path from 'node:path';
import assert from 'node:assert/strict';

/**
 * A session as a field recorder writes it (generated here, seeded): `utc,bx,by,bz,temp_c`, 600
 * samples 1 s apart at random attitudes of a 48 000 nT field that drifts by +30 nT over the
 * session, gains (1.01, 0.99, 1), offsets (100, −50, 20) nT, 0.3 nT noise per component, ten
 * spikes of +5000 nT on X (on samples whose X points along the field, so that |B| jumps), the
 * temperature cycling 20 → 15 → 20 °C (uncorrelated with time: a temperature rising steadily
 * with time could not be told from the drift, and the temperature terms would take it up); and the reference series `utc,F` (the same field, 1 s cadence,
 * 30 s beyond either end).
 */
export function fieldSession({ n = 600, seed = 11 } = {}) {
  let s = seed >>> 0;
  const rnd = () => { // mulberry32
    s = (s + 0x6D2B79F5) >>> 0;
    let t = s;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
  const gauss = () => Math.sqrt(-2 * Math.log(1 - rnd())) * Math.cos(2 * Math.PI * rnd());
  const F = 48000, drift = 30, gains = [1.01, 0.99, 1], offsets = [100, -50, 20], noise = 0.3;
  const t0 = Date.UTC(2025, 5, 1, 10, 0, 0);
  const iso = (ms) => new Date(ms).toISOString().replace('.000Z', 'Z');
  const fieldAt = (i) => F + drift * Math.min(1, Math.max(0, i / (n - 1)));
  const lines = ['utc,bx,by,bz,temp_c'];
  const spikeLines = [];
  for (let i = 0; i < n; i++) {
    let u;
    do { u = [gauss(), gauss(), gauss()]; } while (Math.hypot(...u) < 1e-6);
    const r = Math.hypot(...u);
    const b = u.map((c, k) => gains[k] * ((fieldAt(i) * c) / r) + offsets[k] + noise * gauss());
    if (spikeLines.length < 10 && i >= 20 + 55 * spikeLines.length && u[0] / r > 0.3) {
      b[0] += 5000;
      spikeLines.push(lines.length + 1); // the file line this row goes on (1-based; the header is line 1)
    }
    lines.push(`${iso(t0 + i * 1000)},${b[0].toFixed(3)},${b[1].toFixed(3)},${b[2].toFixed(3)},${(17.5 + 2.5 * Math.cos((2 * Math.PI * i) / (n - 1))).toFixed(3)}`);
  }
  const ref = ['utc,F'];
  for (let j = -30; j <= n + 30; j++) ref.push(`${iso(t0 + j * 1000)},${fieldAt(j).toFixed(2)}`);
  return { csv: `${lines.join('\n')}\n`, ref: `${ref.join('\n')}\n`, spikeLines };
}

/** Init script: count navigator.geolocation calls (the page may ask only on the click). */
function countGeolocation() {
  window.__geo = 0;
  const g = navigator.geolocation;
  if (!g) return;
  const orig = g.getCurrentPosition.bind(g);
  g.getCurrentPosition = (...a) => { window.__geo++; return orig(...a); };
}

/** Init script: a browser without navigator.geolocation. */
function noGeolocation() {
  Object.defineProperty(Navigator.prototype, 'geolocation', { get: () => undefined, configurable: true });
}

export default async function field({ test, open, art, T, text, waitResults, shot }) {
  const session = fieldSession();
  const sessionFile = path.join(art, 'field-session.csv');
  const referenceFile = path.join(art, 'field-reference.csv');
  await writeFile(sessionFile, session.csv);
  await writeFile(referenceFile, session.ref);
  const fit = async (page) => {
    await page.evaluate(() => { document.querySelector('[data-testid="run-status"]').textContent = ''; });
    await page.click('[data-testid="run"]');
    await waitResults(page);
  };
  const afterStd = async (page) => Number((await page.locator('[data-testid="spread-ortho"] td').nth(2).textContent()).replace(/[^\d.-]/g, ''));
  const outlierItems = (page) => page.locator('[data-testid="outliers"] li').allTextContents();
  const overflow = (page) => page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);

  for (const [vpName, viewport] of [['1366x768', { width: 1366, height: 768 }], ['phone-390x844', { width: 390, height: 844 }]]) {
    await test(`field ${vpName}: a session with times, temperatures and spikes; model auto, drift, outliers, reference series, temperature terms, site check`, async () => {
      const s = await open(undefined, { viewport, init: countGeolocation });
      const { page } = s;
      // the defaults
      assert.equal(await page.inputValue('[data-testid="ortho-model"]'), 'auto');
      assert.equal(await page.locator('[data-testid="robust"]').isChecked(), true);
      assert.equal(await page.inputValue('[data-testid="tilt-method"]'), 'closed-form');
      assert.match(await page.inputValue('[data-testid="session-date"]'), /^\d{4}-\d\d-\d\d$/, 'the date defaults to today');
      // the site (typed) and the session's date
      await page.fill('[data-testid="site"]', '39.9, 116.4');
      await page.locator('[data-testid="site"]').dispatchEvent('change');
      await page.fill('[data-testid="session-date"]', '2025-06-01');
      await page.locator('[data-testid="session-date"]').dispatchEvent('change');

      // 1. the session alone: model auto, drift, outliers
      await page.setInputFiles('[data-testid="ortho-file"]', sessionFile);
      await page.waitForFunction(() => /field-session\.csv: 600 samples/.test(document.querySelector('[data-testid="ortho-source"]').textContent), null, { timeout: T });
      assert.match(await text(page, 'ortho-detected'), /time: utc · temperature: temp_c/);
      await fit(page);
      assert.ok(await page.locator('[data-testid="chart-drift"]').isVisible(), 'the drift chart is shown');
      assert.ok(await page.locator('[data-testid="chart-drift"] canvas').count() > 0, 'the drift chart drew nothing');
      assert.equal(await page.locator('[data-testid="chart-drift"]').getAttribute('data-samples'), '600');
      const drift = await text(page, 'drift-trend');
      const m = /Residual trend against the corrected \|B\| level: ([+−])(\d+\.\d) ± (\d+\.\d) nT over 10\.0 min \(([+−])(\d+\.\d+) ± (\d+\.\d+) nT\/min, ±1σ\)/.exec(drift);
      assert.ok(m, `the drift sentence: "${drift}"`);
      assert.ok(m[1] === '+' && Math.abs(Number(m[2]) - 30) < 3, `a change of about +30 nT: ${drift}`);
      assert.ok(Math.abs(Number(m[5]) - 3) < 0.3, `about 3 nT/min: ${drift}`);
      // the drift chart's caption: the same rate ± σ (rounded to σ), and the residuals' range
      const dn = await text(page, 'chart-drift-numbers');
      const dm = /^slope ([+−])(\d+\.\d+) ± (\d+\.\d+) nT\/min \(±1σ\); residual -?\d+\.\d to -?\d+\.\d nT$/.exec(dn);
      assert.ok(dm && dm[1] === m[4] && Math.abs(Number(dm[2]) - Number(m[5])) <= 0.001 && Math.abs(Number(dm[3]) - Number(m[6])) <= 0.001, `"${dn}" against "${drift}"`);
      // the histogram counts the kept samples: 600 less the 10 spikes left out
      assert.match(await text(page, 'chart-histogram-numbers'), /^step 1: 590 residuals, /);
      const xOf = (id) => page.locator(`[data-testid="${id}"]`).getAttribute('data-x');
      assert.equal(await xOf('chart-magnitude'), 'clock', 'Fig. 2 against clock time');
      assert.equal(await xOf('chart-components'), 'clock', 'the components against clock time');
      assert.equal(await xOf('chart-drift'), 'clock');
      assert.equal(await page.locator('[data-testid="chart-drift"]').getAttribute('data-reference'), 'false');
      assert.match(await text(page, 'chart-magnitude'), /time \(UTC\)/, 'the legend names the time');
      assert.match(await text(page, 'chart-magnitude'), /outlier/, 'the outliers are a series of Fig. 2');
      let items = await outlierItems(page);
      assert.equal(items.length, 10, items.join('\n'));
      assert.deepEqual(items.map((t) => Number(/^line (\d+): residual \d+\.\d nT$/.exec(t)[1])), session.spikeLines);
      assert.equal(await text(page, 'outliers-count'), '10');
      const choice = await text(page, 'model-choice');
      assert.match(choice, /chosen by its 5-fold held-out \|B\| error/);
      for (const c of ['angles', 'full', 'full+temperature']) assert.match(await text(page, `model-candidate-${c}`), /\d+\.\d\d nT|refused/, c);
      const chosen = await text(page, 'model-chosen');
      assert.match(chosen, /^(angles|full|full\+temperature)$/);
      const site = page.locator('[data-testid="site-check"]');
      assert.ok(await site.isVisible(), 'the site check is shown');
      const flagged = await site.getAttribute('data-flagged');
      assert.match(flagged, /^(true|false)$/);
      // 48 000 nT measured where WMM2025 has ~54 900 ± 138 nT: flagged
      assert.equal(flagged, 'true');
      assert.match(await site.textContent(), /WMM2025.*54\d\d\d ± 138 nT/);
      const std1 = await afterStd(page);
      const part = (sel, name) => page.locator(sel).screenshot({ path: path.join(art, `field-${vpName}-${name}.png`) });
      await part('#results', '1-results');
      await part('#charts', '1-charts');

      // 2. with the reference series: fitted against it, |B| std after below 1 nT
      await page.setInputFiles('[data-testid="reference-file"]', referenceFile);
      await page.waitForFunction(() => document.querySelector('[data-testid="reference-summary"]').dataset.loaded === 'true', null, { timeout: T });
      const summary = await text(page, 'reference-summary');
      assert.match(summary, /661 values of F from 2025-06-01 09:59:30Z to 2025-06-01 10:10:30Z \(11\.0 min\), every 1 s/);
      assert.equal(await page.inputValue('[data-testid="reference-mode"]'), 'absolute');
      await part('#session', '0-session');
      await part('#step-ortho', '2-step1-reference');
      await fit(page);
      const std2 = await afterStd(page);
      assert.ok(std2 < 1, `|B| std after with the reference series: ${std2} nT`);
      assert.match(await text(page, 'drift-trend'), /against the reference series \(absolute\)/);
      assert.equal(await page.locator('[data-testid="chart-drift"]').getAttribute('data-reference'), 'true', 'the drift chart shows the reference');
      const trend2 = /: ([+−])(\d+\.\d) ± (\d+\.\d) nT over/.exec(await text(page, 'drift-trend'));
      assert.ok(Number(trend2[2]) < 1, `no trend left against the reference: ${trend2[0]}`);
      items = await outlierItems(page);
      assert.deepEqual(items.map((t) => Number(/^line (\d+)/.exec(t)[1])), session.spikeLines);
      console.log(`     ${vpName}: model ${chosen}; |B| std after ${std1} nT alone, ${std2} nT with the reference series; ${items.length} outliers; ${drift}`);
      await page.selectOption('[data-testid="reference-mode"]', 'variation');
      await fit(page);
      assert.ok(await afterStd(page) < 1, 'variation mode');
      await page.selectOption('[data-testid="reference-mode"]', 'absolute');

      // 3. the full model: temperature terms with ±1σ
      await page.selectOption('[data-testid="ortho-model"]', 'full');
      await fit(page);
      assert.equal(await page.locator('[data-testid="model-choice"]').isVisible(), false, 'no model choice without auto');
      for (const id of ['omega-x', 'omega-y', 'omega-z', 'kappa-x', 'kappa-y', 'kappa-z']) {
        assert.match((await text(page, `result-${id}`)).trim(), /^-?\d+(\.\d+)?(e-?\d+)?$/, id);
        assert.match((await text(page, `result-${id}-sd`)).trim(), /^\d/, `${id} σ`);
      }
      const omega = Number(await text(page, 'result-omega-x')), omegaSd = Number(await text(page, 'result-omega-x-sd'));
      assert.ok(Math.abs(omega) < 5 * omegaSd + 0.01, `no temperature term was simulated: ωx ${omega} ± ${omegaSd}`);
      assert.match(await text(page, 'result-t0'), /^17\.50$/);
      // (the value is rounded to its u: GUM 7.2.6)
      assert.ok(Math.abs(Number(await text(page, 'result-kx')) - 1.01) < 1e-4, `kx ${await text(page, 'result-kx')}`);
      // the corrected CSV is written at each sample's temperature (applyCalibration with temperatureC)
      const [dl] = await Promise.all([page.waitForEvent('download', { timeout: T }), page.click('[data-testid="export-csv-ortho"]')]);
      const corrected = (await readFile(await dl.path(), 'utf8')).split('\n').filter((l) => /^\d/.test(l));
      assert.equal(corrected.length, 600);
      await part('#results', '3-results-full-model');
      await part('#charts', '3-charts-reference');

      // 4. robust off: nothing left out, the spikes stay in
      await page.uncheck('[data-testid="robust"]');
      await fit(page);
      assert.equal(await page.locator('[data-testid="outliers"]').isVisible(), false);
      assert.ok(await afterStd(page) > 100, 'with the spikes in, |B| spreads by hundreds of nT');

      assert.equal(await page.evaluate(() => window.__geo), 0, 'the page asked for the location without a click');
      await shot(page, `field-${vpName}-full.png`);
      const over = await overflow(page);
      const wide = over > 0 ? await page.evaluate(() => [...document.querySelectorAll('body *')]
        .filter((e) => e.getBoundingClientRect().right > window.innerWidth + 1 && e.getClientRects().length)
        .slice(0, 3).map((e) => `${e.tagName.toLowerCase()} in ${e.parentElement.id || e.parentElement.className} ${Math.round(e.getBoundingClientRect().right)}: ${e.textContent.slice(0, 80)}`)) : [];
      assert.ok(over <= 0, `the page is ${over}px wider than the viewport: ${wide.join(', ')}`);
      await s.close();
    });
  }

  await test('field: "use my location" asks the browser only on the click, and says so when there is none', async () => {
    const s = await open(undefined, { init: countGeolocation });
    await s.context.grantPermissions(['geolocation']);
    await s.context.setGeolocation({ latitude: 39.9, longitude: 116.4, accuracy: 25 });
    assert.equal(await s.page.evaluate(() => window.__geo), 0);
    await s.page.click('[data-testid="use-location"]');
    await s.page.waitForFunction(() => /^39\.9000, 116\.4000$/.test(document.querySelector('[data-testid="site"]').value), null, { timeout: T });
    assert.equal(await s.page.evaluate(() => window.__geo), 1);
    assert.match(await text(s.page, 'location-status'), /this device's location \(±25 m\)/);
    assert.equal(await s.page.evaluate(() => localStorage.getItem('fluxcal.site')), '39.9000, 116.4000', 'kept as the typed site is');
    assert.match(await text(s.page, 'field-sense'), /down at the site \(inclination 59\.\d°/);
    await s.close();
    const n = await open(undefined, { init: noGeolocation });
    await n.page.click('[data-testid="use-location"]');
    assert.match(await text(n.page, 'location-status'), /no location \(navigator\.geolocation is missing\)/);
    await n.close();
  });

  await test('field: a session without times has no drift chart; the example keeps the paper\'s angles model', async () => {
    const s = await open();
    const { page } = s;
    await page.click('[data-testid="load-example"]');
    await waitResults(page);
    assert.equal(await page.inputValue('[data-testid="ortho-model"]'), 'angles');
    assert.match(await text(page, 'model-note'), /paper's angles model/);
    assert.equal(await page.locator('[data-testid="chart-drift"]').isVisible(), false);
    assert.equal(await page.locator('[data-testid="outliers"]').isVisible(), false);
    assert.equal(await page.locator('[data-testid="chart-magnitude"]').getAttribute('data-x'), 'sample');
    // no site given: no site check
    assert.equal(await page.locator('[data-testid="site-check"]').isVisible(), false);
    // auto on Table 1 chooses by the held-out error and says what it compared
    await page.selectOption('[data-testid="ortho-model"]', 'auto');
    await fit(page);
    assert.match(await text(page, 'model-candidate-angles'), /\d+\.\d\d nT/);
    assert.match(await text(page, 'model-candidate-full'), /\d+\.\d\d nT/);
    await s.close();
  });

  await test('field: raw counts read with the sensor\'s scale, remembered per sensor name; without it, a warning', async () => {
    // 300 random attitudes of a 48 000 nT field as a QMC5883L-like sensor counts it (8.3333 nT a count).
    let s32 = 7;
    const rnd = () => { s32 = (Math.imul(s32, 1664525) + 1013904223) >>> 0; return s32 / 4294967296; };
    const lines = ['x,y,z'];
    for (let i = 0; i < 300; i++) {
      const u = [rnd() - 0.5, rnd() - 0.5, rnd() - 0.5];
      const r = Math.hypot(...u) || 1;
      lines.push(u.map((c) => Math.round((48000 * c) / r / 8.3333)).join(','));
    }
    const file = path.join(art, 'counts.csv');
    await writeFile(file, `${lines.join('\n')}\n`);
    const s = await open();
    const { page } = s;
    const warnings = async () => page.locator('[data-testid="warnings"]').textContent();
    // without a scale: the warning names the counts and the way to give their scale
    await page.setInputFiles('[data-testid="ortho-file"]', file);
    await page.waitForFunction(() => /counts\.csv: 300 samples/.test(document.querySelector('[data-testid="ortho-source"]').textContent), null, { timeout: T });
    await fit(page);
    assert.match(await warnings(), /the values are whole numbers and \|B\| ≈ 5760 is no Earth's field/);
    // the sensor's scale, typed for its name, and the file read again
    await page.fill('[data-testid="sensor-name"]', 'QMC-1');
    await page.locator('[data-testid="sensor-name"]').dispatchEvent('change');
    await page.fill('[data-testid="scale-nt-per-count"]', '8.3333, 8.3333, 8.3333');
    await page.locator('[data-testid="scale-nt-per-count"]').dispatchEvent('change');
    await page.setInputFiles('[data-testid="ortho-file"]', []);
    await page.setInputFiles('[data-testid="ortho-file"]', file);
    await page.waitForFunction(() => /counts\.csv: 300 samples/.test(document.querySelector('[data-testid="ortho-source"]').textContent), null, { timeout: T });
    await fit(page);
    assert.doesNotMatch(await warnings(), /whole numbers/);
    assert.ok(await afterStd(page) < 10, `|B| std after in nT: ${await afterStd(page)}`);
    // remembered per sensor name
    await page.fill('[data-testid="sensor-name"]', 'FG-3');
    await page.locator('[data-testid="sensor-name"]').dispatchEvent('change');
    assert.equal(await page.inputValue('[data-testid="scale-nt-per-count"]'), '');
    await page.fill('[data-testid="sensor-name"]', 'QMC-1');
    await page.locator('[data-testid="sensor-name"]').dispatchEvent('change');
    assert.equal(await page.inputValue('[data-testid="scale-nt-per-count"]'), '8.3333, 8.3333, 8.3333');
    await s.close();
  });
}
