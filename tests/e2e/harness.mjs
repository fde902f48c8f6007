// Shared by craft.test.mjs and gallery.mjs: the page's server, headless Chromium (Debian's
// /usr/bin/chromium through playwright-core) and small helpers. Not a test file itself.

import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { inflateRawSync } from 'node:zlib';
import { chromium } from 'playwright-core';
import { startServer } from '../../web/serve.mjs';

export const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
export const MODELS = resolve(ROOT, 'tests/models');
export const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';
export const GEN_TIMEOUT = 90_000;

/**
 * Starts the server and a browser. Collects console errors and requests outside the page's
 * origin. `viewport` sets the window size, `mobile` makes it a phone's (isMobile, hasTouch,
 * device scale 3); `root` and `blocked` go to the server (default: this repository).
 */
export async function launch({ viewport = { width: 1360, height: 860 }, mobile = false, root = ROOT, blocked } = {}) {
  for (const f of ['web/pkg/popup.js', 'web/pkg/popup_bg.wasm', 'web/pkg-webgpu/popup_webgpu_bg.wasm', 'web/pkg-webgl/popup_webgl_bg.wasm']) {
    if (!existsSync(join(ROOT, f))) {
      throw new Error(`${f} is missing: build the page first with scripts/build-web.sh (scripts/test.sh does)`);
    }
  }
  if (!existsSync(MODELS)) throw new Error(`${MODELS} is missing: the test models live in tests/models of this repository`);
  if (!existsSync(CHROMIUM)) throw new Error(`${CHROMIUM} is missing: run scripts/setup.sh (it installs Debian's chromium)`);

  const server = await startServer({ root, port: 0, ...(blocked ? { blocked } : {}) });
  const origin = new URL(server.url).origin;
  const userDataDir = mkdtempSync(join(tmpdir(), 'popup-e2e-'));
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: CHROMIUM,
    headless: true,
    args: [
      '--no-sandbox',
      '--disable-background-networking',
      '--disable-component-update',
      '--disable-sync',
      '--no-first-run',
      '--enable-unsafe-webgpu',
      '--enable-unsafe-swiftshader',
      '--use-angle=swiftshader',
      '--enable-features=Vulkan',
      '--use-vulkan=swiftshader',
    ],
    viewport,
    ...(mobile ? { isMobile: true, hasTouch: true, deviceScaleFactor: 3 } : {}),
    acceptDownloads: true,
  });
  const consoleErrors = [];
  const foreignRequests = [];
  context.on('request', (r) => {
    const u = new URL(r.url());
    if (u.protocol === 'data:' || (u.protocol === 'blob:' && r.url().startsWith(`blob:${origin}/`))) return;
    if (u.origin !== origin) foreignRequests.push(r.url());
  });
  const page = context.pages()[0] ?? (await context.newPage());
  const onConsole = (where) => (msg) => {
    if (msg.type() === 'error') consoleErrors.push(`${where}: ${msg.text()}`);
    if (process.env.E2E_VERBOSE) console.log(`[${where} ${msg.type()}] ${msg.text()}`);
  };
  page.on('console', onConsole('page'));
  page.on('pageerror', (err) => consoleErrors.push(`page error: ${err.stack ?? err.message}`));
  page.on('worker', (w) => w.on?.('console', onConsole('worker')));
  page.on('requestfailed', (r) => consoleErrors.push(`request failed: ${r.url()} ${r.failure()?.errorText}`));

  const h = {
    url: server.url,
    page,
    context,
    consoleErrors,
    foreignRequests,
    async close() {
      await context.close();
      await server.close();
      rmSync(userDataDir, { recursive: true, force: true });
    },
    /** How many cards the page has shown. */
    cardsShown: () => page.evaluate(() => Number(document.body.dataset.cards ?? 0)),
    /**
     * Waits for a card after the `after`-th, for the progress bar to go and for the placement
     * search that follows a newly opened model (and the card of the best placement, if it is
     * applied): the page is then settled.
     */
    async waitForCard(after) {
      await page.waitForFunction((n) => Number(document.body.dataset.cards ?? 0) > n, after, { timeout: GEN_TIMEOUT });
      await h.idle();
    },
    /** Waits until no run and no placement search is in progress. */
    idle: () =>
      page.waitForFunction(() => document.getElementById('busy').hidden && document.body.dataset.placement !== 'searching', null, { timeout: GEN_TIMEOUT }),
    /** Waits for a card and for the progress bar to go, not for a placement search. */
    async waitForCardOnly(after) {
      await page.waitForFunction((n) => Number(document.body.dataset.cards ?? 0) > n, after, { timeout: GEN_TIMEOUT });
      await page.waitForFunction(() => document.getElementById('busy').hidden, null, { timeout: GEN_TIMEOUT });
    },
    /** The stats panel as {patches, folds, …} (text). */
    stats: () =>
      page.evaluate(() => {
        const out = {};
        for (const dd of document.querySelectorAll('#stats dd')) out[dd.id.replace('stat-', '')] = dd.textContent.trim();
        return out;
      }),
    /** Clicks and returns the download it starts: {name, text, path}. */
    async download(click) {
      const [dl] = await Promise.all([page.waitForEvent('download', { timeout: 20_000 }), click()]);
      const path = await dl.path();
      return { name: dl.suggestedFilename(), text: readFileSync(path, 'utf8'), path };
    },
    /** Two animation frames, so that a render request has reached the screen. */
    frames: () => page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)))),
  };
  return h;
}

/**
 * Gives the 3D view and the 2D sheet a fixed size, `w` pixels wide (for pictures; CSSOM, which
 * the page's content security policy allows), and hides the backend badge.
 */
