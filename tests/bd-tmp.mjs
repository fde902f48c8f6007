import { launch } from './e2e/harness.mjs';
const h = await launch();
const { page } = h;
for (let i = 0; i < 4; i++) {
  await page.goto(`${h.url}?r=${i}&backend=${process.argv[2] ?? ""}`);
  await page.waitForFunction(() => performance.getEntriesByName('popup:first-card')[0], null, { timeout: 60000 });
  const r = await page.evaluate(() => ({
    res: performance.getEntriesByType('resource').filter((e) => /wasm|app.js|boot.js|popup_webgpu.js|worker.js/.test(e.name)).map((e) => [e.name.split('/').pop(), Math.round(e.startTime), Math.round(e.responseEnd)]),
    dcl: Math.round(performance.getEntriesByType('navigation')[0].domContentLoadedEventEnd),
    first: Math.round(performance.getEntriesByName('popup:first-card')[0].startTime),
    marks: performance.getEntriesByType("mark").map((m) => [m.name.slice(6), Math.round(m.startTime)]), backend: document.getElementById("backend").textContent,
    ms: Math.round(window.__popup?.shown?.ms ?? -1),
  }));
  console.log(JSON.stringify(r));
}
await h.close();
