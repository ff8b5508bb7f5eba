// Where samples come from: files (picker, drag-and-drop, paste), Web Serial (the port: its
// bytes go to the capture in the worker, capture-core.js), and the IndexedDB history of
// calibrations (the database and the capture's store are in capture-core.js, where the
// capture's samples are).
// No parsing here: text and bytes go to the wasm API (parseTable, SerialCapture) unchanged.
import { openDb, req, done, short } from './capture-core.js';

/** Read a File as text, reporting progress (0..1) for big files. */
export function readFileText(file, onProgress = () => {}) {
  return new Promise((resolve, reject) => {
    const r = new FileReader();
    r.onprogress = (ev) => { if (ev.lengthComputable) onProgress(ev.loaded / ev.total); };
    r.onload = () => { onProgress(1); resolve(String(r.result)); };
    r.onerror = () => reject(new Error(`cannot read ${file.name}: ${r.error && r.error.message}`));
    r.readAsText(file);
  });
}

/**
 * Wire a drop zone: its file input, drag-and-drop of a file, and paste of text or a file.
 * onFile(file) for files, onText(name, text) for pasted text.
 */
export function wireDropZone(zone, input, { onFile, onText }) {
  input.addEventListener('change', () => {
    const f = input.files && input.files[0];
    if (f) onFile(f);
    input.value = '';
  });
  zone.addEventListener('dragover', (ev) => { ev.preventDefault(); zone.classList.add('over'); });
  zone.addEventListener('dragleave', () => zone.classList.remove('over'));
  zone.addEventListener('drop', (ev) => {
    ev.preventDefault();
    zone.classList.remove('over');
    const dt = ev.dataTransfer;
    if (dt.files && dt.files.length) onFile(dt.files[0]);
    else {
      const text = dt.getData('text/plain');
      if (text) onText('dropped text', text);
    }
  });
  zone.addEventListener('paste', (ev) => {
    const cd = ev.clipboardData;
    if (!cd) return;
    if (cd.files && cd.files.length) { ev.preventDefault(); onFile(cd.files[0]); return; }
    const text = cd.getData('text/plain');
    if (text) { ev.preventDefault(); onText('pasted text', text); }
  });
}

// ------------------------------------------------------------------ IndexedDB history store

/**
 * The history of calibrations: { id, savedAt (ms since 1970), sensor, site, version, doc } per
 * fit, doc being the camelCase document of the wasm API's calibrate.
 */
export class HistoryStore {
  static async open() {
    const db = await openDb();
    return db ? new HistoryStore(db) : null;
  }
  constructor(db) { this.db = db; }

  /** Every saved calibration, oldest first. */
  async all() {
    const tx = this.db.transaction('calibrations', 'readonly');
    const all = await req(tx.objectStore('calibrations').getAll());
    return all.sort((a, b) => a.savedAt - b.savedAt);
  }

  async put(entry) {
    const tx = this.db.transaction('calibrations', 'readwrite');
    tx.objectStore('calibrations').put(entry);
    await done(tx);
  }

  /** Add the entries whose id is not stored yet; resolves to { added, skipped }. */
  async merge(entries) {
    const tx = this.db.transaction('calibrations', 'readwrite');
    const store = tx.objectStore('calibrations');
    const have = new Set(await req(store.getAllKeys()));
    let added = 0, skipped = 0;
    for (const e of entries) {
      if (have.has(e.id)) { skipped++; continue; }
      have.add(e.id);
      store.put(e);
      added++;
    }
    await done(tx);
    return { added, skipped };
  }

  async remove(id) {
    const tx = this.db.transaction('calibrations', 'readwrite');
    tx.objectStore('calibrations').delete(id);
    await done(tx);
  }
}

// ------------------------------------------------------------------ Web Serial capture

