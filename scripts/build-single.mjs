#!/usr/bin/env node
// Build dist/fluxcal.html: the whole page in one file that works when opened from file://.
//
//   node scripts/build-single.mjs [--out dist/fluxcal.html]
//
// What goes in:
// - the CSS (uPlot's and www/style.css) as <style>;
// - each ES module (pkg/fluxcal.js, uPlot, www/*.js) as a non-executed
//   <script type="text/plain" data-module="…"> block, with its imports rewritten to @@name@@
//   placeholders;
// - pkg/fluxcal_bg.wasm as base64 in a <script type="application/octet-stream"> block;
// - one small inline bootstrap that turns the modules into blob: URLs (placeholders replaced
//   by the URLs of their dependencies), starts the worker from a blob: URL and imports app.js.
//
// Content-Security-Policy of the single file: the only inline script allowed is the bootstrap,
// by its sha256 hash (not 'unsafe-inline'), and the two inline <style> blocks by theirs;
// modules and the worker come from blob: URLs the bootstrap made; 'wasm-unsafe-eval' for the
// wasm; no network at all (connect-src 'none').
import { readFile, writeFile, mkdir } from 'node:fs/promises';
import { createHash } from 'node:crypto';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const www = (p) => path.join(root, 'www', p);

let out = path.join(root, 'dist', 'fluxcal.html');
const argv = process.argv.slice(2);
for (let i = 0; i < argv.length; i++) {
  if (argv[i] === '--out') out = path.resolve(argv[++i]);
  else { console.error(`unknown argument ${argv[i]}; usage: node scripts/build-single.mjs [--out FILE]`); process.exit(2); }
}

// name -> [file, { specifier as written: dependency name }]
const modules = [
  ['fluxcal', path.join(root, 'pkg', 'fluxcal.js'), {}],
  ['uplot', www('vendor/uplot/uPlot.esm.min.js'), {}],
  ['capturecore', www('capture-core.js'), {}],
  ['engine', www('engine.js'), { './capture-core.js': 'capturecore' }],
  ['sources', www('sources.js'), { './capture-core.js': 'capturecore' }],
  ['exports', www('exports.js'), {}],
  ['dom', www('dom.js'), {}],
  ['guided', www('guided.js'), { './dom.js': 'dom' }],
  ['charts', www('charts.js'), {
    './vendor/uplot/uPlot.esm.min.js': 'uplot', './capture-core.js': 'capturecore', '../pkg/fluxcal.js': 'fluxcal', './dom.js': 'dom', './guided.js': 'guided',
  }],
  ['history', www('history.js'), {
    '../pkg/fluxcal.js': 'fluxcal', './charts.js': 'charts', './sources.js': 'sources',
    './exports.js': 'exports', './guided.js': 'guided', './dom.js': 'dom',
  }],
  ['state', www('state.js'), {}],
  ['steps', www('steps.js'), {
    './engine.js': 'engine', './charts.js': 'charts', './guided.js': 'guided', './dom.js': 'dom', './state.js': 'state',
  }],
  ['results', www('results.js'), { '../pkg/fluxcal.js': 'fluxcal', './charts.js': 'charts', './dom.js': 'dom' }],
  ['capture', www('capture.js'), {
    './charts.js': 'charts', './sources.js': 'sources', './exports.js': 'exports',
    './guided.js': 'guided', './dom.js': 'dom', './state.js': 'state', './steps.js': 'steps',
  }],
  ['session', www('session.js'), {
    '../pkg/fluxcal.js': 'fluxcal', './sources.js': 'sources', './guided.js': 'guided', './dom.js': 'dom',
    './state.js': 'state', './steps.js': 'steps', './capture.js': 'capture',
  }],
  ['app', www('app.js'), {
    '../pkg/fluxcal.js': 'fluxcal', './engine.js': 'engine', './charts.js': 'charts',
    './sources.js': 'sources', './exports.js': 'exports', './guided.js': 'guided',
    './history.js': 'history', './results.js': 'results', './dom.js': 'dom', './state.js': 'state',
    './steps.js': 'steps', './capture.js': 'capture', './session.js': 'session',
  }],
];

function fail(msg) {
  console.error(`build-single: ${msg}`);
  process.exit(1);
}

function escapeCheck(name, text) {
  if (/<\/script/i.test(text) || text.includes('<!--')) fail(`${name} contains "</script" or "<!--" and cannot be inlined as is`);
  return text;
}

const blocks = [];
for (const [name, file, deps] of modules) {
  let src = await readFile(file, 'utf8');
  for (const [spec, dep] of Object.entries(deps)) {
    const pattern = new RegExp(`from\\s+(['"])${spec.replace(/[.*+?^${}()|[\]\\/]/g, '\\$&')}\\1`, 'g');
    const before = src;
    src = src.replace(pattern, `from '@@${dep}@@'`);
    if (src === before) fail(`${path.relative(root, file)} does not import ${spec} as expected`);
  }
  const left = src.match(/^\s*import\s[^;]*?from\s+['"][^'"@]+['"]/m);
  if (left) fail(`${path.relative(root, file)} has an import the build does not know: ${left[0]}`);
  blocks.push(`<script type="text/plain" data-module="${name}">${escapeCheck(name, src)}</script>`);
}

