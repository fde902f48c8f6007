// Checks a module that wasm-opt wrote against the module it read (scripts/build-web.sh runs it
// after wasm-opt):   node scripts/wasm-opt-check.mjs BEFORE_bg.wasm AFTER
// AFTER must compile, have BEFORE's exports and imports (or fewer: wasm-opt drops an import
// that no code calls any more), load with BEFORE's wasm-bindgen glue
// (BEFORE.js) and give the same answers: the generator (web/pkg) the same sample card (timings
// aside); a renderer module, which draws only in a browser (the e2e tests check its
// pictures), the same options, presets, sheet frame and version. Exit code 1, with the
// reason, when it does not: build-web.sh then keeps BEFORE.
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
  let answers;
  if (m.generateSample) {
    const { timings, ...card } = m.generateSample();
    answers = card;
  } else {
    answers = {
      defaults: m.defaultOptions(),
      presets: ['hand', 'cutter', 'laser'].map((p) => m.presetOptions(p)),
      frame: m.sheetFrame(64, 40, 24, 297, 210, 10),
      version: m.version(),
    };
  }
  const json = JSON.stringify(answers, (_, v) => (ArrayBuffer.isView(v) ? Buffer.from(v.buffer, v.byteOffset, v.byteLength).toString('base64') : v));
  return { imports: sig(WebAssembly.Module.imports(module)), exports: sig(WebAssembly.Module.exports(module)), json };
}

try {
  const before = await load(beforePath, 'before');
  const after = await load(afterPath, 'after');
  if (before.exports !== after.exports) throw new Error("its exports differ from the input's");
  const imported = new Set(before.imports.split('\n'));
  const added = after.imports.split('\n').filter((i) => !imported.has(i));
  if (added.length) throw new Error(`it imports what the input does not: ${added.join(', ')}`);
  if (before.json !== after.json) throw new Error('it gives other answers than the input');
} catch (err) {
  console.error(`    wasm-opt's output ${afterPath} cannot be used: ${err instanceof Error ? err.message : err}`);
  process.exit(1);
}
