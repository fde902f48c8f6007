// Checks a module that wasm-opt wrote against the module it read (scripts/build-web.sh runs it
// after wasm-opt):   node scripts/wasm-opt-check.mjs BEFORE_bg.wasm AFTER
// AFTER must compile, have BEFORE's imports and exports, load with BEFORE's wasm-bindgen glue
// (BEFORE.js) and make the same sample card (timings aside). Exit code 1, with the reason,
// when it does not: build-web.sh then keeps BEFORE.
import { readFileSync } from 'node:fs';
import { pathToFileURL } from 'node:url';

const [beforePath, afterPath] = process.argv.slice(2);
const glue = pathToFileURL(beforePath.replace(/_bg\.wasm$/, '.js')).href;

/** @param {string} path @param {string} tag */
async function load(path, tag) {
  const module = new WebAssembly.Module(readFileSync(path));
  const sig = (/** @type {{ module?: string, name: string, kind: string }[]} */ l) =>
    l.map((e) => `${e.module ?? ''} ${e.name} ${e.kind}`).sort().join('\n');
  // A query string makes each import a fresh instance of the glue.
  const m = await import(`${glue}?${tag}`);
  m.initSync({ module });
  const { timings, ...card } = m.generateSample();
  const json = JSON.stringify(card, (_, v) => (ArrayBuffer.isView(v) ? Buffer.from(v.buffer, v.byteOffset, v.byteLength).toString('base64') : v));
  return { imports: sig(WebAssembly.Module.imports(module)), exports: sig(WebAssembly.Module.exports(module)), json };
}

try {
  const before = await load(beforePath, 'before');
  const after = await load(afterPath, 'after');
  for (const k of /** @type {const} */ (['imports', 'exports'])) {
    if (before[k] !== after[k]) throw new Error(`its ${k} differ from the input's`);
  }
  if (before.json !== after.json) throw new Error('it makes another sample card than the input');
} catch (err) {
  console.error(`    wasm-opt's output ${afterPath} cannot be used: ${err instanceof Error ? err.message : err}`);
  process.exit(1);
}
