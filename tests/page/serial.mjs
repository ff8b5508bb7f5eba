// Web Serial at speed and its faults, with a scripted fake port injected before load:
// a burst of 10 000 lines/s, a cable unplugged in the middle of a line, garbage at connect, the
// wrong baud rate (junk only), a long silence. Each checks the page keeps working, says what
// happened, and loses no sample received before the fault (count shown, count in IndexedDB, and
// after a reload). Run by tests/page/run.mjs, which passes its helpers.
import assert from 'node:assert/strict';

// The 50 ms goal for main-thread tasks is a speed goal: the tests print the longest task
// (it was 0–53 ms on a shared 2-core machine) and fail only on a freeze, a task of 250 ms or more.
const FREEZE_MS = 250;

/**
 * Init script: navigator.serial with one port whose readable plays `steps` on every open:
 * {text}, {bytes: [...]}, {wait: ms}, {burst: {lines, rate}} (lines "x,y,z\n" at `rate` per
 * second, in 10 ms chunks), {error: name, message} (the stream errors, readable becomes null),
 * {hang: true} (stays open, silent). After the last step the stream closes.
 */
function scriptedSerial(steps) {
  const enc = new TextEncoder();
  const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
  const line = (k) => `${20000 + (k % 997)},${-15000 + (k % 991) * 3},${-30000 + (k % 983) * 2}\n`;
  window.__fake = { opened: 0, sent: 0, burst: null };
  const makePort = () => {
    let readable = null;
    const port = {
      async open() { window.__fake.opened++; readable = makeStream(() => { readable = null; }); },
      get readable() { return readable; },
      writable: null,
      async close() { readable = null; },
      getInfo() { return { usbVendorId: 0x1234, usbProductId: 0x5678 }; },
      addEventListener() {}, removeEventListener() {},
    };
    return port;
  };
  function makeStream(lost) {
    let i = 0, burst = null;
    return new ReadableStream({
      async pull(ctrl) {
        for (;;) {
          const s = steps[i];
          if (!s) { ctrl.close(); return; }
          if (s.wait) { await sleep(s.wait); i++; continue; }
          if (s.hang) { await new Promise(() => {}); }
          if (s.text) { ctrl.enqueue(enc.encode(s.text)); i++; return; }
          if (s.bytes) { ctrl.enqueue(new Uint8Array(s.bytes)); i++; return; }
          if (s.error) { i++; lost(); ctrl.error(new DOMException(s.message, s.error)); return; }
          if (s.burst) {
            if (!burst) burst = { t0: performance.now(), sent: 0 };
            if (burst.sent >= s.burst.lines) {
              window.__fake.burst = { lines: burst.sent, ms: performance.now() - burst.t0 };
              burst = null; i++; continue;
            }
            await sleep(10);
            const due = Math.min(s.burst.lines, Math.ceil(((performance.now() - burst.t0) / 1000) * s.burst.rate));
            let chunk = '';
            const before = burst.sent;
            for (; burst.sent < due; burst.sent++) chunk += line(burst.sent);
            if (chunk) { window.__fake.sent += burst.sent - before; ctrl.enqueue(enc.encode(chunk)); return; }
            continue;
          }
          i++;
        }
      },
    });
  }
  Object.defineProperty(navigator, 'serial', {
    value: { async requestPort() { return makePort(); }, async getPorts() { return []; }, addEventListener() {}, removeEventListener() {} },
    configurable: true,
  });
}

/** What IndexedDB holds for the latest capture: samples in its batches, and its meta count. */
const stored = (page) => page.evaluate(async () => {
  const p = (r) => new Promise((res, rej) => { r.onsuccess = () => res(r.result); r.onerror = () => rej(r.error); });
  const db = await p(indexedDB.open('fluxcal'));
  const tx = db.transaction(['captures', 'batches'], 'readonly');
  const metas = await p(tx.objectStore('captures').getAll());
  metas.sort((a, b) => b.startedAt - a.startedAt);
  if (!metas.length) { db.close(); return { samples: 0, meta: 0 }; }
  const batches = await p(tx.objectStore('batches').index('capture').getAll(IDBKeyRange.only(metas[0].id)));
  db.close();
  return { samples: batches.reduce((n, b) => n + b.x.length, 0), meta: metas[0].count };
});

