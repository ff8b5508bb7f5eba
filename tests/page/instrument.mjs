// The page as a field instrument (issue 26): the task's spine, the answer brought to the user
// (announced, focused, in view), Tab counts, a phone at 390 and 320 px, touch targets, messages
// in their moment, and axe-core's WCAG 2.1 AA rules with zero violations in four states (fresh,
// after the example's fit, during a serial capture, at 390 px after a fit). Screenshots of each
// state at 1366×768 and 390×844 go to target/page-artifacts/26-*.png.
// Run by tests/page/run.mjs, which passes its helpers.
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import assert from 'node:assert/strict';
import { nodePkg } from './harness.mjs';

const VIEWPORTS = [['1366', { width: 1366, height: 768 }], ['390', { width: 390, height: 844 }]];
/** The Tab stops allowed (issue 26): from a fresh load to step 1's file input, and from the example button to Fit. */
const MAX_TABS_TO_FILE = 6;
const MAX_TABS_EXAMPLE_TO_FIT = 12;
const TOUCH_PX = 44;

/** Init script: navigator.serial with one port that plays `lines` slowly (a stand-in sensor), and keeps the port open. */
function slowSerial({ lines, perChunk }) {
  const enc = new TextEncoder();
  const port = {
    async open() {},
    get readable() {
      let i = 0;
      return this._r ||= new ReadableStream({
        async pull(ctrl) {
          await new Promise((r) => setTimeout(r, 20));
          const part = [];
          for (let k = 0; k < perChunk; k++) part.push(lines[(i++) % lines.length]);
          ctrl.enqueue(enc.encode(part.map((l) => `${l}\n`).join('')));
        },
      });
    },
    writable: null,
    async close() {},
    getInfo() { return { usbVendorId: 0x1234, usbProductId: 0x5678 }; },
    addEventListener() {}, removeEventListener() {},
  };
  Object.defineProperty(navigator, 'serial', {
    value: { async requestPort() { return port; }, async getPorts() { return []; }, addEventListener() {}, removeEventListener() {} },
    configurable: true,
  });
}

