// The fit worker: the wasm API behind postMessage, so a long parse or fit never freezes the page.
// Protocol: {type:'init', wasm?: Uint8Array} first, then {id, fn, args} -> {id, ok, value | message}.
import init, * as api from '../pkg/fluxcal.js';

const allowed = new Set(['parseTable', 'fitOrthogonality', 'fitTilt', 'calibrate', 'leaveOneOut', 'applyCalibration', 'version']);
let ready = null;

self.onmessage = async (ev) => {
  const msg = ev.data;
  if (msg.type === 'init') {
    ready = init(msg.wasm ? { module_or_path: msg.wasm } : undefined);
    try {
      await ready;
      self.postMessage({ type: 'ready', version: api.version() });
    } catch (e) {
      self.postMessage({ type: 'init-failed', message: String(e && e.message || e) });
    }
    return;
  }
  const { id, fn, args } = msg;
  try {
    await ready;
    if (!allowed.has(fn)) throw new Error(`the worker has no function ${fn}`);
    const value = api[fn](...args);
    self.postMessage({ id, ok: true, value });
  } catch (e) {
    self.postMessage({ id, ok: false, message: String(e && e.message || e) });
  }
};