/**
 * A capture's chunks are set aside after the worker stopped this many times in a row with no
 * sample stored in between (each time a new worker is given the chunks not stored yet, and each
 * time it stops again): bytes that stop the worker are not given to it again and again. They are
 * kept in the page (`unread`) for a download, and the port is closed.
 */
export const RECOVERIES_WITHOUT_PROGRESS = 3;

export const serialSupported = () => typeof navigator !== 'undefined' && 'serial' in navigator && !!navigator.serial;

/**
 * A serial capture, seen from the page: the port (asked for, opened, read and closed here, on
 * the user's gesture) and what the capture says of itself. Each chunk's bytes go, as they come,
 * to the capture where its samples are kept (capture-core.js CaptureCore in the worker: the
 * wasm SerialCapture there reads the lines and keeps the samples — x, y, z in nT; t, the time the
 * sensor sent; arrivalS, when the sample's chunk arrived, Unix seconds on this computer's clock,
 * the samples' times for the fits; temperatureC, the sensor's temperature key, °C — and stores
 * them in IndexedDB in batches); its ArrayBuffer is transferred, and a copy is kept here until
 * the worker says the chunk's samples are stored, so that a worker that stops loses nothing: a
 * new one reads the capture back from IndexedDB and is given the chunks again. Here are the
 * counts, the coverage bins, the live estimate, the live chart's points and the rejected lines
 * the capture's updates bring. Reconnecting continues the same capture. Watches the line: no
 * valid line yet (a wrong baud rate), no data for a while, a connection lost in the middle of a
 * line.
 */
export class SerialCapture {
  /**
   * @param {object} o
   * @param {Engine} o.engine       engine.js Engine (the worker, or the page's wasm inline)
   * @param {Function} o.newGrid    () => an empty charts.DirectionGrid
   * @param {Function} o.onUpdate     called (throttled by the caller) after an update
   * @param {Function} o.onStatus     called with (state, text)
   * @param {Function} [o.onNotice]   called with (kind, text) to warn, (kind, null) to clear
   * @param {Function} [o.onRecovered] called with (text) once a stopped worker's capture is restored
   */
  constructor({ engine, newGrid, onUpdate, onStatus, onNotice = () => {}, onRecovered = () => {} }) {
    Object.assign(this, { engine, newGrid, onUpdate, onStatus, onNotice, onRecovered });
    this.meta = null;
    this.count = 0;
    /** How many of them are in IndexedDB. */
    this.stored = 0;
    this.rejected = [];
    this.grid = newGrid();
    this.live = null;       // { samples, full, angles, tilt }: the latest live estimates
    this.liveSeq = 0;       // counts the live estimates received
    this.chart = null;      // { data, shown }: the live chart's last samples, decimated
    this.settings = null;
    this.port = null;
    this.reader = null;
    this.paused = false;
    this.stopping = false;
    this.arrivals = []; // [ms, samples] for the rate display
    this.watch = null;
    this.notices = new Set();
    this.seq = 0;           // chunks read from the port
    this.kept = [];         // { seq, bytes, arrivalMs, keep }: chunks whose samples are not stored yet
    this.acked = { seq: 0, unfinished: '' };
    this.tab = `${Date.now()}-${Math.floor(Math.random() * 1e9)}`; // names this page's chunks in the store
    this.recovering = null; // a promise while a new worker gets the capture back
    this.stalls = 0;        // the worker's stops in a row during a capture with no sample stored in between
    this.needsReload = false; // the worker stopped too often to be given the capture back: this page waits for a reload
    this.readBackFailed = false; // the last new worker could not read the capture back
    this.unread = [];       // { seq, bytes, arrivalMs }: chunks set aside (RECOVERIES_WITHOUT_PROGRESS), not read
    this.session = { bytes: 0, samples: 0, rejected: 0 };
    this.config = {};       // what configure() said, for a new worker
    engine.onCapture = (u) => this.#take(u);
    engine.onRestart = (reason) => { this.recovering = this.#recover(reason); };
  }

  get connected() { return !!this.port; }

  #notice(kind, text) {
    if (text) this.notices.add(kind); else if (!this.notices.delete(kind)) return;
    this.onNotice(kind, text);
  }

