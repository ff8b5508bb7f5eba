// What the page tests and the page benchmark share: the local server and the browser.
import { chromium } from 'playwright-core';
import { spawn } from 'node:child_process';
import path from 'node:path';
import { readFile } from 'node:fs/promises';

let pkgInNode = null;
/** The committed pkg/ (the wasm API the page loads), initialised once in this Node process. */
export function nodePkg() {
  pkgInNode ??= (async () => {
    const pkg = await import(new URL('../../pkg/fluxcal.js', import.meta.url));
    await pkg.default({ module_or_path: await readFile(new URL('../../pkg/fluxcal_bg.wasm', import.meta.url)) });
    return pkg;
  })();
  return pkgInNode;
}

/** Start scripts/serve.mjs on a free port; resolves to { proc, url } once it prints its URL. */
export function startServer(root) {
  return new Promise((resolve, reject) => {
    const proc = spawn(process.execPath, [path.join(root, 'scripts', 'serve.mjs'), '--port', '0'], { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
    const timer = setTimeout(() => reject(new Error(`serve.mjs printed no URL: ${out}`)), 10000);
    proc.stdout.on('data', (d) => {
      out += d;
      const m = /fluxcal page: (http:\/\/127\.0\.0\.1:\d+\/)/.exec(out);
      if (m) { clearTimeout(timer); resolve({ proc, url: m[1] }); }
    });
    proc.stderr.on('data', (d) => { out += d; });
    proc.on('exit', (code) => reject(new Error(`serve.mjs exited with ${code}: ${out}`)));
  });
}

/** Debian's Chromium, headless, with the flags it needs as root on a machine with no network. */
export function launchChromium(extraArgs = []) {
  return chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
      '--no-first-run', '--disable-sync', '--disable-dev-shm-usage', ...extraArgs],
  });
}

/**
 * A control behind a disclosure is reached as a user reaches it: its closed <details> are opened
 * first (a summary clicked opens only the disclosures around its own). Wraps the page's
 * click, fill, selectOption, check, uncheck and setChecked of a CSS selector.
 */
export function revealControls(page) {
  const reveal = (selector) => page.evaluate((sel) => {
    let found;
    try { found = document.querySelectorAll(sel); } catch { return; } // not a CSS selector
    for (const e of found) {
      const summary = e.closest('summary');
      let d = e.closest('details');
      if (d && summary && summary.parentElement === d) d = d.parentElement && d.parentElement.closest('details');
      for (; d; d = d.parentElement && d.parentElement.closest('details')) d.open = true;
    }
  }, selector).catch(() => {});
  for (const m of ['click', 'fill', 'selectOption', 'check', 'uncheck', 'setChecked']) {
    const action = page[m].bind(page);
    page[m] = async (selector, ...rest) => { if (typeof selector === 'string') await reveal(selector); return action(selector, ...rest); };
  }
  return page;
}
