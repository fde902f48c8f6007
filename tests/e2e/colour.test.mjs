// End-to-end: a coloured model on the page (DESIGN §3.10). A shared model dropped with its
// texture gives a card in the model's colours — in the 3D view (pixels read from the canvas),
// in the 2D sheet (the print SVG's colour layer) — and the "Model colours" toggle takes them
// away again; a model dropped without its texture still makes a card, with a warning. The
// generator module has no image decoders: the browser decodes the texture (web/images.js) to
// exactly the pixels the PNG holds, and a texture it cannot decode is a warning naming it.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { inflateSync } from 'node:zlib';
import { launch, MODELS, GEN_TIMEOUT, pixels } from './harness.mjs';

const MODEL = join(MODELS, 'building-small-b.glb');
const TEXTURE = join(MODELS, 'Textures/colormap.png');

let h;
let page;

before(async () => {
  h = await launch();
  page = h.page;
  await page.goto(h.url);
  await h.waitForCard(0);
});

after(async () => {
  await h?.close();
});

/**
 * The 3D canvas's pixels, read back through a screenshot: the share of
 * saturated pixels (max − min channel > 60; the paper tints and the background are near grey)
 * and the most common saturated colour (5 bits per channel).
 */
async function canvasColours() {
  await h.frames();
  const { data: d } = await pixels(page, await page.locator('#view3d').screenshot());
  let saturated = 0;
  const counts = new Map();
  for (let i = 0; i < d.length; i += 4) {
    const [r, gr, b] = [d[i], d[i + 1], d[i + 2]];
    if (Math.max(r, gr, b) - Math.min(r, gr, b) > 60) {
      saturated++;
      const k = `${r >> 3},${gr >> 3},${b >> 3}`;
      counts.set(k, (counts.get(k) ?? 0) + 1);
    }
  }
  let top = null;
  let best = 0;
  for (const [k, v] of counts) if (v > best) [top, best] = [k, v];
  return { share: saturated / (d.length / 4), top };
}

/**
 * The pixels of an 8-bit RGBA, non-interlaced PNG (as colormap.png is), read by the book
 * (PNG §9: zlib, then each row's filter undone): what the Rust decoder gives too.
 * @param {Buffer} png
 */
function pngPixels(png) {
  let at = 8;
  const idat = [];
  let width = 0;
  let height = 0;
  while (at < png.length) {
    const len = png.readUInt32BE(at);
    const type = png.toString('latin1', at + 4, at + 8);
    const body = png.subarray(at + 8, at + 8 + len);
    if (type === 'IHDR') {
      [width, height] = [body.readUInt32BE(0), body.readUInt32BE(4)];
      assert.deepEqual([...body.subarray(8, 13)], [8, 6, 0, 0, 0], '8-bit RGBA, not interlaced');
    } else if (type === 'IDAT') idat.push(body);
    at += 12 + len;
  }
  const raw = inflateSync(Buffer.concat(idat));
  const stride = width * 4;
  const out = new Uint8Array(stride * height);
  for (let y = 0; y < height; y++) {
    const filter = raw[y * (stride + 1)];
    for (let x = 0; x < stride; x++) {
      const v = raw[y * (stride + 1) + 1 + x];
      const a = x >= 4 ? out[y * stride + x - 4] : 0;
      const b = y > 0 ? out[(y - 1) * stride + x] : 0;
      const c = x >= 4 && y > 0 ? out[(y - 1) * stride + x - 4] : 0;
      const p = a + b - c;
      const [pa, pb, pc] = [Math.abs(p - a), Math.abs(p - b), Math.abs(p - c)];
      const paeth = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      const pred = [0, a, b, (a + b) >> 1, paeth][filter];
      out[y * stride + x] = (v + pred) & 255;
    }
  }
  return { width, height, rgba: out };
}

/** The 2D sheet's colour layer: whether there is one, and its image's size in bytes. */
const sheetColourLayer = () =>
  page.evaluate(() => {
    const g = document.querySelector('#sheet2d svg g#colour');
    const img = g?.querySelector('image');
    const href = img?.getAttribute('xlink:href') ?? img?.getAttributeNS('http://www.w3.org/1999/xlink', 'href') ?? '';
    return { layer: !!g, png: href.startsWith('data:image/png;base64,'), chars: href.length };
  });

