#!/usr/bin/env node
// Serve the field page: www/ at / and the wasm package pkg/ at /pkg/, on 127.0.0.1 only.
// Plain Node http, no dependencies.
//
//   node scripts/serve.mjs [--port N]      (default 8080; --port 0 picks a free port)
//
// Builds pkg/ first if it is missing. Prints "fluxcal page: http://127.0.0.1:N/" once listening.
//
// What it sends, as a static host should (so that what Lighthouse and the tests see is the page,
// not a naive server):
// - text and wasm compressed: br when the request's Accept-Encoding takes it, else gzip, else
//   none (`Vary: Accept-Encoding`); each file's compressed bodies are made once and kept in memory
//   until its mtime or size changes (brotli quality 11, 9 for files over 512 KiB: the 1.5 MB wasm
//   takes 6 s at 11 here, 0.5 s at 9);
// - a strong ETag, the sha256 of the file's bytes (with .br or .gz after it for those bodies: a
//   strong validator names one sequence of bytes) and Last-Modified; a GET or HEAD whose
//   If-None-Match names the body it would get, or (with no If-None-Match) whose
//   If-Modified-Since is not older than the file, gets 304 and no body;
// - `Cache-Control: no-cache`: the browser keeps what it got but asks each time (and gets a 304),
//   so an edited file is seen on the next load.
import http from 'node:http';
import { spawnSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { existsSync } from 'node:fs';
import { readFile, stat } from 'node:fs/promises';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { promisify } from 'node:util';
import zlib from 'node:zlib';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const mounts = [
  ['/pkg/', path.join(root, 'pkg')],
  ['/', path.join(root, 'www')],
];

const types = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json; charset=utf-8',
  '.webmanifest': 'application/manifest+json; charset=utf-8',
  '.wasm': 'application/wasm',
  '.ts': 'text/plain; charset=utf-8',
  '.csv': 'text/csv; charset=utf-8',
  '.svg': 'image/svg+xml',
  '.png': 'image/png',
  '.ico': 'image/x-icon',
  '.txt': 'text/plain; charset=utf-8',
};

// What is worth compressing (the PNG icons are compressed already).
const compressible = new Set(['.html', '.js', '.mjs', '.css', '.json', '.webmanifest', '.wasm', '.ts', '.csv', '.svg', '.txt']);

// The same policy as the page's <meta> (a header also covers the worker and the service worker).
const csp = [
  "default-src 'self'",
  "script-src 'self' 'wasm-unsafe-eval'",
  "worker-src 'self' blob:",
  "style-src 'self'",
  "img-src 'self' data: blob:",
  "connect-src 'self'",
  "manifest-src 'self'",
  "object-src 'none'",
  "base-uri 'none'",
  "form-action 'none'",
].join('; ');

function parseArgs(argv) {
  let port = 8080;
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === '--port' || a === '-p') port = Number(argv[++i]);
    else if (a.startsWith('--port=')) port = Number(a.slice(7));
    else if (a === '--help' || a === '-h') {
      console.log('usage: node scripts/serve.mjs [--port N]');
      process.exit(0);
    } else {
      console.error(`unknown argument ${a}; usage: node scripts/serve.mjs [--port N]`);
      process.exit(2);
    }
  }
  if (!Number.isInteger(port) || port < 0 || port > 65535) {
    console.error(`--port needs an integer 0..65535, got ${port}`);
    process.exit(2);
  }
  return { port };
}

async function resolveFile(urlPath) {
  let decoded;
  try {
    decoded = decodeURIComponent(urlPath);
  } catch {
    return null;
  }
  if (decoded.includes('\0')) return null;
  for (const [prefix, dir] of mounts) {
    if (!decoded.startsWith(prefix)) continue;
    let rel = decoded.slice(prefix.length);
    if (rel === '' || rel.endsWith('/')) rel += 'index.html';
    const file = path.resolve(dir, rel);
    if (file !== dir && !file.startsWith(dir + path.sep)) return null; // no ../ escapes
    try {
      const s = await stat(file);
      if (s.isDirectory()) return resolveFile(prefix + rel + '/');
      if (s.isFile()) return file;
    } catch {
      /* fall through */
    }
    return null;
  }
  return null;
}

const brotli = promisify(zlib.brotliCompress);
const gzip = promisify(zlib.gzip);

/** file -> { mtimeMs, size, entry: Promise<{ body, hash, lastModified, encoded: { br?, gzip? } }> } */
const cache = new Map();

/** The file's bytes, hash and Last-Modified, read once per mtime and size. */
function entryFor(file, s) {
  const hit = cache.get(file);
  if (hit && hit.mtimeMs === s.mtimeMs && hit.size === s.size) return hit.entry;
  const entry = readFile(file).then((body) => ({
    body,
    hash: createHash('sha256').update(body).digest('base64url').slice(0, 32),
    lastModified: new Date(Math.floor(s.mtimeMs / 1000) * 1000).toUTCString(),
    encoded: {},
  }));
  const slot = { mtimeMs: s.mtimeMs, size: s.size, entry };
  cache.set(file, slot);
  entry.catch(() => { if (cache.get(file) === slot) cache.delete(file); }); // a failed read is tried again next time
  return entry;
}

