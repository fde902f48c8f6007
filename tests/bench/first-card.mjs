// Size and speed of the page as it loads: what it fetches, page and worker (raw, as sent by
// web/serve.mjs with compression, and gzip -9), and the time from navigation to the first card
// on screen (the frame that draws it in 3D: the `popup:first-card` mark of web/view3d.js; and
// `popup:card-received`, when the card arrives and its layout is drawn), in headless Chromium.
// A measurement, not a test: it prints figures and fails only if the page does not load.
//
//   bash scripts/build-web.sh && node tests/bench/first-card.mjs [RUNS [BACKEND]]
//   (default 7 loads after one to warm up; BACKEND webgl2 measures the WebGL2 module's page)

import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { gzipSync } from 'node:zlib';
import { launch, ROOT } from '../e2e/harness.mjs';

const runs = Number(process.argv[2] ?? 7);
const backend = process.argv[3] ? `&backend=${encodeURIComponent(process.argv[3])}` : '';
const h = await launch();
const kb = (n) => `${(n / 1024).toFixed(0)} KiB`;
const mb = (n) => `${(n / 1e6).toFixed(2)} MB`;
try {
  const { page } = h;
  const times = [];
  const layoutTimes = [];
  /** @type {Map<string, number>} path → bytes sent (Content-Length), for the last load */
  let sentBy = new Map();
  // Page and worker requests alike (the worker fetches its script and the generator's JS).
  page.on('response', async (r) => {
    const u = new URL(r.url());
    if (u.protocol !== 'http:' || u.origin !== new URL(h.url).origin) return;
    sentBy.set(u.pathname === '/' ? '/index.html' : u.pathname, Number((await r.allHeaders())['content-length'] ?? 0));
  });
  let marks = [];
  for (let i = 0; i <= runs; i++) {
    sentBy = new Map();
    await page.goto(`${h.url}?run=${i}${backend}`);
    const t = await page.waitForFunction(() => performance.getEntriesByName('popup:first-card')[0]?.startTime, null, { timeout: 60_000 });
    const ms = await t.jsonValue();
    await page.waitForLoadState('networkidle');
    marks = await page.evaluate(() => performance.getEntriesByType('mark').map((m) => `${m.name.replace('popup:', '')} ${Math.round(m.startTime)}`));
    // The first load warms the server's compression cache.
    if (i > 0) {
      times.push(ms);
      layoutTimes.push(await page.evaluate(() => performance.getEntriesByName('popup:card-received')[0].startTime));
    }
  }
  let raw = 0;
  let sent = 0;
  let gz = 0;
  console.log('| file | raw | sent (brotli) | gzip -9 |');
  console.log('|---|---|---|---|');
  for (const [path, bytesSent] of [...sentBy].sort()) {
    const bytes = readFileSync(join(ROOT, path));
    const g = gzipSync(bytes, { level: 9 }).length;
    raw += bytes.length;
    sent += bytesSent;
    gz += g;
    if (bytes.length > 20_000) console.log(`| ${path} | ${kb(bytes.length)} | ${kb(bytesSent)} | ${kb(g)} |`);
  }
  console.log(`| all ${sentBy.size} files | ${mb(raw)} | ${mb(sent)} | ${mb(gz)} |`);
  console.log(`\nthe last load's marks (ms after navigation): ${marks.join(', ')}`);
  times.sort((a, b) => a - b);
  const median = times[Math.floor(times.length / 2)];
  layoutTimes.sort((a, b) => a - b);
  console.log(`navigation to first card in the 3D view: median ${Math.round(median)} ms over ${times.length} loads (min ${Math.round(times[0])}, max ${Math.round(times.at(-1))})`);
  console.log(`navigation to first card made (its layout on screen): median ${Math.round(layoutTimes[Math.floor(layoutTimes.length / 2)])} ms`);
} finally {
  await h.close();
}
