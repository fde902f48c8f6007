// Checks a module that wasm-opt wrote against the module it read, and repairs the one fault
// seen in it (scripts/build-web.sh runs it after wasm-opt):
//   node scripts/wasm-opt-check.mjs BEFORE.wasm AFTER.wasm
// Debian's binaryen 108 writes the export of wasm-bindgen's externref table
// (`__wbindgen_externrefs`) with the index of the function table: the page then fails at
// start-up in `__wbindgen_init_externref_table`. Each exported table is pointed back at the
// (only) table of the element type it had before. AFTER is rewritten in place; the exit code
// is 1, with the reason, when AFTER cannot be used (its imports or exports differ from
// BEFORE's, an export cannot be repaired, or it does not compile): build-web.sh then keeps
// BEFORE.
import { readFileSync, writeFileSync } from 'node:fs';

/** @param {Uint8Array} b @param {number} i @returns {[number, number]} value, next offset */
function leb(b, i) {
  let v = 0;
  let shift = 0;
  for (;;) {
    const x = b[i++];
    v += (x & 0x7f) * 2 ** shift;
    shift += 7;
    if (x < 0x80) return [v, i];
  }
}

/** The tables' element types (imported ones first) and the exports, with where each export's
 * index is written. Only what this check needs: table imports are counted, not typed.
 * @param {Uint8Array} b */
function parse(b) {
  if (b.length < 8 || b[0] !== 0 || b[1] !== 0x61 || b[2] !== 0x73 || b[3] !== 0x6d) {
    throw new Error('not a wasm module');
  }
  /** @type {(number | null)[]} */
  const tables = [];
  /** @type {{ name: string, kind: number, index: number, at: number, len: number }[]} */
  const exports = [];
  /** @type {string[]} */
  const imports = [];
  let i = 8;
  while (i < b.length) {
    const id = b[i++];
    const [size, body] = leb(b, i);
    i = body + size;
    if (id === 2) {
      let [n, at] = leb(b, body);
      for (; n > 0; n--) {
        let len;
        [len, at] = leb(b, at);
        const mod = Buffer.from(b.subarray(at, at + len)).toString();
        at += len;
        [len, at] = leb(b, at);
        const name = Buffer.from(b.subarray(at, at + len)).toString();
        at += len;
        const kind = b[at++];
        imports.push(`${mod} ${name} ${kind}`);
        if (kind === 0) [, at] = leb(b, at); // function: type index
        else if (kind === 1) { // table: element type, limits
          tables.push(null);
          at += 1;
          const flags = b[at++];
          [, at] = leb(b, at);
          if (flags & 1) [, at] = leb(b, at);
        } else if (kind === 2) { // memory: limits
          const flags = b[at++];
          [, at] = leb(b, at);
          if (flags & 1) [, at] = leb(b, at);
        } else if (kind === 3) at += 2; // global: type, mutability
        else throw new Error(`import kind ${kind} not understood`);
      }
    } else if (id === 4) {
      let [n, at] = leb(b, body);
      for (; n > 0; n--) {
        tables.push(b[at++]);
        const flags = b[at++];
        [, at] = leb(b, at);
        if (flags & 1) [, at] = leb(b, at);
      }
    } else if (id === 7) {
      let [n, at] = leb(b, body);
      for (; n > 0; n--) {
        let len;
        [len, at] = leb(b, at);
        const name = Buffer.from(b.subarray(at, at + len)).toString();
        at += len;
        const kind = b[at++];
        const start = at;
        let index;
        [index, at] = leb(b, at);
        exports.push({ name, kind, index, at: start, len: at - start });
      }
    }
  }
  return { tables, exports, imports };
}

const [beforePath, afterPath] = process.argv.slice(2);
try {
  const before = parse(readFileSync(beforePath));
  const bytes = readFileSync(afterPath);
  const after = parse(bytes);
  const names = (/** @type {{ exports: { name: string, kind: number }[] }} */ m) =>
    m.exports.map((e) => `${e.name} ${e.kind}`).sort().join('\n');
  if (names(before) !== names(after)) throw new Error('its exports differ from the input\'s');
  if ([...before.imports].sort().join('\n') !== [...after.imports].sort().join('\n')) {
    throw new Error('its imports differ from the input\'s');
  }
  let repaired = 0;
  for (const e of after.exports) {
    if (e.kind !== 1) continue;
    const want = before.tables[/** @type {number} */ (before.exports.find((x) => x.name === e.name && x.kind === 1)?.index)];
    if (want == null || after.tables[e.index] === want) continue;
    const same = after.tables.flatMap((t, k) => (t === want ? [k] : []));
    if (same.length !== 1 || same[0] > 0x7f || e.len !== 1) {
      throw new Error(`its export '${e.name}' names a table of another type, and no one table fits`);
    }
    bytes[e.at] = same[0];
    repaired += 1;
  }
  // A new Module compiles and validates it (Node's V8 has the features the page needs).
  new WebAssembly.Module(bytes);
  writeFileSync(afterPath, bytes);
  if (repaired) console.log(`    ${afterPath}: ${repaired} table export(s) repaired after wasm-opt`);
} catch (err) {
  console.error(`    wasm-opt's output ${afterPath} cannot be used: ${err instanceof Error ? err.message : err}`);
  process.exit(1);
}
