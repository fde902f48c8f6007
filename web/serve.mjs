// A small static file server for the Popup page: no dependencies, no caching, correct MIME
// types (application/wasm for compileStreaming), and compression (brotli, else gzip) of text
// and wasm for a client that accepts it. Serves the repository root on 127.0.0.1.
//
//   node web/serve.mjs            # PORT from the environment, default 8080
//   import { startServer } from './web/serve.mjs'   # the e2e tests: port 0 = a free port
//
// Only GET and HEAD; no directory listings; dotfiles and build directories are never served.

import { createServer } from 'node:http';
import { createReadStream } from 'node:fs';
import { readFile, stat } from 'node:fs/promises';
import { brotliCompress, constants as zlib, gzip } from 'node:zlib';
import { promisify } from 'node:util';
import { extname, join, normalize, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const MIME = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json; charset=utf-8',
  '.wasm': 'application/wasm',
  '.svg': 'image/svg+xml',
  '.png': 'image/png',
  '.ico': 'image/x-icon',
  '.txt': 'text/plain; charset=utf-8',
  '.md': 'text/markdown; charset=utf-8',
  '.map': 'application/json; charset=utf-8',
  '.ts': 'text/plain; charset=utf-8',
  '.glb': 'model/gltf-binary',
  '.gltf': 'model/gltf+json',
  '.bin': 'application/octet-stream',
  '.fold': 'application/json; charset=utf-8',
};

// The same policy as the page's meta tag, also sent as a header so that it covers the worker.
export const CSP =
  "default-src 'self'; script-src 'self' 'wasm-unsafe-eval'; worker-src 'self'; style-src 'self'; " +
  "img-src 'self' data: blob:; connect-src 'self'; object-src 'none'; base-uri 'none'";

// What is worth compressing, and how: brotli at quality 6 (within 10 % of its best at a
// twentieth of the time), gzip at level 9. Compressed bodies are kept while the file is
// unchanged (same size and mtime).
const COMPRESSIBLE = new Set(['.html', '.js', '.mjs', '.css', '.json', '.wasm', '.svg', '.txt', '.md', '.map', '.ts', '.gltf', '.fold']);
const ENCODERS = {
  br: (/** @type {Buffer} */ b) => promisify(brotliCompress)(b, { params: { [zlib.BROTLI_PARAM_QUALITY]: 6, [zlib.BROTLI_PARAM_SIZE_HINT]: b.length } }),
  gzip: (/** @type {Buffer} */ b) => promisify(gzip)(b, { level: 9 }),
};
/** @type {Map<string, { key: string, body: Promise<Buffer> }>} */
const compressed = new Map();

/** The encoding to answer with: brotli if accepted, else gzip, else none. @param {string | undefined} accept */
export function pickEncoding(accept) {
  const list = (accept ?? '').split(',').map((s) => s.trim().split(';'));
  const ok = (/** @type {string} */ name) => list.some(([n, q]) => n === name && !/^q=0(\.0*)?$/.test((q ?? '').trim()));
  return ok('br') ? 'br' : ok('gzip') ? 'gzip' : null;
}

/** @param {string} file @param {import('node:fs').Stats} info @param {'br' | 'gzip'} enc */
function compressedBody(file, info, enc) {
  const key = `${info.size}:${info.mtimeMs}`;
  const id = `${enc}:${file}`;
  let hit = compressed.get(id);
  if (!hit || hit.key !== key) {
    hit = { key, body: readFile(file).then(ENCODERS[enc]) };
    hit.body.catch(() => compressed.delete(id));
    compressed.set(id, hit);
  }
  return hit.body;
}

const BLOCKED_TOP = new Set(['target', 'node_modules', 'crate', 'scripts']);

export const REPO_ROOT = resolve(fileURLToPath(new URL('..', import.meta.url)));

