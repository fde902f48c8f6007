// Size and speed of the page as it loads: what it fetches (raw, as sent by web/serve.mjs with
// compression, and gzip -9), and the time from navigation to the first card on screen (the
// frame that draws it: the `popup:first-card` mark of web/view3d.js), in headless Chromium.
// A measurement, not a test: it prints figures and fails only if the page does not load.
//
//   bash scripts/build-web.sh && node tests/bench/first-card.mjs [RUNS]   (default 7)

import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { gzipSync } from 'node:zlib';
import { launch, ROOT } from '../e2e/harness.mjs';

const runs = Number(process.argv[2] ?? 7);
const h = await launch();
const kb = (n) => `${(n / 1024).toFixed(0)} KiB`;
const mb = (n) => `${(n / 1e6).toFixed(2)} MB`;
try {
  const { page } = h;
  const times = [];
  let resources = [];
  for (let i = 0; i <= runs; i++) {
    await page.goto(`${h.url}?run=${i}`);
    const t = await page.waitForFunction(() => performance.getEntriesByName('popup:first-card')[0]?.startTime, null, { timeout: 60_000 });
    const ms = await t.jsonValue();
    if (i > 0) times.push(ms); // the first load warms the server's compression cache
    resources = await page.evaluate(() => performance.getEntriesByType('resource').map((r) => ({
      path: new URL(r.name).pathname, raw: r.decodedBodySize, sent: r.encodedBodySize,
    })));
  }
  const doc = readFileSync(join(ROOT, 'index.html'));
  const rows = [{ path: '/index.html', raw: doc.length, sent: gzipSync(doc, { level: 9 }).length }, ...resources];
  let raw = 0;
  let sent = 0;
  let gz = 0;
  console.log('| file | raw | sent (brotli) | gzip -9 |');
  console.log('|---|---|---|---|');
  for (const r of rows) {
    const bytes = readFileSync(join(ROOT, r.path));
    const g = gzipSync(bytes, { level: 9 }).length;
    raw += bytes.length;
    sent += r.sent || bytes.length;
    gz += g;
    if (bytes.length > 20_000) console.log(`| ${r.path} | ${kb(bytes.length)} | ${kb(r.sent)} | ${kb(g)} |`);
  }
  console.log(`| all ${rows.length} files | ${mb(raw)} | ${mb(sent)} | ${mb(gz)} |`);
  times.sort((a, b) => a - b);
  const median = times[Math.floor(times.length / 2)];
  console.log(`\nnavigation to first card on screen: median ${Math.round(median)} ms over ${times.length} loads (min ${Math.round(times[0])}, max ${Math.round(times.at(-1))})`);
} finally {
  await h.close();
}
