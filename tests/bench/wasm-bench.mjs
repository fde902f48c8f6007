// The wasm side of the benchmark: runs `benchmark()` from web/pkg in headless Chromium (in a
// page, one thread) on the same models and resolutions as the native popup-bench, and prints
// a table with the wasm/native ratio when given the native results (JSON from
// `popup-bench --json`). Run by scripts/bench.sh.
//
//   node tests/bench/wasm-bench.mjs NATIVE.json [--runs 5] [--sizes 64,128,256,512]
//     [--models building-small-c,organic,deep,stair,wedge] [--no-search]

import { readFileSync, existsSync, mkdtempSync, rmSync } from 'node:fs';
import { join } from 'node:path';
import { tmpdir } from 'node:os';
import { chromium } from 'playwright-core';
import { startServer, REPO_ROOT } from '../../web/serve.mjs';

const args = process.argv.slice(2);
const nativePath = args[0];
let runs = 5;
let sizes = [64, 128, 256, 512];
let models = ['building-small-c', 'organic', 'deep', 'stair', 'wedge'];
let search = true;
for (let i = 1; i < args.length; i += 2) {
  if (args[i] === '--no-search') { search = false; i -= 1; }
  else if (args[i] === '--runs') runs = Number(args[i + 1]);
  else if (args[i] === '--sizes') sizes = args[i + 1].split(',').map(Number);
  else if (args[i] === '--models') models = args[i + 1].split(',');
}
const native = nativePath && existsSync(nativePath) ? JSON.parse(readFileSync(nativePath, 'utf8')) : [];
if (!existsSync(join(REPO_ROOT, 'web/pkg/popup_bg.wasm'))) {
  console.error('web/pkg is missing: run scripts/build-web.sh first');
  process.exit(1);
}
// A model named after a GLB of tests/models (building-small-c, building-small-b, …) is read from
// it; the others are built in memory by name.
const glb = (name) => {
  const path = join(REPO_ROOT, `tests/models/${name}.glb`);
  return existsSync(path) ? [...readFileSync(path)] : null;
};

const server = await startServer({ port: 0 });
const userDataDir = mkdtempSync(join(tmpdir(), 'popup-bench-'));
const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath: '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run'],
});
const rows = [];
try {
  for (const name of models) {
    const bytes = glb(name);
    for (const n of sizes) {
      // A fresh page per row: wasm memory only grows, so its size after the row is the row's peak.
      const page = await context.newPage();
      await page.goto(new URL('web/bench.html', server.url).href);
      const r = await page.evaluate(async ({ bytes, name, n, runs, search }) => {
        const m = await import('./pkg/popup.js');
        await m.default();
        return m.benchmark(bytes ? new Uint8Array(bytes) : null, name, n, runs, search);
      }, { bytes, name, n, runs, search });
      await page.close();
      const nat = native.find((x) => x.model === name && x.n === n);
      rows.push({ name, n, r, nat });
      const ratio = nat ? (r.total / nat.total).toFixed(2) : '-';
      const outRatio = nat ? (r.stages.outputs / nat.outputs).toFixed(2) : '-';
      console.log(`| ${name} | ${n} | ${Object.values(r.stages).map((v) => v.toFixed(1)).join(' | ')} | ${r.total.toFixed(1)} | ${nat ? nat.total.toFixed(1) : '-'} | ${ratio} | ${outRatio} | ${(r.memoryBytes / 1048576).toFixed(0)} | ${nat ? nat.peakMb.toFixed(1) : '-'} | ${search ? r.search.toFixed(0) : '-'} | ${nat && nat.search != null ? nat.search.toFixed(0) : '-'} |`);
    }
  }
} finally {
  await context.close();
  await server.close();
  rmSync(userDataDir, { recursive: true, force: true });
}