function send(res, status, text) {
  res.writeHead(status, {
    'Content-Type': 'text/plain; charset=utf-8',
    'Cache-Control': 'no-store',
    'X-Content-Type-Options': 'nosniff',
  });
  res.end(text);
}

function handler(root, log, blocked) {
  return async (req, res) => {
    if (req.method !== 'GET' && req.method !== 'HEAD') {
      res.setHeader('Allow', 'GET, HEAD');
      return send(res, 405, 'method not allowed\n');
    }
    let pathname;
    try {
      pathname = decodeURIComponent(new URL(req.url, 'http://localhost').pathname);
    } catch {
      return send(res, 400, 'bad request\n');
    }
    if (pathname.endsWith('/')) pathname += 'index.html';
    const parts = pathname.split('/').filter(Boolean);
    if (parts.some((p) => p.startsWith('.') || p.includes('\0')) || blocked.has(parts[0])) {
      return send(res, 404, 'not found\n');
    }
    const file = normalize(join(root, ...parts));
    if (file !== root && !file.startsWith(root + sep)) return send(res, 404, 'not found\n');
    let info;
    try {
      info = await stat(file);
    } catch {
      if (log) log(`404 ${pathname}`);
      return send(res, 404, 'not found\n');
    }
    if (!info.isFile()) return send(res, 404, 'not found\n');
    const ext = extname(file).toLowerCase();
    const headers = {
      'Content-Type': MIME[ext] || 'application/octet-stream',
      'Cache-Control': 'no-store',
      'X-Content-Type-Options': 'nosniff',
      'Content-Security-Policy': CSP,
      'Cross-Origin-Opener-Policy': 'same-origin',
      'Referrer-Policy': 'no-referrer',
      Vary: 'Accept-Encoding',
    };
    const enc = COMPRESSIBLE.has(ext) && info.size > 1024 ? pickEncoding(req.headers['accept-encoding']) : null;
    if (enc) {
      let body;
      try {
        body = await compressedBody(file, info, enc);
      } catch {
        return send(res, 500, 'could not read the file\n');
      }
      res.writeHead(200, { ...headers, 'Content-Encoding': enc, 'Content-Length': body.length });
      return res.end(req.method === 'HEAD' ? undefined : body);
    }
    res.writeHead(200, { ...headers, 'Content-Length': info.size });
    if (req.method === 'HEAD') return res.end();
    createReadStream(file)
      .on('error', () => res.destroy())
      .pipe(res);
  };
}

/**
 * Starts the server. Resolves to { url, port, close() } once it listens.
 * `blocked`: top-level directories never served (default: the repository's build and source
 * directories; a site that installed the package serves its node_modules).
 * @param {{ root?: string, port?: number, host?: string, log?: (line: string) => void, blocked?: Iterable<string> }} [opts]
 */
export function startServer({ root = REPO_ROOT, port = 0, host = '127.0.0.1', log, blocked = BLOCKED_TOP } = {}) {
  const absRoot = resolve(root);
  const server = createServer(handler(absRoot, log, new Set(blocked)));
  return new Promise((resolveStart, reject) => {
    server.once('error', reject);
    server.listen(port, host, () => {
      const actual = server.address().port;
      resolveStart({
        url: `http://${host}:${actual}/`,
        port: actual,
        server,
        close: () => new Promise((r) => { server.closeAllConnections?.(); server.close(() => r()); }),
      });
    });
  });
}

// Run as a program.
if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const port = Number(process.env.PORT ?? 8080);
  if (!Number.isInteger(port) || port < 0 || port > 65535) {
    console.error(`serve: PORT must be a port number, got '${process.env.PORT}'`);
    process.exit(1);
  }
  startServer({ port, log: (l) => console.log(l) }).then(
    ({ url }) => console.log(`Popup is running at ${url}`),
    (err) => {
      console.error(`serve: cannot listen on 127.0.0.1:${port}: ${err.message}`);
      process.exit(1);
    },
  );
}
