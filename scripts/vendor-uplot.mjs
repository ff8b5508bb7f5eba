#!/usr/bin/env node
// Vendor uPlot into www/vendor/uplot/ from the npm devDependency (node_modules/uplot):
//
//   node scripts/vendor-uplot.mjs           (npm run vendor:uplot) write the files
//   node scripts/vendor-uplot.mjs --check   exit 1 if the committed files differ from what it would write
//
// - uPlot.esm.min.js: dist/uPlot.esm.js minified by esbuild (the exact version in package.json),
//   with a /*! … */ banner naming uPlot, its version, its MIT licence and the LICENSE file. uPlot
//   ships a minified build only as an IIFE; the page imports an ES module, so we minify the ESM.
//   The same uplot and esbuild versions give the same bytes.
// - uPlot.min.css and LICENSE: copied as they are.
import { build } from 'esbuild';
import { readFile, writeFile, mkdir } from 'node:fs/promises';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const src = path.join(root, 'node_modules', 'uplot');
const out = path.join(root, 'www', 'vendor', 'uplot');
const check = process.argv.includes('--check');

const { version } = JSON.parse(await readFile(path.join(src, 'package.json'), 'utf8'));
const banner = `/*! uPlot v${version} (c) Leon Sorokin, MIT licence, see LICENSE; https://github.com/leeoniya/uPlot */`;
const result = await build({
  entryPoints: [path.join(src, 'dist', 'uPlot.esm.js')],
  bundle: true, // uPlot imports nothing; bundling lets esbuild drop its unused top-level constants
  minify: true,
  format: 'esm',
  target: 'es2020',
  legalComments: 'none', // the source's own header is replaced by the banner above
  banner: { js: banner },
  write: false,
  logLevel: 'warning',
});
const js = result.outputFiles[0].text;
// scripts/build-single.mjs inlines this file in a <script> block
if (/<\/script/i.test(js) || js.includes('<!--')) throw new Error('the minified uPlot contains "</script" or "<!--"');

const files = [
  ['uPlot.esm.min.js', Buffer.from(js)],
  ['uPlot.min.css', await readFile(path.join(src, 'dist', 'uPlot.min.css'))],
  ['LICENSE', await readFile(path.join(src, 'LICENSE'))],
];
let stale = 0;
if (!check) await mkdir(out, { recursive: true });
for (const [name, body] of files) {
  const dest = path.join(out, name);
  if (check) {
    const have = await readFile(dest).catch(() => null);
    if (!have || !have.equals(body)) { console.error(`www/vendor/uplot/${name} differs from what scripts/vendor-uplot.mjs writes`); stale++; }
  } else {
    await writeFile(dest, body);
    console.log(`wrote www/vendor/uplot/${name} (${body.length} B)`);
  }
}
if (check) {
  if (stale) process.exit(1);
  console.log(`www/vendor/uplot/ matches uplot ${version} minified by esbuild`);
}