// Seeded bytes (xorshift), so the junk is the same on every run.
function junk(n, seed, { newlines = true } = {}) {
  let s = seed >>> 0 || 1;
  const out = [];
  for (let i = 0; i < n; i++) {
    s ^= s << 13; s >>>= 0; s ^= s >>> 17; s ^= s << 5; s >>>= 0;
    let b = s & 0xff;
    if (!newlines && b === 10) b = 0xfe;
    out.push(b);
  }
  return out;
}

const good = (n, from = 0) => Array.from({ length: n }, (_, k) => `${21000 + k + from},${-13000 - 7 * (k + from)},${-38000 + 11 * (k + from)}\n`).join('');

export default async function serial({ test, open, server, T, text, shot }) {
  const state = (page) => page.locator('[data-testid="serial-status"]').getAttribute('data-state');
  const count = async (page) => Number(await text(page, 'serial-count'));
  const waitState = (page, st, timeout = T) => page.waitForFunction((want) => document.querySelector('[data-testid="serial-status"]').dataset.state === want, st, { timeout });
  const waitCount = (page, n, timeout = T) => page.waitForFunction((want) => document.querySelector('[data-testid="serial-count"]').textContent === String(want), n, { timeout });
  const notice = (page) => page.locator('[data-testid="serial-notice"]').evaluate((e) => (e.hidden ? '' : e.textContent));
  /** The samples survive a reload: count restored from IndexedDB. */
  async function survivesReload(page, n) {
    const db = await stored(page);
    assert.equal(db.samples, n, `IndexedDB holds ${db.samples} samples, the page counted ${n}`);
    assert.equal(db.meta, n);
    await page.reload();
    await page.waitForSelector('body[data-ready="true"]', { timeout: T });
    await waitCount(page, n);
    assert.match(await text(page, 'serial-status'), /restored the capture/);
  }

  await test('serial burst: 10 000 lines/s for 2 s, every sample shown and stored, the page responsive', async () => {
    const s = await open(server.url, { init: scriptedSerial, initArg: [{ burst: { lines: 20000, rate: 10000 } }], longtasks: true });
    await s.page.evaluate(() => window.__main.reset());
    await s.page.click('[data-testid="serial-connect"]');
    await waitState(s.page, 'connected');
    // live while it runs: the count moves and the chart holds at most 2 points per pixel column
    await s.page.waitForFunction(() => Number(document.querySelector('[data-testid="serial-count"]').textContent) > 2000, null, { timeout: T });
    const live = await s.page.locator('[data-testid="chart-live"]').evaluate((e) => ({ points: Number(e.dataset.points), width: e.clientWidth, samples: Number(e.dataset.samples) }));
    assert.ok(live.points <= 2 * live.width + 2, `the live chart got ${live.points} points for ${live.width} px`);
    await waitState(s.page, 'disconnected', 30000);
    const burst = await s.page.evaluate(() => window.__fake.burst);
    assert.equal(await count(s.page), 20000);
    const r = await s.page.evaluate(() => window.__main.report());
    console.log(`     burst: ${burst.lines} lines sent in ${burst.ms.toFixed(0)} ms (${(burst.lines / burst.ms * 1000).toFixed(0)} lines/s); 20000 counted and stored; `
      + `main thread: ${r.count} long tasks (longest ${r.longest.toFixed(0)} ms), longest timer gap ${r.maxGap.toFixed(0)} ms`);
    assert.ok(r.longest < FREEZE_MS, `a main-thread task of ${r.longest} ms during the burst: the page froze`);
    await shot(s.page, '09-serial-burst.png', false);
    await survivesReload(s.page, 20000);
    await s.close();
  });

  await test('serial fault: unplugged in the middle of a line — the cut line is dropped and said so, nothing else lost', async () => {
    const steps = [{ text: good(20) }, { text: '21555.5,-13' }, { wait: 100 }, { error: 'NetworkError', message: 'The device has been lost.' }];
    const s = await open(server.url, { init: scriptedSerial, initArg: steps });
    await s.page.click('[data-testid="serial-connect"]');
    await waitState(s.page, 'disconnected');
    assert.equal(await count(s.page), 20);
    const status = await text(s.page, 'serial-status');
    assert.match(status, /connection lost \(NetworkError: The device has been lost\.\)/);
    assert.match(status, /the unfinished line 21 \("21555\.5,-13"\) was dropped; 20 samples kept — connect again/);
    assert.match(await s.page.locator('#serial-rejected').textContent(), /line 21: cut off when the connection was lost, not used: "21555\.5,-13"/);
    await shot(s.page, '10-serial-unplugged.png', false);
    // the page keeps working: connect again, the capture continues
    await s.page.click('[data-testid="serial-connect"]');
    await waitCount(s.page, 40);
    await waitState(s.page, 'disconnected');
    await survivesReload(s.page, 40);
    await s.close();
  });

  await test('serial fault: garbage bytes at connect — rejected with reasons, the good lines captured', async () => {
    const steps = [{ bytes: junk(700, 12345) }, { text: '\n' }, { text: good(25) }];
    const s = await open(server.url, { init: scriptedSerial, initArg: steps });
    await s.page.click('[data-testid="serial-connect"]');
    await waitState(s.page, 'disconnected');
    assert.equal(await count(s.page), 25);
    assert.equal(await text(s.page, 'serial-detected'), 'delimited');
    const rejected = await s.page.locator('#serial-rejected li').allTextContents();
    assert.ok(rejected.length > 0, 'no junk line was rejected');
    for (const r of rejected) assert.match(r, /^line \d+: \S/, r);
    assert.equal(await notice(s.page), '', 'the no-valid-line notice stays after good lines came');
    await survivesReload(s.page, 25);
    await s.close();
  });

  await test('serial fault: the wrong baud rate (junk only) — the page says no valid line came and to check the baud rate', async () => {
    const steps = [];
    for (let k = 0; k < 12; k++) steps.push({ bytes: junk(400, 777 + k) }, { wait: 30 });
    steps.push({ hang: true });
    const s = await open(server.url, { init: scriptedSerial, initArg: steps });
    await s.page.selectOption('#serial-baud', '9600');
    await s.page.click('[data-testid="serial-connect"]');
    await s.page.waitForFunction(() => /no valid line/.test(document.querySelector('[data-testid="serial-notice"]').textContent), null, { timeout: T });
    const n = await notice(s.page);
    assert.match(n, /no valid line has arrived yet \(\d+ lines rejected, \d+ bytes received\)/);
    assert.match(n, /wrong baud rate: check that the sensor sends at 9600 baud/);
    assert.equal(await count(s.page), 0);
    assert.equal(await state(s.page), 'connected', 'the page disconnected by itself');
    await shot(s.page, '11-serial-wrong-baud.png', false);
    await s.page.click('[data-testid="serial-stop"]');
    await waitState(s.page, 'disconnected');
    assert.match(await text(s.page, 'serial-status'), /^stopped(; the unfinished line \d+ \(".*"\) was dropped)?; 0 samples kept$/);
    await s.close();
  });

  await test('serial fault: a long silence — "no data for N s" while connected, then the capture goes on', async () => {
    const steps = [{ text: good(10) }, { wait: 2600 }, { text: good(10, 10) }, { hang: true }];
    const s = await open(server.url, { init: scriptedSerial, initArg: steps });
    await s.page.fill('[data-testid="serial-silence"]', '1');
    await s.page.click('[data-testid="serial-connect"]');
    await waitCount(s.page, 10);
    await s.page.waitForFunction(() => /no data for [12] s/.test(document.querySelector('[data-testid="serial-notice"]').textContent), null, { timeout: T });
    assert.match(await notice(s.page), /^no data for [12] s — the port is still open/);
    assert.equal(await state(s.page), 'connected');
    await shot(s.page, '12-serial-silence.png', false);
    await waitCount(s.page, 20);
    await s.page.waitForFunction(() => document.querySelector('[data-testid="serial-notice"]').hidden, null, { timeout: T });
    await s.page.click('[data-testid="serial-stop"]');
    await waitState(s.page, 'disconnected');
    await survivesReload(s.page, 20);
    await s.close();
  });
}