export default async function instrument({ test, open, root, art, T, waitResults }) {
  const axeSource = await readFile(path.join(root, 'node_modules', 'axe-core', 'axe.min.js'), 'utf8');
  /** axe-core's WCAG 2.0/2.1 A and AA rules on the page as it is: the violations, each with its nodes. */
  const axe = async (page) => {
    await page.evaluate(axeSource); // (evaluated by the test, not loaded by the page: the page's CSP stays)
    return page.evaluate(async () => {
      const r = await window.axe.run(document, { runOnly: { type: 'tag', values: ['wcag2a', 'wcag2aa', 'wcag21a', 'wcag21aa'] } });
      return r.violations.map((v) => `${v.id} (${v.impact}): ${v.nodes.slice(0, 4).map((n) => n.target.join(' ')).join(', ')}`);
    });
  };
  const heights = {};
  const pageSize = (page) => page.evaluate(() => ({ height: document.documentElement.scrollHeight, overflow: document.documentElement.scrollWidth - window.innerWidth }));
  const shot = (page, name) => page.screenshot({ path: path.join(art, `26-${name}.png`) });
  /** Tab from where the focus is until `id` has it; the number of presses (or Infinity after `max + 10`). */
  const tabsTo = async (page, id, max) => {
    for (let n = 1; n <= max + 10; n++) {
      await page.keyboard.press('Tab');
      if (await page.evaluate((want) => document.activeElement && document.activeElement.id === want, id)) return n;
    }
    return Infinity;
  };
  const inView = (page, sel) => page.locator(sel).evaluate((e) => {
    const r = e.getBoundingClientRect();
    return r.width > 0 && r.height > 0 && r.top >= -1 && r.left >= -1 && r.bottom <= window.innerHeight + 1 && r.right <= window.innerWidth + 1;
  });

  for (const [size, viewport] of VIEWPORTS) {
    await test(`instrument (${size}): fresh, each step's primary action in view; the example's answer announced, focused and in view; no "not ready" beside it; axe clean`, async () => {
      const s = await open(undefined, { viewport });
      const { page } = s;
      heights[`${size} fresh`] = (await pageSize(page)).height;
      // connect or load: both in view without scrolling
      for (const sel of ['[data-testid="serial-connect"]', '[data-testid="ortho-file"]', '[data-testid="load-example"]']) {
        assert.ok(await inView(page, sel), `${sel} is in view on a fresh page at ${size}`);
      }
      assert.deepEqual(await axe(page), [], 'axe, fresh');
      await shot(page, `${size}-fresh`);
      if (size === '1366') {
        // the skip link is the first stop, and it shows when it has the focus
        await page.keyboard.press('Tab');
        assert.equal(await page.evaluate(() => document.activeElement.className), 'skip-link');
        assert.ok(await page.locator('.skip-link').isVisible(), 'the skip link shows when it has the focus');
        const n = 1 + await tabsTo(page, 'ortho-file', MAX_TABS_TO_FILE);
        console.log(`     Tab stops from a fresh load to step 1's file input: ${n}`);
        assert.ok(n <= MAX_TABS_TO_FILE, `${n} Tab stops to step 1's file input`);
      }
      await page.click('[data-testid="load-example"]');
      await waitResults(page);
      // the answer: announced in a role=status line, its heading focused and in view
      const summary = page.locator('[data-testid="result-summary"]');
      assert.equal(await summary.getAttribute('role'), 'status');
      const said = await summary.textContent();
      console.log(`     ${size}: announced "${said}"`);
      assert.match(said, /^α 0\.59\d+° ± 0\.0\d+°, β -0\.78\d+° ± 0\.0\d+°, γ -0\.10\d+° ± 0\.0\d+°; θ 0\.312\d+° ± 0\.000\d+°, φ -0\.093\d+° ± 0\.000\d+°; \|B\| std 269\.8 → 37\.5 nT, Bz std 124\.9 → 0\.7 nT$/);
      assert.equal(await page.evaluate(() => document.activeElement.id), 'result-h', 'the result heading has the focus');
      assert.ok(await inView(page, '#result-h'), `the result heading is in view: ${JSON.stringify(await page.locator('#result-h').evaluate((e) => [e.getBoundingClientRect().top, window.scrollY, innerHeight]))}`);
      assert.equal(await page.locator('[data-testid="error"]').getAttribute('role'), 'alert', 'errors are alerts');
      // messages of their moment: after the fit, what the fit shows, never "not ready" or a coverage hint beside it
      const gate = await page.locator('#ortho-ready').textContent();
      assert.doesNotMatch(gate, /Not ready/);
      assert.match(gate, /^What this fit shows: coverage 13 % of the directions \(target 80 %, not met\); σ α 0\.029° \(target 0\.005°, not met\)/);
      assert.equal(await page.locator('#ortho-coverage-hint').textContent(), '');
      assert.match(await page.locator('[data-testid="fit-verdict"]').textContent(), /^Step 1: coverage 13 % .*Step 2 meets its targets: 12 of 12 sectors of 30° of azimuth covered; σ θ /);
      assert.equal(await page.locator('[data-testid="task-result"]').textContent(), 'done');
      if (size === '1366') {
        // (Fit is disabled until there are samples: counted with the example's samples loaded)
        await page.focus('[data-testid="load-example"]');
        const m = await tabsTo(page, 'run', MAX_TABS_EXAMPLE_TO_FIT);
        console.log(`     Tab stops from the example button to Fit: ${m}`);
        assert.ok(m <= MAX_TABS_EXAMPLE_TO_FIT, `${m} Tab stops from the example button to Fit`);
        await page.focus('#result-h');
      }
      const { height, overflow } = await pageSize(page);
      heights[`${size} after the example`] = height;
      assert.ok(overflow <= 0, `the page is ${overflow} px wider than ${size}`);
      assert.deepEqual(await axe(page), [], `axe, after the example's fit at ${size}`);
      await shot(page, `${size}-result`);
      if (size === '390') {
        // touch targets: every visible button, select, input and disclosure at least 44 px high
        const small = await page.evaluate((px) => [...document.querySelectorAll('button, select, input:not([type=checkbox]):not([type=radio]), summary, .tasks a')]
          .filter((e) => e.getClientRects().length && getComputedStyle(e).visibility !== 'hidden')
          .map((e) => [e.id || e.textContent.trim().slice(0, 30) || e.tagName, Math.round(e.getBoundingClientRect().height)])
          .filter(([, h]) => h < px), TOUCH_PX);
        assert.deepEqual(small, [], `touch targets under ${TOUCH_PX} px: ${JSON.stringify(small)}`);
      }
      // the history, opened
      await page.click('#history-box > summary');
      await page.locator('#history-card').scrollIntoViewIfNeeded();
      await shot(page, `${size}-history`);
      await s.close();
    });
  }

  await test('instrument (320): after a fit nothing is wider than the screen; the firmware matrix and every parameter row are whole', async () => {
    const s = await open(undefined, { viewport: { width: 320, height: 640 } });
    const { page } = s;
    await page.click('[data-testid="load-example"]');
    await waitResults(page);
    const { overflow } = await pageSize(page);
    assert.ok(overflow <= 0, `the page is ${overflow} px wider than 320`);
    const clipped = await page.evaluate(() => [...document.querySelectorAll('#matrix-box td, #params-body td, #spreads-body td')]
      .filter((e) => e.getClientRects().length && e.textContent.trim())
      .filter((e) => { const r = e.getBoundingClientRect(); return r.left < 0 || r.right > window.innerWidth + 0.5; })
      .map((e) => e.textContent));
    assert.deepEqual(clipped, [], 'cells outside the screen at 320 px');
    const box = await page.locator('#matrix-box').evaluate((e) => e.scrollWidth - e.clientWidth);
    assert.ok(box <= 0, `the matrix box scrolls by ${box} px`);
    await page.locator('#matrix-box').scrollIntoViewIfNeeded();
    await page.screenshot({ path: path.join(art, '26-320-matrix.png') });
    await s.close();
  });

  const pkg = await nodePkg();
  const sim = pkg.simulate({ samples: 400, seed: 3, noiseNt: 1 });
  const lines = Array.from(sim.x, (x, i) => `${x.toFixed(3)},${sim.y[i].toFixed(3)},${sim.z[i].toFixed(3)}`);
  const table2 = (await readFile(path.join(root, 'data', 'paper_table2.csv'), 'utf8')).split('\n').filter((l) => /^-?\d/.test(l));
  for (const [size, viewport] of VIEWPORTS) {
    await test(`instrument (${size}): during a serial capture the live view is in its step with big numbers, axe clean; a level turn has its own`, async () => {
      const s = await open(undefined, { viewport, init: slowSerial, initArg: { lines, perChunk: 8 } });
      const { page } = s;
      await page.click('[data-testid="serial-connect"]');
      await page.waitForFunction(() => Number(document.querySelector('[data-testid="serial-count"]').textContent) > 150
        && document.querySelector('[data-testid="live-alpha"]').textContent !== '—', null, { timeout: T });
      // the live view follows step 1's card, on the screen as in the Tab order, and its numbers are big
      assert.equal(await page.evaluate(() => document.getElementById('step-ortho').nextElementSibling.id), 'serial');
      const [ortho, live, tilt] = await page.evaluate(() => ['step-ortho', 'serial', 'step-tilt'].map((id) => document.getElementById(id).getBoundingClientRect().top));
      assert.ok(ortho < live && live < tilt, `step 1 at ${ortho} px, the live view at ${live} px, step 2 at ${tilt} px`);
      const fontPx = await page.locator('#live-alpha').evaluate((e) => parseFloat(getComputedStyle(e.closest('dd')).fontSize));
      assert.ok(fontPx >= 20, `the live numbers are ${fontPx} px`);
      assert.equal(await page.locator('[data-testid="task-source"]').textContent(), 'capturing');
      await page.locator('#serial').scrollIntoViewIfNeeded();
      // paused (still connected, the port open): the charts are not redrawn under axe's feet
      await page.click('[data-testid="serial-pause"]');
      assert.deepEqual(await axe(page), [], `axe, during a serial capture at ${size}`);
      await shot(page, `${size}-live-capture`);
      await page.click('[data-testid="serial-stop"]');
      await page.click('[data-testid="serial-discard"]');
      await s.close();
      // a level turn: the live view follows step 2's card, with the live tilt
      const t = await open(undefined, { viewport, init: slowSerial, initArg: { lines: table2, perChunk: 2 } });
      await t.page.selectOption('[data-testid="serial-purpose"]', 'tilt');
      await t.page.click('[data-testid="serial-connect"]');
      await t.page.waitForFunction(() => Number(document.querySelector('[data-testid="serial-count"]').textContent) > 40, null, { timeout: T });
      assert.equal(await t.page.evaluate(() => document.getElementById('step-tilt').nextElementSibling.id), 'serial');
      assert.ok(await t.page.locator('[data-testid="live-tilt"]').isVisible());
      assert.equal(await t.page.locator('[data-testid="serial-use-tilt"]').getAttribute('class'), 'primary', 'the turn\'s primary action is "Use for step 2"');
      await t.page.locator('#serial').scrollIntoViewIfNeeded();
      await t.page.screenshot({ path: path.join(art, `26-${size}-live-turn.png`) });
      await t.page.click('[data-testid="serial-stop"]');
      await t.close();
    });
  }
  await test('instrument: page heights', async () => {
    console.log(`     page heights: ${Object.entries(heights).map(([k, v]) => `${k} ${v} px`).join('; ')}`);
    assert.ok(Object.keys(heights).length >= 4, 'the heights were measured');
  });
}