/** The entry's body in `coding` ('br' or 'gzip'), made once; null where it would not be smaller. */
function encodedBody(e, coding) {
  e.encoded[coding] ??= (coding === 'br'
    ? brotli(e.body, { params: {
      [zlib.constants.BROTLI_PARAM_QUALITY]: e.body.length > 512 * 1024 ? 9 : 11,
      [zlib.constants.BROTLI_PARAM_SIZE_HINT]: e.body.length,
    } })
    : gzip(e.body, { level: 9 })
  ).then((z) => (z.length < e.body.length ? z : null), () => null); // (sent as it is if that fails)
  return e.encoded[coding];
}

/** 'br', 'gzip' or null (identity) for an Accept-Encoding header: the highest q, br on a tie. */
function chooseEncoding(header) {
  if (!header) return null;
  const q = new Map();
  for (const part of header.split(',')) {
    const [name, ...params] = part.trim().toLowerCase().split(';');
    if (!name) continue;
    let v = 1;
    for (const p of params) {
      const m = /^\s*q\s*=\s*([0-9.]+)\s*$/.exec(p);
      if (m) v = Number(m[1]);
    }
    q.set(name === 'x-gzip' ? 'gzip' : name, Number.isFinite(v) ? v : 0);
  }
  const star = q.get('*');
  const of = (c) => q.get(c) ?? star ?? 0;
  const br = of('br'), gz = of('gzip');
  if (br > 0 && br >= gz) return 'br';
  if (gz > 0) return 'gzip';
  return null;
}

/** Whether an If-None-Match header names `etag` (weak comparison, as RFC 9110 asks for GET/HEAD). */
function noneMatchHits(header, etag) {
  const bare = (t) => t.trim().replace(/^W\//, '');
  return header.split(',').some((t) => t.trim() === '*' || bare(t) === etag);
}

const server = http.createServer(async (req, res) => {
  const send = (code, body, type = 'text/plain; charset=utf-8', extra = {}) => {
    res.writeHead(code, { 'Content-Type': type, 'Cache-Control': 'no-store', 'Content-Security-Policy': csp, ...extra });
    res.end(req.method === 'HEAD' ? undefined : body);
  };
  if (req.method !== 'GET' && req.method !== 'HEAD') return send(405, 'method not allowed\n', undefined, { Allow: 'GET, HEAD' });
  let url;
  try {
    // (a path is appended, not resolved: new URL('//', base) would throw and stop the server)
    url = new URL(req.url.startsWith('/') ? `http://127.0.0.1${req.url}` : req.url);
  } catch {
    return send(400, 'bad request\n');
  }
  const file = await resolveFile(url.pathname);
  if (!file) return send(404, `not found: ${url.pathname}\n`);
  try {
    const s = await stat(file);
    const e = await entryFor(file, s);
    const ext = path.extname(file).toLowerCase();
    const headers = {
      'Content-Type': types[ext] ?? 'application/octet-stream',
      'Cache-Control': 'no-cache',
      'Last-Modified': e.lastModified,
      'X-Content-Type-Options': 'nosniff',
      'Content-Security-Policy': csp,
    };
    let body = e.body;
    let etag = `"${e.hash}"`;
    if (compressible.has(ext)) {
      headers.Vary = 'Accept-Encoding';
      const coding = chooseEncoding(req.headers['accept-encoding']);
      const z = coding && (await encodedBody(e, coding));
      if (z) {
        body = z;
        etag = `"${e.hash}.${coding === 'br' ? 'br' : 'gz'}"`;
        headers['Content-Encoding'] = coding;
      }
    }
    headers.ETag = etag;
    const inm = req.headers['if-none-match'];
    const ims = req.headers['if-modified-since'];
    const notModified = inm !== undefined
      ? noneMatchHits(inm, etag)
      : ims !== undefined && !Number.isNaN(Date.parse(ims)) && Date.parse(e.lastModified) <= Date.parse(ims);
    if (notModified) {
      delete headers['Content-Type'];
      delete headers['Content-Encoding'];
      res.writeHead(304, headers);
      return res.end();
    }
    headers['Content-Length'] = body.length;
    res.writeHead(200, headers);
    res.end(req.method === 'HEAD' ? undefined : body);
  } catch (e) {
    send(500, `cannot read ${url.pathname}: ${e.message}\n`);
  }
});

const { port } = parseArgs(process.argv.slice(2));
server.on('error', (e) => {
  console.error(`cannot listen on 127.0.0.1:${port}: ${e.message}`);
  process.exit(1);
});
// pkg/ is committed; build it only where it is missing (a clone that dropped it, a fresh edit).
if (!existsSync(path.join(root, 'pkg', 'fluxcal_bg.wasm'))) {
  console.log('pkg/ is missing: building it with scripts/build-wasm.sh (needs scripts/setup.sh once)…');
  const built = spawnSync('bash', [path.join(root, 'scripts', 'build-wasm.sh')], { stdio: 'inherit' });
  if (built.status !== 0) {
    console.error('could not build pkg/: run `bash scripts/setup.sh`, then try again');
    process.exit(1);
  }
}

server.listen(port, '127.0.0.1', () => {
  console.log(`fluxcal page: http://127.0.0.1:${server.address().port}/`);
});
for (const sig of ['SIGINT', 'SIGTERM']) process.on(sig, () => server.close(() => process.exit(0)));
