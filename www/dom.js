// What every page module shares to build the DOM, format numbers for display and say what went
// wrong: elements are made with el() and textContent, so no file content is ever parsed as HTML.

/** The element with this id. */
export const $ = (id) => document.getElementById(id);

/** A new element: props `text` (textContent), `class`, and the data-…, for, list, aria-label
 * and scope attributes; other properties set directly; then its children. */
export const el = (tag, props = {}, ...children) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(props)) {
    if (k === 'text') e.textContent = v;
    else if (k === 'class') e.className = v;
    else if (k.startsWith('data-') || k === 'for' || k === 'list' || k === 'aria-label' || k === 'scope') e.setAttribute(k, v);
    else e[k] = v;
  }
  for (const c of children) if (c != null) e.append(c);
  return e;
};

/** Set a node's text only when it changes (a live region rewritten with the same words may be read again). */
export const setText = (node, text) => { if (node.textContent !== text) node.textContent = text; };

/** An Error's message, or the thing as text. */
export const message = (e) => (e && e.message ? e.message : String(e));
/** `d` decimals, or an em dash for a missing value. */
export const fixed = (v, d) => (Number.isFinite(v) ? v.toFixed(d) : '—');
/** `p` significant digits, or an em dash. */
export const sig = (v, p = 3) => (Number.isFinite(v) ? (v === 0 ? '0' : v.toPrecision(p)) : '—');

/**
 * A value with its standard uncertainty u and its expanded U as printed (GUM 7.2.6 through
 * `round`, the wasm API's roundToUncertainty: u to two significant digits, the value to the
 * same place). `unc`: the step's uncertainty statement; `key`: the parameter in its `expanded`
 * ("alphaDeg" or ["gains", 1]). Without a U (a fluxcal/1 document) `big` is '—' and `k` null.
 */
export function withUncertainty(round, value, u, unc, key) {
  const [v, su] = round(value, u);
  const big = unc && key != null ? (Array.isArray(key) ? unc.expanded[key[0]][key[1]] : unc.expanded[key]) : NaN;
  return { value: v, u: su, big: big > 0 ? round(value, big)[1] : '—', k: big > 0 ? unc.coverageFactor : null };
}

/** Show a message in the page's error box. */
export function showError(msg) {
  const box = $('error');
  box.textContent = msg;
  box.hidden = false;
  $('error-box').hidden = false;
}
/** Empty and hide the error box. */
export function clearError() {
  const box = $('error');
  box.textContent = '';
  box.hidden = true;
  $('error-box').hidden = true;
}

/** The next task: what is queued (a redraw, a click) runs before the work that awaits it goes on. */
export const nextTask = () => new Promise((r) => setTimeout(r, 0));