// The worker: Chromium will not start a *module* worker from a blob: URL of a file:// page, so
// the single file's worker is a classic script: pkg/fluxcal.js without its `export`s, then
// www/capture-core.js without its `export`s, then www/worker.js with its imports replaced by the
// same names.
{
  const glue = await readFile(path.join(root, 'pkg', 'fluxcal.js'), 'utf8');
  const names = [...glue.matchAll(/^export (?:function|class) (\w+)[ (]/gm)].map((m) => m[1]);
  if (!names.includes('calibrate')) fail('pkg/fluxcal.js exports no calibrate(): is it a wasm-bindgen --target web build?');
  let classic = glue.replace(/^export function /gm, 'function ').replace(/^export class /gm, 'class ');
  const exportLine = /^export \{ initSync, __wbg_init as default \};\s*$/m;
  if (!exportLine.test(classic)) fail('pkg/fluxcal.js does not end with the expected export line');
  classic = classic.replace(exportLine, '').replace(/import\.meta\.url/g, 'self.location.href');
  if (/^\s*(export|import)\s/m.test(classic)) fail('pkg/fluxcal.js has an import/export the build cannot make classic');
  const worker = await readFile(www('worker.js'), 'utf8');
  const importLine = "import init, * as api from '../pkg/fluxcal.js';";
  if (!worker.includes(importLine)) fail(`www/worker.js does not start with ${importLine}`);
  const coreImport = "import { CaptureCore, loadedReply } from './capture-core.js';";
  if (!worker.includes(coreImport)) fail(`www/worker.js does not import ${coreImport}`);
  const core = (await readFile(www('capture-core.js'), 'utf8')).replace(/^export (async function|function|class|const) /gm, '$1 ');
  if (/^\s*(export|import)\s/m.test(core)) fail('www/capture-core.js has an import/export the build cannot make classic');
  const body = worker.replace(importLine, `const init = __wbg_init;\nconst api = { ${names.join(', ')} };`).replace(coreImport, '');
  const src = `${classic}\n// ---- www/capture-core.js\n${core}\n// ---- www/worker.js\n${body}`;
  blocks.push(`<script type="text/plain" data-module="worker">${escapeCheck('worker', src)}</script>`);
}

const wasm = await readFile(path.join(root, 'pkg', 'fluxcal_bg.wasm'));
const wasmBlock = `<script type="application/octet-stream" id="fluxcal-wasm">${wasm.toString('base64')}</script>`;

// The bootstrap: modules in dependency order (each depends only on earlier ones).
const bootstrap = `
(function () {
  var urls = {};
  var order = ${JSON.stringify([...modules.map(([name]) => name), 'worker'])};
  function text(name) { return document.querySelector('script[data-module="' + name + '"]').textContent; }
  order.forEach(function (name) {
    var src = text(name).replace(/'@@([a-z]+)@@'/g, function (_, dep) {
      if (!urls[dep]) throw new Error('module ' + name + ' needs ' + dep + ' first');
      return "'" + urls[dep] + "'";
    });
    urls[name] = URL.createObjectURL(new Blob([src], { type: 'text/javascript' }));
  });
  globalThis.__FLUXCAL_SINGLE = {
    wasmBase64: document.getElementById('fluxcal-wasm').textContent.trim(),
    workerUrl: urls.worker,
    workerType: 'classic'
  };
  import(urls.app).catch(function (e) {
    var box = document.getElementById('error');
    box.hidden = false;
    document.getElementById('error-box').hidden = false;
    box.textContent = 'The page could not start: ' + (e && e.message ? e.message : e);
  });
})();
`;
const sha256 = (t) => `'sha256-${createHash('sha256').update(t, 'utf8').digest('base64')}'`;
const hash = sha256(bootstrap).slice(8, -1);
const uplotCss = `/* uPlot (MIT, vendor/uplot/LICENSE) */\n${await readFile(www('vendor/uplot/uPlot.min.css'), 'utf8')}`;
const pageCss = `\n${await readFile(www('style.css'), 'utf8')}`;
const csp = [
  "default-src 'none'",
  `script-src 'sha256-${hash}' blob: 'wasm-unsafe-eval'`,
  'worker-src blob:',
  `style-src ${sha256(uplotCss)} ${sha256(pageCss)}`,
  'img-src data: blob:',
  "connect-src 'none'",
  "object-src 'none'",
  "base-uri 'none'",
  "form-action 'none'",
].join('; ');

let html = await readFile(www('index.html'), 'utf8');
const replaceOnce = (what, by) => {
  if (!html.includes(what)) fail(`www/index.html has no ${what}`);
  html = html.replace(what, () => by);
};
const cspMeta = html.match(/<meta http-equiv="Content-Security-Policy" content="[^"]*">/);
if (!cspMeta) fail('www/index.html has no Content-Security-Policy meta');
replaceOnce(cspMeta[0], `<meta http-equiv="Content-Security-Policy" content="${csp}">`);
// No manifest and no service worker from file:// (app.js skips the registration in the single file).
replaceOnce('<link rel="manifest" href="manifest.webmanifest">\n', '');
replaceOnce('<link rel="stylesheet" href="vendor/uplot/uPlot.min.css">', `<style>${uplotCss}</style>`);
replaceOnce('<link rel="stylesheet" href="style.css">', `<style>${pageCss}</style>`);
replaceOnce('<script type="module" src="app.js"></script>',
  `${blocks.join('\n')}\n${wasmBlock}\n<script>${bootstrap}</script>`);
html = html.replace('<title>fluxcal', '<title>fluxcal (single file)');

await mkdir(path.dirname(out), { recursive: true });
await writeFile(out, html);
console.log(`wrote ${path.relative(process.cwd(), out)} (${(html.length / 1024).toFixed(0)} KiB; wasm ${(wasm.length / 1024).toFixed(0)} KiB inlined as base64)`);
