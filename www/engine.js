// Runs the heavy wasm calls (parseTable, fits) in a module Web Worker; falls back to the page's
// own wasm instance (run inline, after yielding to the UI) where a worker cannot start.
export class Engine {
  constructor(api) {
    this.api = api;          // the page's initialised wasm module (inline fallback)
    this.worker = null;
    this.mode = 'inline';
    this.pending = new Map();
    this.nextId = 1;
  }

  /** Try to start the worker; resolves to 'worker' or 'inline'. */
  async start(workerUrl, wasmBytes, type = 'module') {
    if (typeof Worker === 'undefined' || !workerUrl) return this.mode;
    let worker;
    try {
      worker = new Worker(workerUrl, { type, name: 'fluxcal-fit' });
    } catch {
      return this.mode;
    }
    const ok = await new Promise((resolve) => {
      const timer = setTimeout(() => resolve(false), 15000);
      worker.onmessage = (ev) => {
        if (ev.data && ev.data.type === 'ready') { clearTimeout(timer); resolve(true); }
        else if (ev.data && ev.data.type === 'init-failed') { clearTimeout(timer); resolve(false); }
      };
      worker.onerror = (ev) => { ev.preventDefault(); clearTimeout(timer); resolve(false); };
      worker.postMessage({ type: 'init', wasm: wasmBytes || null });
    });
    if (!ok) { worker.terminate(); return this.mode; }
    worker.onmessage = (ev) => this.#settle(ev.data);
    worker.onerror = (ev) => {
      ev.preventDefault();
      for (const { reject } of this.pending.values()) reject(new Error('the fit worker stopped unexpectedly'));
      this.pending.clear();
    };
    this.worker = worker;
    this.mode = 'worker';
    return this.mode;
  }

  #settle(msg) {
    const p = this.pending.get(msg.id);
    if (!p) return;
    this.pending.delete(msg.id);
    if (msg.ok) p.resolve(msg.value); else p.reject(new Error(msg.message));
  }

  /** Call a wasm API function by name; resolves with its result or rejects with its Error. */
  call(fn, ...args) {
    if (this.worker) {
      const id = this.nextId++;
      return new Promise((resolve, reject) => {
        this.pending.set(id, { resolve, reject });
        this.worker.postMessage({ id, fn, args });
      });
    }
    return new Promise((resolve, reject) => {
      setTimeout(() => {
        try { resolve(this.api[fn](...args)); } catch (e) { reject(e instanceof Error ? e : new Error(String(e))); }
      }, 0);
    });
  }
}