export async function sizeViews(page, w) {
  await page.evaluate((w) => {
    const views = document.querySelector('.views');
    views.style.gridTemplateColumns = `${w}px ${w + 20}px`;
    const wrap = document.getElementById('view3d-wrap');
    Object.assign(wrap.style, { flex: 'none', width: `${w}px`, height: `${Math.round(w * 0.75)}px` });
    document.getElementById('backend').style.visibility = 'hidden';
    const sheet = document.getElementById('sheet2d');
    Object.assign(sheet.style, { flex: 'none', width: `${w + 20}px`, height: `${Math.round((w * 297) / 210) + 20}px` });
  }, w);
}

/**
 * The gallery scripts' pictures: the 3D view (its default view when `reset`) and the 2D
 * layout of the card shown, as DIR/NAME-3d.png and DIR/NAME-layout.png.
 */
export async function shootViews(h, dir, name, { reset = true } = {}) {
  if (reset) await h.page.click('#reset-view');
  // The renderer follows a new size or view; let it draw twice.
  await h.frames();
  await h.page.evaluate(() => new Promise((r) => setTimeout(r, 100)));
  await h.frames();
  await h.page.locator('#view3d').screenshot({ path: join(dir, `${name}-3d.png`) });
  await h.page.locator('#sheet2d svg.sheet-svg').screenshot({ path: join(dir, `${name}-layout.png`) });
}

/** The root of an SVG document, parsed in the page. */
export function svgRoot(page, text) {
  return page.evaluate((t) => {
    const doc = new DOMParser().parseFromString(t, 'image/svg+xml');
    const root = doc.documentElement;
    return {
      error: doc.getElementsByTagName('parsererror')[0]?.textContent ?? null,
      root: root.localName,
      width: root.getAttribute('width'),
      height: root.getAttribute('height'),
      viewBox: root.getAttribute('viewBox'),
      cuts: doc.getElementById('cut')?.children.length ?? 0,
    };
  }, text);
}

/**
 * The pixels of a PNG (a screenshot), decoded by the browser in `page` and handed back:
 * `{ width, height, data }` with `data` RGBA bytes, row by row.
 * @param {import('playwright-core').Page} page @param {Buffer} png
 */
export async function pixels(page, png) {
  const { width, height, b64 } = await page.evaluate(async (b64) => {
    const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    const bmp = await createImageBitmap(new Blob([bytes], { type: 'image/png' }));
    const c = new OffscreenCanvas(bmp.width, bmp.height);
    const g = c.getContext('2d');
    g.drawImage(bmp, 0, 0);
    const d = g.getImageData(0, 0, bmp.width, bmp.height).data;
    let s = '';
    for (let i = 0; i < d.length; i += 0x8000) s += String.fromCharCode(...d.subarray(i, i + 0x8000));
    return { width: bmp.width, height: bmp.height, b64: btoa(s) };
  }, png.toString('base64'));
  return { width, height, data: new Uint8Array(Buffer.from(b64, 'base64')) };
}

/**
 * What a picture from `pixels` shows beside its background: the background is its most common
 * colour (5 bits per channel); a pixel is foreground when its channels differ from it by more
 * than 40 in all. Returns that share of the pixels, and the number of colours seen.
 * @param {{ data: Uint8Array }} pix
 */
export function foreground({ data: d }) {
  const counts = new Map();
  for (let i = 0; i < d.length; i += 4) {
    const k = ((d[i] >> 3) << 10) | ((d[i + 1] >> 3) << 5) | (d[i + 2] >> 3);
    counts.set(k, (counts.get(k) ?? 0) + 1);
  }
  let bg = 0;
  let best = -1;
  for (const [k, v] of counts) if (v > best) [bg, best] = [k, v];
  const [r, g, b] = [((bg >> 10) & 31) << 3, ((bg >> 5) & 31) << 3, (bg & 31) << 3];
  let fg = 0;
  for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - r) + Math.abs(d[i + 1] - g) + Math.abs(d[i + 2] - b) > 40) fg++;
  return { share: fg / (d.length / 4), colours: counts.size };
}

/**
 * The files of a zip archive (stored or deflated entries), read from its central directory:
 * [{name, data}] in the archive's order.
 * @param {Buffer} zip
 */
export function readZip(zip) {
  let end = zip.length - 22;
  while (end >= 0 && zip.readUInt32LE(end) !== 0x06054b50) end--;
  if (end < 0) throw new Error('not a zip: no end of central directory');
  const count = zip.readUInt16LE(end + 10);
  let at = zip.readUInt32LE(end + 16);
  const files = [];
  for (let k = 0; k < count; k++) {
    if (zip.readUInt32LE(at) !== 0x02014b50) throw new Error(`zip entry ${k}: no central header`);
    const method = zip.readUInt16LE(at + 10);
    const [packed, size] = [zip.readUInt32LE(at + 20), zip.readUInt32LE(at + 24)];
    const [nameLen, extraLen, commentLen] = [zip.readUInt16LE(at + 28), zip.readUInt16LE(at + 30), zip.readUInt16LE(at + 32)];
    const local = zip.readUInt32LE(at + 42);
    const name = zip.toString('utf8', at + 46, at + 46 + nameLen);
    const start = local + 30 + zip.readUInt16LE(local + 26) + zip.readUInt16LE(local + 28);
    const raw = zip.subarray(start, start + packed);
    const data = method === 0 ? raw : inflateRawSync(raw);
    if (data.length !== size) throw new Error(`zip entry ${name}: ${data.length} bytes, ${size} declared`);
    files.push({ name, data });
    at += 46 + nameLen + extraLen + commentLen;
  }
  return files;
}
