// Drops the `name` custom section (function names for stack traces, 10-20 % of a release
// module) from the wasm files given, in place. Every other section is kept byte for byte.
//   node scripts/wasm-strip-names.mjs web/pkg/popup_bg.wasm ...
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

for (const file of process.argv.slice(2)) {
  const b = readFileSync(file);
  if (b.readUInt32LE(0) !== 0x6d736100) throw new Error(`${file} is not a wasm module`);
  const keep = [b.subarray(0, 8)];
  let i = 8;
  let dropped = 0;
  while (i < b.length) {
    const start = i;
    const id = b[i++];
    const [size, body] = leb(b, i);
    i = body + size;
    if (id === 0) {
      const [len, at] = leb(b, body);
      if (b.subarray(at, at + len).toString() === 'name') {
        dropped += i - start;
        continue;
      }
    }
    keep.push(b.subarray(start, i));
  }
  writeFileSync(file, Buffer.concat(keep));
  console.log(`    ${file}: name section dropped (${Math.round(dropped / 1024)} KiB)`);
}
