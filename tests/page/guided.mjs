// Guided capture: the equal-area coverage map, its percentage and hint, the readiness gate, the
// session planner, the history of calibrations (IndexedDB, through a reload, export and import)
// and the printed certificate; screenshots of each state at 1366×768 and at a phone's 390×844.
// Run by tests/page/run.mjs, which passes its helpers.
import { writeFile } from 'node:fs/promises';
import { nodePkg } from './harness.mjs';
import path from 'node:path';
import assert from 'node:assert/strict';

const VIEWPORTS = [['1366x768', { width: 1366, height: 768 }], ['phone-390x844', { width: 390, height: 844 }]];

/** A simulated session (pkg simulate in Node, 600 attitudes, 1 nT, seed 7) as sensor lines, in two parts. */
async function recording() {
  const pkg = await nodePkg();
  const s = pkg.simulate({ samples: 600, seed: 7, noiseNt: 1 });
  const up = [], rest = [];
  // the field points down (the simulated level frame's z is down): with +Z up it reads negative on Z
  for (let i = 0; i < s.x.length; i++) (s.z[i] < 0 ? up : rest).push(`${s.x[i].toFixed(3)},${s.y[i].toFixed(3)},${s.z[i].toFixed(3)}`);
  return { up, rest, all: [...up, ...rest] };
}

/** Init script: navigator.serial with one port that plays parts[k] on its k-th open, then closes. */
function partsSerial({ parts, chunk }) {
  window.__fake = { opened: 0 };
  const enc = new TextEncoder();
  const makeStream = (bytes) => {
    let pos = 0;
    return new ReadableStream({
      async pull(ctrl) {
        if (pos >= bytes.length) { ctrl.close(); return; }
        await new Promise((r) => setTimeout(r, 3));
        ctrl.enqueue(bytes.slice(pos, pos + chunk));
        pos += chunk;
      },
    });
  };
  const makePort = () => {
    let readable = null;
    return {
      async open() { const k = window.__fake.opened++; readable = makeStream(enc.encode(parts[Math.min(k, parts.length - 1)].map((l) => `${l}\n`).join(''))); },
      get readable() { return readable; },
      writable: null,
      async close() { readable = null; },
      getInfo() { return { usbVendorId: 0x1234, usbProductId: 0x5678 }; },
      addEventListener() {}, removeEventListener() {},
    };
  };
  Object.defineProperty(navigator, 'serial', {
    value: { async requestPort() { return makePort(); }, async getPorts() { return []; }, addEventListener() {}, removeEventListener() {} },
    configurable: true,
  });
}

/** Init script: window.print records the call instead of opening a dialog. */
function stubPrint() { window.__printed = 0; window.print = () => { window.__printed++; }; }