test('a textured model dropped with its texture is coloured in 3D and on the sheet', { timeout: GEN_TIMEOUT * 2 }, async () => {
  const plain = await canvasColours();
  // The uncoloured sample: paper tints, but for the red and blue fold lines.
  assert.ok(plain.share < 0.05, `the uncoloured sample is near grey: ${JSON.stringify(plain)}`);
  const n = await h.cardsShown();
  await page.setInputFiles('#file-input', [MODEL, TEXTURE]);
  await h.waitForCard(n);
  assert.equal(await page.isVisible('#error'), false);
  const s = await h.stats();
  assert.equal(s.verdict, 'passed');
  assert.equal(s.colour, 'from the model');
  assert.equal(await page.isVisible('#warnings'), false, 'no warnings');
  const coloured = await canvasColours();
  assert.ok(coloured.share > plain.share + 0.05, `the 3D card shows the model's colours: ${JSON.stringify(coloured)} vs the sample's ${JSON.stringify(plain)}`);
  const layer = await sheetColourLayer();
  assert.ok(layer.layer && layer.png, `the 2D sheet has the colour layer: ${JSON.stringify(layer)}`);
  // The print download carries it; the cutter style does not.
  await page.selectOption('#svg-style', 'print');
  const print = await h.download(() => page.click('#download-svg'));
  assert.ok(print.text.includes('id="colour"') && print.text.includes('sodipodi:insensitive="true"'));
  assert.ok(print.text.length < 3 * 1024 * 1024, `an A4 print SVG under 3 MB: ${print.text.length} bytes`);
  await page.selectOption('#svg-style', 'cutter');
  const cutter = await h.download(() => page.click('#download-svg'));
  assert.ok(!cutter.text.includes('<image'));
  await page.selectOption('#svg-style', 'print');

  // The toggle: off gives the paper tints again, on brings the colours back.
  let k = await h.cardsShown();
  await page.locator('#model-colours').uncheck();
  await h.waitForCard(k);
  assert.equal((await h.stats()).colour, 'off');
  const off = await canvasColours();
  assert.ok(off.share < coloured.share / 3, `colour off: ${JSON.stringify(off)} vs ${JSON.stringify(coloured)}`);
  assert.equal((await sheetColourLayer()).layer, false);
  k = await h.cardsShown();
  await page.locator('#model-colours').check();
  await h.waitForCard(k);
  assert.ok((await canvasColours()).share > plain.share + 0.05);
  // The paper colour: the ground and backdrop take it.
  k = await h.cardsShown();
  await page.locator('#paper').fill('#ffd0d0');
  await page.locator('#paper').dispatchEvent('change');
  await h.waitForCard(k);
  assert.equal(await page.evaluate(() => document.getElementById('paper').value), '#ffd0d0');
});

test('the same model without its texture is made with a warning naming it', { timeout: GEN_TIMEOUT * 2 }, async () => {
  const n = await h.cardsShown();
  await page.setInputFiles('#file-input', [MODEL]);
  await h.waitForCard(n);
  assert.equal(await page.isVisible('#error'), false);
  assert.equal((await h.stats()).verdict, 'passed');
  assert.equal(await page.isVisible('#warnings'), true);
  const text = await page.textContent('#warnings');
  assert.match(text, /Textures\/colormap\.png/);
  assert.deepEqual(h.consoleErrors, []);
  assert.deepEqual(h.foreignRequests, []);
});

test('the browser decodes the texture to the pixels the PNG holds', async () => {
  const png = readFileSync(TEXTURE);
  const expected = pngPixels(png);
  const decoded = await page.evaluate(async (bytes) => {
    const { decodeImages } = await import('./web/images.js');
    const [d] = await decodeImages([{ index: 0, label: 'image 0', mime: 'image/png', width: 0, height: 0, bytes: new Uint8Array(bytes) }]);
    return 'rgba' in d ? { width: d.width, height: d.height, rgba: [...d.rgba] } : d;
  }, [...png]);
  assert.deepEqual([decoded.width, decoded.height], [expected.width, expected.height], JSON.stringify(decoded).slice(0, 200));
  let differ = 0;
  for (let i = 0; i < expected.rgba.length; i++) if (decoded.rgba[i] !== expected.rgba[i]) differ++;
  assert.equal(differ, 0, `${differ} of ${expected.rgba.length} bytes differ`);
});

test('a texture the browser cannot decode is a warning naming it; the card is made', { timeout: GEN_TIMEOUT * 2 }, async () => {
  const png = Buffer.from(readFileSync(TEXTURE));
  png.fill(0x5a, 41, png.length - 12); // the header kept, the image data broken
  const n = await h.cardsShown();
  await page.setInputFiles('#file-input', [
    { name: 'building-small-b.glb', mimeType: 'model/gltf-binary', buffer: readFileSync(MODEL) },
    { name: 'colormap.png', mimeType: 'image/png', buffer: png },
  ]);
  await h.waitForCard(n);
  assert.equal(await page.isVisible('#error'), false);
  assert.equal((await h.stats()).verdict, 'passed');
  const text = await page.textContent('#warnings');
  assert.match(text, /image 0 \('colormap'\) was not used: its PNG data is broken \(the browser could not decode it/);
  assert.deepEqual(h.foreignRequests, []);
});