  /** An update from the capture (worker.js protocol, type 'capture'). */
  #take(u, whole = false) {
    if (whole) {
      this.grid = this.newGrid();
      this.rejected = [];
    }
    if (u.count > this.count && this.connected) this.arrivals.push([performance.now(), u.count - this.count]);
    this.count = u.count;
    this.stored = u.stored;
    if (u.meta) this.meta = { ...this.meta, ...u.meta, settings: this.settings || (this.meta && this.meta.settings) };
    else this.meta = null;
    const b = u.bins, g = this.grid.counts;
    for (let i = 0; i + 1 < b.length; i += 2) g[b[i]] += b[i + 1];
    this.grid.samples = u.binned;
    if (u.rejected.length) {
      for (const r of u.rejected) this.rejected.push(r);
      if (this.rejected.length > 200) this.rejected.splice(0, this.rejected.length - 200);
    }
    if (u.live) { this.live = u.live; this.liveSeq++; }
    if (u.chart) this.chart = u.chart;
    if (u.ack && u.ack.seq > this.acked.seq) {
      this.acked = u.ack;
      this.stalls = 0;
      let drop = 0;
      while (drop < this.kept.length && this.kept[drop].seq <= u.ack.seq) drop++;
      if (drop) this.kept.splice(0, drop);
    }
    if (u.storeError) this.onStatus('store-error', u.storeError);
    const s = u.session;
    if (this.connected) {
      this.session = s;
      if (s.samples === 0 && (s.rejected >= 3 || s.bytes >= 2048)) {
        this.#notice('no-valid', `no valid line has arrived yet (${s.rejected} lines rejected, ${s.bytes} bytes received). Text like this usually means the wrong baud rate: check that the sensor sends at ${this.settings.baudRate} baud, and the data bits, parity and stop bits.`);
      } else if (s.samples > 0) this.#notice('no-valid', null);
    }
    this.onUpdate();
  }

  /** Load the latest stored capture (after a reload or a crash). */
  async restore() {
    const got = await this.engine.capture('capture-restore');
    this.#take(got, true);
    for (const r of got.allRejected) this.rejected.push(r);
    return got;
  }

  /**
   * The worker stopped: a new one reads the capture back from IndexedDB, continues the
   * connection where the stored samples end and is given the chunks not stored yet.
   */
  async #recover(reason) {
    let text;
    // a stop in a row counts when the capture was going on (a port open, chunks not stored yet)
    // or when the last new worker could not read the capture back: a fit's stop does not
    const involved = this.connected || this.kept.length > 0 || this.readBackFailed;
    this.stalls = involved ? this.stalls + 1 : 0;
    if (this.stalls > RECOVERIES_WITHOUT_PROGRESS) {
      // it stops again with nothing to set aside, or reading the stored capture back: not again.
      // The new worker holds no capture, so this page's view of it waits for a reload.
      const wasConnected = this.connected;
      this.engine.captureSend('capture-config', this.config);
      this.needsReload = true;
      this.#setAside();
      this.recovering = null;
      this.onRecovered(`The background worker stopped ${this.stalls} times in a row (the last time: ${reason}) with nothing stored in between, so the serial capture was not read back into it again${wasConnected ? ' and the port was closed' : ''}. The capture stays in this browser's storage as it was stored: reload the page to read it back.${this.unread.length ? ` The ${this.unreadBytes} bytes not stored are kept in this page until then: "Save the bytes set aside" saves them as a file.` : ''}`);
      this.onUpdate();
      return;
    }
    const restarts = this.engine.restarts;
    try {
      this.engine.captureSend('capture-config', this.config);
      let got;
      try { got = await this.restore(); } catch (e) { this.readBackFailed = true; throw e; }
      this.readBackFailed = false;
      // what the store holds of this tab's chunks (written with the samples, in one transaction):
      // the chunks after it are given again, after the line the last stored one left unfinished
      const mark = got.chunk && got.chunk.tab === this.tab ? got.chunk : { seq: 0, unfinished: '' };
      this.acked = { seq: mark.seq, unfinished: mark.unfinished };
      this.kept = this.kept.filter((c) => c.seq > mark.seq);
      let bytes = 0;
      for (const c of this.kept) bytes += c.bytes.length;
      const chunks = this.kept.length;
      if (this.stalls >= RECOVERIES_WITHOUT_PROGRESS && chunks) {
        // the same chunks stopped each new worker: set aside (with the line the stored ones left
        // unfinished, which begins them), the port closed, and every later chunk set aside too
        if (mark.unfinished) this.unread.push({ seq: mark.seq, bytes: new TextEncoder().encode(mark.unfinished), arrivalMs: this.kept[0].arrivalMs });
        this.#setAside();
        // (the new worker's capture is started, and ended by the read loop, as after any stop)
        if (this.connected) await this.engine.capture('capture-start', { settings: this.settings, tab: this.tab });
        this.recovering = null;
        text = `The background worker stopped ${this.stalls} times in a row (the last time: ${reason}) while it read the same ${chunks === 1 ? 'chunk' : `${chunks} chunks`} (${bytes} bytes) of the serial capture, and nothing was stored in between. So those bytes were set aside, not read again, and the port was closed. The ${this.count} samples stored before them are kept; the bytes set aside are kept in this page: "Save the bytes set aside" saves them as a file. Samples loaded into step 1 or step 2 were in the stopped worker: load them again.`;
      } else {
        if (this.connected) {
          await this.engine.capture('capture-start', { settings: this.settings, tab: this.tab });
          if (mark.unfinished) this.engine.captureSend('capture-bytes', { seq: 0, bytes: new TextEncoder().encode(mark.unfinished), arrivalMs: this.kept.length ? this.kept[0].arrivalMs : Date.now(), keep: !this.paused });
          // (the chunks read while the new worker started are in `kept` too; from here on they go as they come)
          for (const c of this.kept) this.#send(c);
        }
        this.recovering = null;
        await this.engine.capture('capture-flush');
        text = !this.count && !this.connected ? `The background worker stopped (${reason}) and a new one was started. Samples loaded into step 1 or step 2 were in the stopped worker: load them again.`
          : `The background worker stopped (${reason}) and a new one was started. The serial capture was read back from this browser's storage and the ${chunks} chunks (${bytes} bytes) received since its last stored batch were read again: no sample was lost (${this.count} samples so far). Samples loaded into step 1 or step 2 were in the stopped worker: load them again (or use the capture again).`;
      }
    } catch (e) {
      // (stopped again meanwhile: the recovery after that stop says what happened)
      if (this.engine.restarts !== restarts) return;
      text = `The background worker stopped (${reason}) and the serial capture could not be read back: ${e && e.message}. Samples received since the last stored batch may be missing; connect again to continue the stored capture.`;
    } finally {
      this.recovering = null;
    }
    this.onRecovered(text);
    this.onUpdate();
  }

  /** The chunks not stored go to `unread` (not to the worker), and so does every chunk until the port is closed. */
  #setAside() {
    // (after earlier set-asides `unread` holds theirs too; this one's chunks follow them)
    for (const c of this.kept) this.unread.push({ seq: c.seq, bytes: c.bytes, arrivalMs: c.arrivalMs });
    this.kept = [];
    this.settingAside = true;
    this.stop();
  }

  /** The bytes set aside, in the order they came, as one Blob (empty when none). */
  unreadBlob() { return new Blob(this.unread.map((c) => c.bytes), { type: 'application/octet-stream' }); }

  /** How many bytes are set aside. */
  get unreadBytes() { let n = 0; for (const c of this.unread) n += c.bytes.length; return n; }

  #send(c) {
    // the worker gets the bytes (moved); the copy kept here goes once they are stored
    const out = this.engine.mode === 'worker' ? c.bytes.slice() : c.bytes;
    this.engine.captureSend('capture-bytes', { seq: c.seq, bytes: out, arrivalMs: c.arrivalMs, keep: c.keep }, this.engine.mode === 'worker' ? [out.buffer] : []);
  }

  /** Ask for a port, open it and start reading. */
  async connect(settings) {
    if (!serialSupported()) throw new Error('this browser has no Web Serial (navigator.serial); use Chrome or Edge on a desktop, or load a file instead');
    if (this.port) throw new Error('already connected');
    if (this.needsReload) throw new Error('the background worker stopped too often to be given the capture back: reload the page to read the stored capture back, then connect');
    const port = await navigator.serial.requestPort();
    await port.open({
      baudRate: settings.baudRate, dataBits: settings.dataBits, parity: settings.parity,
      stopBits: settings.stopBits, flowControl: 'none', bufferSize: 65536,
    });
    if (this.recovering) await this.recovering;
    this.settings = settings;
    const { meta } = await this.engine.capture('capture-start', { settings, tab: this.tab });
    this.meta = { ...meta };
    this.port = port;
    this.stopping = false;
    this.settingAside = false;
    this.stalls = 0;
    this.paused = false;
    this.connectedAt = performance.now();
    this.lastDataAt = this.connectedAt;
    this.session = { bytes: 0, samples: 0, rejected: 0 };
    this.arrivals = [];
    for (const k of [...this.notices]) this.#notice(k, null);
    this.onStatus('connected', `connected at ${settings.baudRate} baud`);
    const silenceMs = Math.max(1, Number(settings.silenceS) || 5) * 1000;
    this.watch = setInterval(() => {
      const quiet = performance.now() - this.lastDataAt;
      if (this.port && quiet >= silenceMs) {
        this.#notice('silence', `no data for ${Math.floor(quiet / 1000)} s — the port is still open. Check that the sensor is powered, connected and sending; the capture goes on when data comes.`);
      }
    }, 250);
    this.engine.watch(true);
    this.#readLoop(port);
  }

  async #readLoop(port) {
    let reason = 'the port closed';
    while (port.readable && !this.stopping) {
      const readable = port.readable;
      const reader = readable.getReader();
      this.reader = reader;
      let ended = false;
      try {
        for (;;) {
          const { value, done: isDone } = await reader.read();
          if (isDone) { ended = true; break; }
          if (value && value.length) this.#handleBytes(value);
        }
      } catch (e) {
        const name = e && e.name && e.name !== 'Error' ? `${e.name}: ` : '';
        reason = `connection lost (${name}${e && e.message ? e.message : e})`;
      } finally {
        try { reader.releaseLock(); } catch { /* already released */ }
      }
      // A non-fatal error (framing, parity, overrun) gives the port a new readable: go on.
      if (ended || port.readable === readable || !port.readable) break;
      this.#notice('line-error', `${reason.replace(/^connection lost /, 'a line error ')} — the capture goes on; frequent errors mean the baud rate or line settings are wrong.`);
      reason = 'the port closed';
    }
    this.reader = null;
    clearInterval(this.watch);
    this.watch = null;
    this.#notice('silence', null);
    // a last line ended by a lone CR is read; an unfinished line is never half-read as a
    // sample: it is reported and dropped (new data starts a new line). Everything is stored then.
    let cut = '';
    let end = null;
    let failed = null;
    for (let tries = 0; !end && !failed && !this.needsReload; tries++) {
      // (a worker that stops now is replaced, given the capture back, and asked again)
      await this.engine.settled();
      if (this.recovering) await this.recovering;
      const restarts = this.engine.restarts;
      try { end = await this.engine.capture('capture-end', { keep: !this.paused, stopping: this.stopping }); } catch (e) {
        if (tries >= 2 || this.engine.restarts === restarts) failed = e;
      }
    }
    this.engine.watch(false);
    const lost = failed ? ` (the end of the capture could not be stored: ${failed.message})` : '';
    const rest = end && end.unfinished;
    if (rest) cut = `; the unfinished line ${rest.line} ("${short(rest.text, 30)}") was dropped`;
    try { await port.close(); } catch { /* already closed or lost */ }
    this.port = null;
    const none = this.session && this.session.samples === 0 && this.session.rejected > 0
      ? ` No valid line arrived (${this.session.rejected} rejected): check the baud rate.` : '';
    this.onStatus('disconnected', this.needsReload
      ? `the port was closed; ${this.unreadBytes} bytes not stored were set aside. Reload the page to read the stored capture back`
      : this.settingAside
      ? `the port was closed: ${this.unreadBytes} bytes were set aside (the chunks that stopped the background worker and those after them)${cut}; ${this.count} samples kept${lost}`
      : this.stopping
      ? `stopped${cut}; ${this.count} samples kept${lost}`
      : `${reason}${cut}; ${this.count} samples kept${lost} — connect again to continue this capture.${none}`);
    this.onUpdate();
  }

  #handleBytes(bytes) {
    this.lastDataAt = performance.now();
    this.#notice('silence', null);
    const c = { seq: ++this.seq, bytes, arrivalMs: performance.timeOrigin + performance.now(), keep: !this.paused };
    if (this.settingAside) { this.unread.push({ seq: c.seq, bytes, arrivalMs: c.arrivalMs }); return; }
    // (kept until stored: also while a new worker starts or is given the capture back)
    if (this.engine.mode === 'worker' || this.engine.restarting || this.recovering) this.kept.push(c);
    if (!this.recovering && !this.engine.restarting) this.#send(c);
  }

  /** Samples per second over the last few seconds. */
  rate(windowMs = 3000) {
    const now = performance.now();
    let drop = 0;
    while (drop < this.arrivals.length && now - this.arrivals[drop][0] > windowMs) drop++;
    if (drop) this.arrivals.splice(0, drop);
    if (!this.connected || !this.arrivals.length) return 0;
    const span = Math.max(1000, Math.min(windowMs, now - (this.connectedAt ?? now)));
    let n = 0;
    for (const [, k] of this.arrivals) n += k;
    return (n * 1000) / span;
  }

  setPaused(p) { this.paused = p; this.onStatus(p ? 'paused' : 'connected', p ? 'paused: incoming samples are dropped' : 'capturing'); }

  /** Store what waits now (the page is being left). */
  flush() { return this.engine.capture('capture-flush').catch(() => {}); }

  /** Step 1's document, for the live tilt; the live chart's width (kept, for a new worker). */
  configure(cfg) {
    Object.assign(this.config, cfg);
    this.engine.captureSend('capture-config', cfg);
  }

  async stop() {
    if (!this.port) return;
    this.stopping = true;
    try { if (this.reader) await this.reader.cancel(); } catch { /* ignore */ }
  }

  async discard() {
    await this.stop();
    while (this.port) await new Promise((r) => setTimeout(r, 20)); // (the read loop stores what came and closes)
    const u = await this.engine.capture('capture-discard');
    this.live = null;
    this.chart = null;
    this.kept = [];
    this.unread = [];
    this.#take(u, true);
  }

  /** The capture as a source of the engine (made where the samples are): engine.js putSource's reply and what is known of the samples. */
  source() { return this.engine.capture('capture-source'); }

  /** Copies of the samples (the raw download): { x, y, z, t, arrivalS, temperatureC }. */
  columns() { return this.engine.capture('capture-columns'); }
}
