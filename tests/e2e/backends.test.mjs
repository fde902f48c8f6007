// Which renderer module the page loads (web/wasm.js): WebGPU's where the browser has it, and
// WebGL2's when WebGPU has no adapter (as on many Linux browsers), each fetched once.
//
//   cd tests && node --test e2e/backends.test.mjs

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { launch, pixels } from './harness.mjs';

let h;

before(async () => {
  h = await launch();
});

after(async () => {
  await h?.close();
});

/** Loads the page and returns the backend in use, the wasm files fetched and whether the view shows the card. */
async function load(url) {
  const { page } = h;
  const wasm = [];
  const onRequest = (r) => {
    if (r.url().endsWith('.wasm')) wasm.push(new URL(r.url()).pathname);
  };
  page.on('request', onRequest);
  await page.goto(url);
  await page.waitForFunction(() => document.body.classList.contains('ready') && performance.getEntriesByName('popup:first-card').length, null, { timeout: 90_000 });
  page.off('request', onRequest);
  await h.frames();
  const { data: d } = await pixels(page, await page.locator('#view3d').screenshot());
  const [r0, g0, b0] = [d[0], d[1], d[2]]; // a corner: the background
  let fg = 0;
  for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - r0) + Math.abs(d[i + 1] - g0) + Math.abs(d[i + 2] - b0) > 40) fg++;
  const drawn = fg / (d.length / 4);
  return { backend: await page.locator('#backend').textContent(), wasm: wasm.sort(), drawn };
}

test('with WebGPU the page loads only the WebGPU renderer module', async () => {
  const r = await load(h.url);
  assert.equal(r.backend, 'WebGPU');
  assert.deepEqual(r.wasm, ['/web/pkg-webgpu/popup_webgpu_bg.wasm', '/web/pkg/popup_bg.wasm']);
  assert.ok(r.drawn > 0.05, `the card is drawn (${(100 * r.drawn).toFixed(1)} %)`);
});

test('without a WebGPU adapter the page falls back to the WebGL2 module and draws', async () => {
  // What a browser with navigator.gpu but no usable adapter answers.
  await h.page.addInitScript(() => {
    if (navigator.gpu) navigator.gpu.requestAdapter = async () => null;
  });
  const r = await load(`${h.url}?fallback`);
  assert.equal(r.backend, 'WebGL2');
  assert.deepEqual(r.wasm, ['/web/pkg-webgl/popup_webgl_bg.wasm', '/web/pkg-webgpu/popup_webgpu_bg.wasm', '/web/pkg/popup_bg.wasm']);
  assert.ok(r.drawn > 0.05, `the card is drawn (${(100 * r.drawn).toFixed(1)} %)`);
  assert.deepEqual(h.consoleErrors, []);
});