export default async function guided({ test, open, art, T, text, waitResults, shot, downloadText }) {
  const rec = await recording();
  const inSection = (page, section, testid) => page.locator(`#${section} [data-testid="${testid}"]`);
  const overflow = (page) => page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
  const shotOf = async (page, selector, name) => {
    await page.locator(selector).scrollIntoViewIfNeeded();
    await page.locator(selector).screenshot({ path: path.join(art, name) });
  };

  for (const [size, viewport] of VIEWPORTS) {
    await test(`guided (${size}): coverage grows and the hint changes as a fake port streams a recording in two halves; the gate turns ready after the full capture and a fit`, async () => {
      const s = await open(undefined, { viewport, init: partsSerial, initArg: { parts: [rec.up, rec.rest], chunk: 96 } });
      const { page } = s;
      const percent = async (section) => {
        const t = (await inSection(page, section, 'coverage-percent').textContent()).trim();
        assert.match(t, /^\d{1,3}$/, `coverage-percent in #${section} is a plain number, got "${t}"`);
        return Number(t);
      };
      const hint = (section) => inSection(page, section, 'coverage-hint').textContent();
      const ready = (section) => inSection(page, section, 'capture-ready').getAttribute('data-ready');
      const waitCount = (n) => page.waitForFunction((k) => document.querySelector('[data-testid="serial-count"]').textContent === String(k)
        && document.querySelector('[data-testid="serial-status"]').dataset.state === 'disconnected', n, { timeout: T });
      assert.equal(await ready('step-ortho'), 'false');
      await shot(page, `10-guided-${size}-start.png`, false);

      // first half: only +Z up
      await page.click('[data-testid="serial-connect"]');
      await waitCount(rec.up.length);
      await page.waitForFunction((k) => document.querySelector('#serial [data-testid="coverage-percent"]').textContent !== '0', null, { timeout: T });
      const p1 = await percent('serial'), h1 = await hint('serial');
      console.log(`     ${size}: after ${rec.up.length} samples with +Z up: ${p1} % — "${h1}"`);
      assert.ok(p1 >= 35 && p1 <= 55, `half the sphere is about 50 %, got ${p1}`);
      assert.match(h1, /^Next: point \+Z down/, 'the empty half is around +Z, and the field points down');
      assert.equal(await ready('serial'), 'false');
      assert.match(await inSection(page, 'serial', 'capture-ready').textContent(), /needs coverage \d+ % of 80 %/);
      await shotOf(page, '#serial', `10-guided-${size}-serial-half.png`);

      // the rest of the session, on a second connection
      await page.click('[data-testid="serial-connect"]');
      await waitCount(rec.all.length);
      await page.waitForFunction((p) => Number(document.querySelector('#serial [data-testid="coverage-percent"]').textContent) > p, p1, { timeout: T });
      const p2 = await percent('serial'), h2 = await hint('serial');
      console.log(`     ${size}: after all ${rec.all.length} samples: ${p2} % — "${h2}"`);
      assert.ok(p2 > p1 && p2 >= 80, `coverage grew to at least 80 %, got ${p2}`);
      assert.notEqual(h2, h1);
      assert.match(h2, /fit now|^Enough: the coverage and every σ of the live estimate meet their targets/);
      // before any fit, the capture's gate is judged on the live estimate and its σ
      await page.waitForFunction(() => document.querySelector('#serial [data-testid="capture-ready"]').dataset.ready === 'true', null, { timeout: T });
      const liveGate = await inSection(page, 'serial', 'capture-ready').textContent();
      assert.match(liveGate, /^Ready \(live estimate\): \d+ % of the directions covered, every σ below its target/);
      assert.equal(await ready('step-ortho'), 'false', 'step 1 is not ready before its fit');
      const liveSd = Number(await text(page, 'live-alpha-sd'));
      assert.ok(liveSd > 0 && liveSd < 0.005, `live σ(α) ${liveSd}`);
      assert.match(await text(page, 'live-residual'), /^\d+\.\d\d$/);
      assert.match(await text(page, 'live-more'), /kx 1\.\d{5} ± .*offsets .* nT/);
      for (const id of ['chart-convergence-angles', 'chart-convergence-gains', 'chart-convergence-offsets']) {
        assert.ok(await page.locator(`[data-testid="${id}"]`).isVisible(), `${id} is shown`);
        assert.ok(Number(await page.locator(`[data-testid="${id}"]`).getAttribute('data-points')) >= 2, `${id} has a point per refresh`);
      }
      await shotOf(page, '#serial', `10-guided-${size}-serial-full.png`);

      // the capture as step 1, fitted: both gates turn ready
      await page.click('[data-testid="serial-use-ortho"]');
      await page.waitForFunction((n) => new RegExp(`serial capture \\(${n} samples\\)`).test(document.querySelector('[data-testid="ortho-source"]').textContent), rec.all.length, { timeout: T });
      assert.equal(await percent('step-ortho'), p2, 'step 1 bins the same directions in the worker');
      assert.equal(await ready('step-ortho'), 'false');
      await page.click('[data-testid="run"]');
      await waitResults(page);
      await page.waitForFunction(() => document.querySelector('#serial [data-testid="capture-ready"]').dataset.ready === 'true'
        && document.querySelector('#step-ortho [data-testid="capture-ready"]').dataset.ready === 'true', null, { timeout: T });
      const gate = await inSection(page, 'step-ortho', 'capture-ready').textContent();
      console.log(`     ${size}: α ${await text(page, 'result-alpha')} ± ${await text(page, 'result-alpha-sd')}°; gate: "${gate}"`);
      assert.match(gate, /^Ready: \d+ % of the directions covered, every σ below its target/);
      assert.ok(Number(await text(page, 'result-alpha-sd')) < 0.005);
      assert.ok(await overflow(page) <= 0, `the page is ${await overflow(page)}px wider than the viewport`);
      await shotOf(page, '#serial', `10-guided-${size}-serial-ready.png`);
      await shotOf(page, '#step-ortho', `10-guided-${size}-step1-ready.png`);
      await s.close();
    });
  }

  await test('guided: "stop when ready" ends a long capture once the live gate opens, and step 1 takes it', async () => {
    const long = [...rec.all, ...rec.all, ...rec.all, ...rec.all];
    const s = await open(undefined, { init: partsSerial, initArg: { parts: [long], chunk: 96 } });
    const { page } = s;
    await page.check('[data-testid="serial-stop-ready"]');
    await page.click('[data-testid="serial-connect"]');
    await page.waitForFunction(() => /serial capture \(\d+ samples\)/.test(document.querySelector('[data-testid="ortho-source"]').textContent), null, { timeout: T });
    await page.waitForFunction(() => document.querySelector('[data-testid="serial-status"]').dataset.state === 'disconnected', null, { timeout: T });
    const n = Number(/serial capture \((\d+) samples\)/.exec(await text(page, 'ortho-source'))[1]);
    console.log(`     stopped when ready after ${n} of ${long.length} samples`);
    assert.ok(n >= 300 && n < long.length, `stopped at ${n}`);
    assert.equal(await page.locator('#serial [data-testid="capture-ready"]').getAttribute('data-ready'), 'true');
    // it fired once: a reconnection to continue the capture is not stopped again at once
    assert.equal(await page.isChecked('[data-testid="serial-stop-ready"]'), false);
    // a new capture starts the live estimate again: its numbers and charts are cleared
    await page.click('[data-testid="serial-discard"]');
    await page.waitForFunction(() => document.querySelector('[data-testid="serial-count"]').textContent === '0', null, { timeout: T });
    assert.equal(await text(page, 'live-alpha'), '—');
    assert.equal(await text(page, 'live-samples'), '0');
    assert.equal(await page.locator('[data-testid="live-convergence"]').isVisible(), false);
    await s.close();
  });

  await test('guided: the targets are settable and kept; a σ above its target gives a hint that names the parameter and the attitudes it needs', async () => {
    const s = await open(undefined, { init: partsSerial, initArg: { parts: [rec.all], chunk: 96 } });
    const { page } = s;
    await page.click('#targets summary');
    assert.equal(await page.inputValue('[data-testid="target-offset"]'), '1', 'the default offset target');
    await page.fill('[data-testid="target-offset"]', '0.01');
    await page.dispatchEvent('[data-testid="target-offset"]', 'change');
    await page.click('[data-testid="serial-connect"]');
    await page.waitForFunction((k) => document.querySelector('[data-testid="serial-count"]').textContent === String(k)
      && document.querySelector('[data-testid="serial-status"]').dataset.state === 'disconnected', rec.all.length, { timeout: T });
    await page.waitForFunction(() => /target 0\.01 nT/.test(document.querySelector('#serial [data-testid="capture-ready"]').textContent), null, { timeout: T });
    assert.equal(await page.locator('#serial [data-testid="capture-ready"]').getAttribute('data-ready'), 'false');
    const hint = await page.locator('#serial [data-testid="coverage-hint"]').textContent();
    console.log(`     offsets to 0.01 nT: "${hint}"`);
    assert.match(hint, /^Next: point \+([XYZ]) down, then −\1 down, and hold each a few seconds — o[xyz] is not determined well enough yet \(σ [\d.]+ nT, target 0\.01 nT\)\.$/);
    // a value that is not a target is refused in words, and the target stays
    await page.fill('[data-testid="target-coverage"]', '150');
    await page.dispatchEvent('[data-testid="target-coverage"]', 'change');
    assert.match(await text(page, 'targets-status'), /^Target not changed: the coverage target must be a percentage above 0 and at most 100, got 150 %\.$/);
    assert.equal(await page.inputValue('[data-testid="target-coverage"]'), '80');
    // kept through a reload; the defaults restore the gate
    await page.reload();
    await page.waitForSelector('body[data-ready="true"]', { timeout: T });
    assert.equal(await page.inputValue('[data-testid="target-offset"]'), '0.01');
    await page.click('#targets summary');
    await page.click('[data-testid="targets-reset"]');
    assert.equal(await page.inputValue('[data-testid="target-offset"]'), '1');
    await page.waitForFunction(() => document.querySelector('#serial [data-testid="capture-ready"]').dataset.ready === 'true', null, { timeout: T });
    await s.close();
  });

  await test('guided: a level turn captured for step 2: the sectors fill, the hint names the empty ones, the live tilt and Bz spread, the gate', async () => {
    const pkg = await nodePkg();
    const truth = { thetaDeg: 0.3, phiDeg: -0.1 };
    const sim = pkg.simulate({ run: 'level-turn', samples: 360, orthogonality: { alphaDeg: 0, betaDeg: 0, gammaDeg: 0 }, tilt: truth, noiseNt: 0.5, seed: 2 });
    const lines = Array.from(sim.x, (x, i) => `${x.toFixed(3)},${sim.y[i].toFixed(3)},${sim.z[i].toFixed(3)}`);
    const s = await open(undefined, { init: partsSerial, initArg: { parts: [lines.slice(0, 180), lines.slice(180)], chunk: 96 } });
    const { page } = s;
    await page.selectOption('[data-testid="serial-purpose"]', 'tilt');
    const waitCount = (n) => page.waitForFunction((k) => document.querySelector('[data-testid="serial-count"]').textContent === String(k)
      && document.querySelector('[data-testid="serial-status"]').dataset.state === 'disconnected', n, { timeout: T });
    await page.click('[data-testid="serial-connect"]');
    await waitCount(180);
    await page.waitForFunction(() => document.querySelector('[data-testid="live-sectors"]').textContent !== '0', null, { timeout: T });
    const half = Number(await text(page, 'live-sectors'));
    const h1 = await page.locator('#serial [data-testid="coverage-hint"]').textContent();
    console.log(`     half a turn: ${half} sectors — "${h1}"`);
    assert.ok(half >= 6 && half <= 7, `half a turn fills 6 or 7 of 12 sectors, got ${half}`);
    assert.match(h1, /^Next: keep turning — the azimuth sectors (\d+–\d+°, )*\d+–\d+° are still empty\.$/);
    assert.equal(await page.locator('#serial [data-testid="capture-ready"]').getAttribute('data-ready'), 'false');
    assert.ok(await page.locator('[data-testid="live-tilt"]').isVisible() && !(await page.locator('[data-testid="live-fit"]').isVisible()), 'the turn shows the live tilt, not the attitudes\' estimate');
    await page.click('[data-testid="serial-connect"]');
    await waitCount(360);
    await page.waitForFunction(() => document.querySelector('#serial [data-testid="capture-ready"]').dataset.ready === 'true', null, { timeout: T });
    assert.equal(await text(page, 'live-sectors'), '12');
    assert.match(await page.locator('#serial [data-testid="capture-ready"]').textContent(), /^Ready \(live tilt\): all 12 sectors of azimuth/);
    const theta = Number(await text(page, 'live-theta')), sd = Number(await text(page, 'live-theta-sd'));
    const phi = Number(await text(page, 'live-phi')), psd = Number(await text(page, 'live-phi-sd'));
    console.log(`     full turn: θ ${theta} ± ${sd}°, φ ${phi} ± ${psd}°, Bz spread ${await text(page, 'live-bz-std')} nT`);
    assert.ok(Math.abs(theta - truth.thetaDeg) < 3 * sd + 1e-4 && Math.abs(phi - truth.phiDeg) < 3 * psd + 1e-4, 'the live tilt is the truth within 3σ');
    assert.ok(Number(await text(page, 'live-bz-std')) < 1, 'the simulated base is level and still (0.5 nT noise)');
    await shotOf(page, '#serial', '10-guided-turn-ready.png');
    await s.close();
  });

  await test('guided: the planner shows the predicted σ of every parameter (30 simulated sessions in the worker)', async () => {
    for (const [size, viewport] of VIEWPORTS) {
      const s = await open(undefined, { viewport });
      const { page } = s;
      const plan = async (model, attitudes, noise) => {
        await page.fill('[data-testid="plan-attitudes"]', String(attitudes));
        await page.fill('[data-testid="plan-noise"]', String(noise));
        await page.selectOption('[data-testid="plan-model"]', model);
        const t0 = Date.now();
        await page.click('[data-testid="plan-run"]');
        await page.waitForSelector('[data-testid="plan-result"][data-done="true"]', { timeout: 60000 });
        const rows = await page.locator('[data-testid="plan-result"] tr[data-param]').evaluateAll((trs) => trs.map((tr) => ({
          name: tr.dataset.param, spread: tr.children[1].textContent, reported: tr.children[2].textContent,
        })));
        assert.equal(await page.locator('[data-testid="plan-result"]').getAttribute('data-runs'), '30');
        console.log(`     ${size} plan ${model}, ${attitudes} attitudes, ${noise} nT (${Date.now() - t0} ms): ${rows.map((r) => `${r.name} ${r.spread} (reported ${r.reported})`).join('; ')}`);
        return rows;
      };
      const a = await plan('angles', 200, 1);
      assert.deepEqual(a.map((r) => r.name), ['alpha_deg', 'beta_deg', 'gamma_deg']);
      for (const r of a) {
        const spread = parseFloat(r.spread), reported = parseFloat(r.reported);
        assert.ok(spread > 0 && reported > 0, `${r.name}: σ shown`);
        // the reported σ and the Monte Carlo spread of 30 fits agree (30 fits: within a factor 1.6)
        assert.ok(spread / reported < 1.6 && reported / spread < 1.6, `${r.name}: spread ${spread} vs reported ${reported}`);
      }
      const f = await plan('full', 300, 2);
      assert.deepEqual(f.map((r) => r.name), ['alpha_deg', 'beta_deg', 'gamma_deg', 'kx', 'ky', 'ox_nt', 'oy_nt', 'oz_nt']);
      for (const r of f) assert.match(r.spread, /^\d/, `${r.name}: ${r.spread}`);
      assert.ok(await overflow(page) <= 0, `the page is ${await overflow(page)}px wider than the viewport`);
      await shotOf(page, '#plan', `11-plan-${size}.png`);
      await s.close();
    }
  });

  await test('guided: the printed certificate names the calibration (ID, identity, UTC issue, inputs), states u and U (k, ν) rounded to u, and says the example missed its targets', async () => {
    const s = await open(undefined, { init: stubPrint });
    const { page } = s;
    const set = async (id, v) => { await page.fill(`[data-testid="${id}"]`, v); await page.locator(`[data-testid="${id}"]`).dispatchEvent('change'); };
    await set('sensor-name', 'FG-17 #0042');
    await page.click('[data-testid="cert-fields"] summary');
    await set('sensor-make', 'Acme');
    await set('sensor-model', 'FG-3');
    await set('cert-laboratory', 'Field lab 2');
    await set('cert-operator', 'A. Operator');
    await set('cert-authorized-by', 'B. Chief');
    await set('level-u-deg', '0.01');
    await page.click('[data-testid="load-example"]');
    await waitResults(page);
    await page.click('[data-testid="print-certificate"]');
    assert.equal(await page.evaluate(() => window.__printed), 1, 'window.print() was called');
    assert.match(await text(page, 'cert-id'), /^[0-9a-f]{16}$/);
    assert.equal(await text(page, 'cert-sensor-type'), 'Acme FG-3');
    assert.equal(await text(page, 'cert-sensor'), 'FG-17 #0042');
    assert.equal(await text(page, 'cert-laboratory-out'), 'Field lab 2');
    assert.match(await text(page, 'cert-date'), /^20\d\d-\d\d-\d\d \d\d:\d\d:\d\d UTC$/);
    assert.match(await text(page, 'cert-inputs'), /^the paper's Table 1 \(example\) \(\d+ bytes, SHA-256 [0-9a-f]{16}…\); the paper's Table 2 \(example\) \(\d+ bytes, SHA-256 [0-9a-f]{16}…\)$/);
    assert.match(await text(page, 'cert-reference'), /none: the gains are relative to Z/);
    // α with u to two significant digits and the value to the same place; U with its k and ν
    const alpha = [await text(page, 'cert-alpha-value'), await text(page, 'cert-alpha-u'), await text(page, 'cert-alpha-U')];
    assert.match(alpha[0], /^0\.59\d\d?°$/, `α ${alpha}`);
    assert.match(alpha[1], /^0\.0\d\d?°$/, `u(α) ${alpha}`);
    const places = (x) => (x.replace('°', '').split('.')[1] || '').length;
    assert.equal(places(alpha[0]), places(alpha[1]), `α and u(α) to the same place: ${alpha}`);
    const cert = await page.locator('#certificate').textContent();
    assert.match(cert, /U \(k = 2\.\d\d, ν = 1\d, ≈95 %\)/);
    assert.match(cert, /θ and φ are measured against the turn axis; the base's levelness \(u 0\.01°\) is in their u/);
    // the example's 20 attitudes miss the coverage target: said, never "Not ready yet", never the live estimate
    assert.match(await text(page, 'cert-ready'), /^Targets not met: coverage \d+ % of the directions \(target 80 %, not met\); σ α /);
    assert.doesNotMatch(cert, /Not ready yet|Live estimate|±1σ/);
    assert.equal(await text(page, 'cert-statement'), 'The expanded uncertainty U is the standard uncertainty u multiplied by the coverage factor k, which for a t-distribution with ν degrees of freedom gives a coverage probability of about 95 %.');
    assert.equal(await text(page, 'cert-operator-out'), 'A. Operator');
    assert.equal(await text(page, 'cert-authorized-out'), 'B. Chief');
    await page.emulateMedia({ media: 'print' });
    for (const hidden of ['[data-testid="ortho-live"]', '#ortho-ready', '#cert-fields']) {
      assert.equal(await page.locator(hidden).first().isVisible(), false, `${hidden} is printed`);
    }
    await shot(page, '14-certificate-print-1366.png');
    await page.emulateMedia({ media: 'screen' });
    console.log(`     certificate ${await text(page, 'cert-id')}: α ${alpha[0]}, u ${alpha[1]}, U ${alpha[2]}; ${(await text(page, 'cert-ready')).slice(0, 60)}…`);
    await s.close();
  });

  await test('guided: every fit is kept in the history with sensor and site; it survives a reload; two side by side; a chart; export and import round-trip; the certificate prints', async () => {
    const s = await open(undefined, { init: stubPrint });
    const { page } = s;
    const entries = () => page.locator('[data-testid="history-entry"]').count();
    assert.equal(await entries(), 0);
    await page.fill('[data-testid="sensor-name"]', 'FG-17 #0042');
    await page.locator('[data-testid="sensor-name"]').dispatchEvent('change');
    await page.fill('[data-testid="site"]', '52.38, 13.06');
    await page.locator('[data-testid="site"]').dispatchEvent('change');
    assert.match(await text(page, 'field-sense'), /down at the site \(inclination 6\d\.\d°/);
    await page.click('[data-testid="load-example"]');
    await waitResults(page);
    await page.waitForFunction(() => document.querySelectorAll('[data-testid="history-entry"]').length === 1, null, { timeout: T });
    // a second fit, by the paper's gradient search: slightly other figures
    await page.selectOption('[data-testid="ortho-method"]', 'paper-cg');
    await page.click('[data-testid="run"]');
    await waitResults(page);
    await page.waitForFunction(() => document.querySelectorAll('[data-testid="history-entry"]').length === 2, null, { timeout: T });
    const first = await page.locator('[data-testid="history-entry"]').first().textContent();
    assert.match(first, /FG-17 #0042/);
    assert.match(first, /52\.38, 13\.06/);
    assert.match(first, /0\.597\d/);

    // the certificate: print view with sensor, site, date, parameters, spreads, warnings, charts
    await page.click('[data-testid="print-certificate"]');
    assert.equal(await page.evaluate(() => window.__printed), 1, 'window.print() was called');
    assert.equal(await text(page, 'cert-sensor'), 'FG-17 #0042');
    assert.equal(await text(page, 'cert-site'), '52.38, 13.06');
    await page.emulateMedia({ media: 'print' });
    for (const hidden of ['#serial', '#session', '#plan', '#history-card', '#output', '#run-box', '.drop', '#ortho-method']) {
      assert.equal(await page.locator(hidden).first().isVisible(), false, `${hidden} is printed`);
    }
    for (const shown of ['#certificate', '[data-testid="params"]', '#spreads-body', '[data-testid="warnings"]', '[data-testid="chart-magnitude"] canvas', '[data-testid="chart-bz"] canvas']) {
      assert.ok(await page.locator(shown).first().isVisible(), `${shown} is not printed`);
    }
    await shot(page, '12-certificate-print-1366.png');
    await page.setViewportSize({ width: 390, height: 844 });
    await shot(page, '12-certificate-print-phone-390x844.png');
    await page.emulateMedia({ media: 'screen' });
    await page.setViewportSize({ width: 1366, height: 768 });

    // a reload: the history and the sensor name stay
    await page.reload();
    await page.waitForSelector('body[data-ready="true"]', { timeout: T });
    await page.waitForFunction(() => document.querySelectorAll('[data-testid="history-entry"]').length === 2, null, { timeout: T });
    assert.equal(await page.inputValue('[data-testid="sensor-name"]'), 'FG-17 #0042');
    assert.equal(await page.inputValue('[data-testid="site"]'), '52.38, 13.06');
    // two side by side, with their differences
    await page.click('#history-h'); // the history is behind its disclosure: open it, as a user would
    const boxes = page.locator('[data-testid="history-entry"] input[type=checkbox]');
    await boxes.nth(0).check();
    await boxes.nth(1).check();
    await page.waitForSelector('[data-testid="history-compare-table"]', { timeout: T });
    const dAlpha = await text(page, 'history-diff-alpha_deg');
    const number = /^(0|-?\d+\.\d{5}|-?\d\.\de-\d+)$/;
    assert.match(dAlpha, number);
    assert.match(await text(page, 'history-diff-theta_deg'), number);
    assert.ok(await page.locator('[data-testid="history-chart"] canvas').count() > 0, 'no history chart');
    assert.equal(await page.locator('[data-testid="history-chart"]').getAttribute('data-samples'), '2');
    console.log(`     history: 2 fits of FG-17 #0042 kept through a reload; α later − earlier ${dAlpha}°`);
    await shotOf(page, '#history-card', '13-history-1366.png');

    // export, then import into a fresh browser profile, twice: no duplicates
    const exp = await downloadText(page, 'history-export');
    const body = JSON.parse(exp.text);
    assert.equal(body.format, 'fluxcal-history/1');
    assert.equal(body.calibrations.length, 2);
    for (const c of body.calibrations) { assert.equal(c.doc.format, 'fluxcal/2'); assert.equal(c.sensor, 'FG-17 #0042'); }
    await s.close();

    const t = await open(undefined, { viewport: { width: 390, height: 844 } });
    assert.equal(await t.page.locator('[data-testid="history-entry"]').count(), 0);
    await t.page.setInputFiles('[data-testid="history-import"]', exp.file);
    await t.page.waitForFunction(() => /2 calibrations added, 0 already here/.test(document.querySelector('[data-testid="history-status"]').textContent), null, { timeout: T });
    assert.equal(await t.page.locator('[data-testid="history-entry"]').count(), 2);
    await t.page.setInputFiles('[data-testid="history-import"]', exp.file);
    await t.page.waitForFunction(() => /0 calibrations added, 2 already here/.test(document.querySelector('[data-testid="history-status"]').textContent), null, { timeout: T });
    assert.equal(await t.page.locator('[data-testid="history-entry"]').count(), 2);
    // the imported history is the exported one, and survives a reload too
    await t.page.reload();
    await t.page.waitForSelector('body[data-ready="true"]', { timeout: T });
    await t.page.waitForFunction(() => document.querySelectorAll('[data-testid="history-entry"]').length === 2, null, { timeout: T });
    const ids = await t.page.locator('[data-testid="history-entry"]').evaluateAll((trs) => trs.map((tr) => tr.dataset.id).sort());
    assert.deepEqual(ids, body.calibrations.map((c) => c.id).sort());
    await t.page.click('#history-h');
    const boxes2 = t.page.locator('[data-testid="history-entry"] input[type=checkbox]');
    await boxes2.nth(0).check();
    await boxes2.nth(1).check();
    await t.page.waitForSelector('[data-testid="history-compare-table"]', { timeout: T });
    assert.ok(await overflow(t.page) <= 0, `the page is ${await overflow(t.page)}px wider than the viewport`);
    await shotOf(t.page, '#history-card', '13-history-phone-390x844.png');
    // a file that is not a history is refused in plain words
    const bad = path.join(art, 'not-a-history.json');
    await writeFile(bad, JSON.stringify({ format: 'fluxcal/1' }));
    await t.page.setInputFiles('[data-testid="history-import"]', bad);
    await t.page.waitForSelector('[data-testid="error"]:not([hidden])', { timeout: T });
    assert.match(await text(t.page, 'error'), /^History: not-a-history\.json is not a fluxcal history/);
    await t.close();
  });
}
