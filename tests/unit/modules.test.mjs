// The page's modules (web/*.js): none touches the DOM or wires a listener when it is imported
// (here there is no document and no window, so one that did would throw), and their imports
// have no cycle.   cd tests && npm run unit

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readdirSync, readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';

const WEB = fileURLToPath(new URL('../../web/', import.meta.url));
// app.js runs main() when imported, and boot.js starts loading the wasm before it; worker.js
// is a worker's script; popup-card.js defines the <popup-card> element when imported (what a
// site's one script tag is for).
const ENTRY = new Set(['app.js', 'boot.js', 'worker.js', 'popup-card.js']);
const modules = readdirSync(WEB).filter((f) => f.endsWith('.js')).sort();

/** The page modules a module imports (`import … from './name.js'`; not the wasm package in pkg/). */
const importsOf = (file) =>
  [...readFileSync(WEB + file, 'utf8').matchAll(/^import\b[^;]*?'\.\/([\w-]+\.js)'/gm)].map((m) => m[1]);

test('the page has its modules, each type-checked', () => {
  assert.ok(modules.length >= 10, modules.join(' '));
  for (const f of modules) assert.match(readFileSync(WEB + f, 'utf8'), /^\/\/ @ts-check\n/, `${f} starts with // @ts-check`);
});

test('every page module imports without a DOM', async () => {
  assert.equal(typeof document, 'undefined');
  assert.equal(typeof window, 'undefined');
  for (const f of modules.filter((m) => !ENTRY.has(m))) {
    await assert.doesNotReject(import(WEB + f), `importing ${f}`);
  }
});

test('the modules\' imports have no cycle, and app.js imports the ones that wire the page', () => {
  const graph = new Map(modules.map((f) => [f, importsOf(f)]));
  for (const [f, deps] of graph) for (const d of deps) assert.ok(graph.has(d), `${f} imports ${d}, which is not in web/`);
  const done = new Set();
  const visit = (f, path) => {
    if (path.includes(f)) assert.fail(`import cycle: ${[...path.slice(path.indexOf(f)), f].join(' → ')}`);
    if (done.has(f)) return;
    for (const d of graph.get(f)) visit(d, [...path, f]);
    done.add(f);
  };
  for (const f of modules) visit(f, []);
  // Each attach…() is called by app.js, the only entry module.
  for (const f of modules.filter((m) => !ENTRY.has(m))) {
    for (const [, name] of readFileSync(WEB + f, 'utf8').matchAll(/^export function (attach\w*)/gm)) {
      assert.match(readFileSync(WEB + 'app.js', 'utf8'), new RegExp(`\\b${name}\\(`), `app.js calls ${name}() of ${f}`);
    }
  }
});
