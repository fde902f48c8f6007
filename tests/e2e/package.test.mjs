// The npm package and <popup-card>, as a site would use them: `npm pack` of the built web/
// (scripts/test.sh builds it first), installed offline from the tarball into an empty project,
// the example shop page (examples/shop) copied next to it and served with node_modules, then
// loaded in headless Chromium, on a desktop window and on a phone; and the same example served
// from this repository (examples/shop/shop.js loads the element from ../../web/ there).
//
//   cd tests && node --test e2e/package.test.mjs

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { copyFileSync, cpSync, mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { launch, readZip, ROOT, MODELS, GEN_TIMEOUT } from './harness.mjs';

const MODEL = 'building-small-b.glb';
let tmp;
let site;
let packed;

before(() => {
  tmp = mkdtempSync(join(tmpdir(), 'popup-pkg-'));
  const packDir = join(tmp, 'pack');
  mkdirSync(packDir);
  const npm = (args, cwd) => execFileSync('npm', [...args, '--cache', join(tmp, 'npm-cache'), '--no-audit', '--no-fund', '--loglevel=error'], { cwd, encoding: 'utf8' });
  [packed] = JSON.parse(npm(['pack', join(ROOT, 'web'), '--pack-destination', packDir, '--json'], tmp));
  site = join(tmp, 'site');
  mkdirSync(join(site, 'models'), { recursive: true });
  writeFileSync(join(site, 'package.json'), JSON.stringify({ name: 'shop', private: true }));
  npm(['install', join(packDir, packed.filename), '--offline'], site);
  cpSync(join(ROOT, 'examples/shop'), site, { recursive: true });
  copyFileSync(join(MODELS, MODEL), join(site, 'models', MODEL));
});

after(() => {
  if (tmp) rmSync(tmp, { recursive: true, force: true });
});

test('the tarball holds the element, the worker and both wasm modules, and a package.json with exports, types and files', () => {
  const files = packed.files.map((f) => f.path);
  for (const f of ['package.json', 'popup-card.js', 'popup-card.d.ts', 'generator.js', 'pool.js', 'worker.js', 'images.js', 'images.d.ts', 'wasm.js', 'orbit.js', 'save.js',
    'pkg/popup.js', 'pkg/popup.d.ts', 'pkg/popup_bg.wasm', 'pkg-webgpu/popup_webgpu.js', 'pkg-webgpu/popup_webgpu_bg.wasm',
    'pkg-webgl/popup_webgl.js', 'pkg-webgl/popup_webgl_bg.wasm']) {
    assert.ok(files.includes(f), `${f} is in the tarball (${files.join(', ')})`);
  }
  for (const f of ['app.js', 'serve.mjs', 'style.css', 'bench.html']) assert.ok(!files.includes(f), `the page's ${f} is not in the tarball`);
  const pkg = JSON.parse(readFileSync(join(site, 'node_modules/popup-card/package.json'), 'utf8'));
  assert.equal(pkg.name, 'popup-card');
  assert.match(pkg.version, /^\d+\.\d+\.\d+/);
  assert.equal(pkg.exports['.'].default, './pkg/popup.js');
  assert.equal(pkg.exports['./element'].default, './popup-card.js');
  assert.equal(pkg.exports['./images'].default, './images.js');
  assert.equal(pkg.types, './pkg/popup.d.ts');
  assert.ok(Array.isArray(pkg.files) && pkg.files.includes('popup-card.js'));
  // What the tarball names exists in it.
  for (const t of [pkg.types, pkg.exports['./element'].types, pkg.exports['.'].default, pkg.exports['./element'].default, pkg.exports['./images'].types, pkg.exports['./images'].default]) {
    assert.ok(files.includes(t.replace(/^\.\//, '')), `${t} is in the tarball`);
  }
});

test('the example shop page shows two working cards, loading each wasm module once, under its CSP', async () => {
  const h = await launch({ root: site, blocked: [] });
  try {
    const { page } = h;
    const wasmRequests = [];
    page.on('request', (r) => {
      if (r.url().endsWith('.wasm')) wasmRequests.push(new URL(r.url()).pathname);
    });
    await page.goto(h.url);
    await page.waitForFunction(() => [...document.querySelectorAll('popup-card')].every((e) => Number(e.dataset.shown ?? 0) >= 1), null, { timeout: GEN_TIMEOUT });
    const cards = await page.evaluate(() => [...document.querySelectorAll('popup-card')].map((e) => ({
      id: e.id,
      title: e.card.title,
      ok: e.card.report.ok,
      problems: e.card.report.problems,
      patches: e.card.stats.patches,
      resolution: e.card.stats.resolution,
      svg: e.card.svg.print.slice(0, 200),
      fold: JSON.parse(e.card.fold).file_spec,
      pdf: e.card.pdf.byteLength,
      backend: e.dataset.backend,
      width: e.getBoundingClientRect().width,
    })));
    assert.equal(cards.length, 2);
    for (const c of cards) {
      assert.ok(c.ok, `${c.id}: the verifier passes: ${c.problems.join('; ')}`);
      assert.ok(c.patches > 5, `${c.id}: a real card (${c.patches} patches)`);
      assert.equal(c.resolution, 96, `${c.id}: resolution="96" is used`);
      assert.match(c.svg, /<svg[^>]*width="[\d.]+mm"/);
      assert.equal(c.fold, 1.2);
      assert.ok(c.pdf > 1000);
      assert.ok(['WebGPU', 'WebGL2'].includes(c.backend), `${c.id}: a 3D view (${c.backend})`);
    }
    assert.equal(cards[0].title, 'building-small-b');
    assert.equal(cards[1].title, 'temple');
    // The generator once, and the renderer of the backend in use once (WebGL2's also if WebGPU's failed).
    const renderWasm = cards[0].backend === 'WebGPU' ? ['/node_modules/popup-card/pkg-webgpu/popup_webgpu_bg.wasm'] : ['/node_modules/popup-card/pkg-webgl/popup_webgl_bg.wasm'];
    const expected = ['/node_modules/popup-card/pkg/popup_bg.wasm', ...renderWasm];
    assert.deepEqual(wasmRequests.filter((u) => expected.includes(u)).sort(), expected.sort(), `each module fetched once for two cards: ${wasmRequests.join(', ')}`);
    assert.equal(new Set(wasmRequests).size, wasmRequests.length, 'no module fetched twice');

    // The 3D view draws the card, and the opening slider moves it.
    const view = page.locator('#townhouse');
    const before = await view.screenshot();
    await page.evaluate(() => {
      const s = document.querySelector('#townhouse').shadowRoot.querySelector('input[type=range]');
      s.value = '20';
      s.dispatchEvent(new Event('input'));
    });
    await h.frames();
    const afterShot = await view.screenshot();
    assert.notDeepEqual(before, afterShot, 'closing the card changes the view');

    // Attributes regenerate, with progress and card events; a File from script works too;
    // a bad one gives an error event and keeps the card.
    const events = await page.evaluate(async () => {
      const el = document.querySelector('#temple');
      const seen = [];
      const next = (type) => new Promise((r) => el.addEventListener(type, (e) => r(e.detail), { once: true }));
      el.addEventListener('progress', (e) => seen.push(e.detail.stage));
      let done = next('card');
      el.setAttribute('resolution', '64');
      const a = await done;
      // The preset (hand) straightens the cut lines; the attribute smooths them again (no card
      // to wait for when the element does not read it).
      done = next('card');
      el.setAttribute('straight-cuts', 'false');
      const read = el.options.straightCuts;
      const smooth = { options: read, svg: read === false && (await done).card.svg.cutter !== a.card.svg.cutter };
      const bytes = new Uint8Array(await (await fetch('models/building-small-b.glb')).arrayBuffer());
      done = next('card');
      el.src = new File([bytes], 'house.glb');
      const b = await done;
      const failed = next('error');
      el.src = new Uint8Array([1, 2, 3, 4]);
      const err = await failed;
      return {
        stages: seen.length,
        a: { resolution: a.card.stats.resolution, ok: a.card.report.ok },
        smooth,
        b: { title: b.card.title, ok: b.card.report.ok },
        err,
        kept: el.card.title,
        attribute: el.getAttribute('src'),
      };
    });
    assert.ok(events.stages > 0, 'progress events');
    assert.deepEqual(events.a, { resolution: 64, ok: true });
    assert.deepEqual(events.smooth, { options: false, svg: true }, 'straight-cuts="false" reaches the options and changes the cut lines');
    assert.deepEqual(events.b, { title: 'house', ok: true });
    assert.equal(events.err.kind, 'input', `a corrupt model is an input error: ${events.err.message}`);
    assert.equal(events.kept, 'house', 'the failed card keeps the previous one');
    assert.equal(events.attribute, null);

    // download(kind) saves the FOLD file.
    const dl = await h.download(() => page.evaluate(() => document.querySelector('#townhouse').download('fold')));
    assert.equal(dl.name, 'building-small-b.fold');
    assert.equal(JSON.parse(dl.text).file_spec, 1.2);

    // The zips are built when asked for, in the element's worker: the card carries none.
    const el = await page.evaluate(() => {
      const card = /** @type {any} */ (document.querySelector('#townhouse')).card;
      return { separate: 'separate' in card, zip: 'zip' in card.printCut.silhouette, key: Number.isInteger(card.cardKey) };
    });
    assert.deepEqual(el, { separate: false, zip: false, key: true }, 'no zip on the card until asked for');
    const sep = await h.download(() => page.evaluate(() => document.querySelector('#townhouse').download('separate')));
    assert.equal(sep.name, 'building-small-b-separate.zip');
    const names = readZip(readFileSync(sep.path)).map((f) => f.name);
    assert.ok(names.includes('building-small-b-cut.svg') && names.includes('building-small-b-score.dxf'), `the separate zip: ${names}`);
    // The FOLD file for Origami Simulator, built the same way: every face a triangle.
    const sim = await h.download(() => page.evaluate(() => document.querySelector('#townhouse').download('fold-simulator')));
    assert.equal(sim.name, 'building-small-b-simulator.fold');
    const simFaces = JSON.parse(readFileSync(sim.path, 'utf8')).faces_vertices;
    assert.ok(simFaces.length > 100 && simFaces.every((f) => f.length === 3), `${simFaces.length} faces, all triangles`);
    // An unknown zip fails in the worker: the error event and the status say so, the card stays.
    const failed = await page.evaluate(async () => {
      const el = /** @type {any} */ (document.querySelector('#townhouse'));
      const title = el.card.title;
      const seen = new Promise((r) => el.addEventListener('error', (e) => r(e.detail), { once: true }));
      const ok = await el._downloadFile(el.card, 'print-cut-brother');
      return { ok, detail: await seen, kept: el.card?.title === title };
    });
    assert.equal(failed.ok, false);
    assert.equal(failed.kept, true);
    assert.match(failed.detail.message, /file could not be made.*print-cut-brother/);

    assert.deepEqual(h.consoleErrors, [], 'no console errors (a CSP violation would be one)');
    assert.deepEqual(h.foreignRequests, []);
  } finally {
    await h.close();
  }
});

test('on a phone the example page stacks the cards, each fits the screen and the first is in the first screen', async () => {
  const h = await launch({ root: site, blocked: [], viewport: { width: 390, height: 844 }, mobile: true });
  try {
    const { page } = h;
    await page.goto(h.url);
    await page.waitForFunction(() => Number(document.querySelector('#townhouse').dataset.shown ?? 0) >= 1, null, { timeout: GEN_TIMEOUT });
    const box = await page.evaluate(() => ({
      scroll: document.documentElement.scrollWidth,
      cards: [...document.querySelectorAll('popup-card')].map((e) => {
        const r = e.getBoundingClientRect();
        const s = e.shadowRoot.querySelector('input[type=range]').getBoundingClientRect();
        return { left: r.left, right: r.right, top: r.top, bottom: r.bottom, slider: s.bottom };
      }),
    }));
    assert.ok(box.scroll <= 390, `no sideways scrolling (${box.scroll} px wide)`);
    const [a, b] = box.cards;
    for (const c of box.cards) assert.ok(c.left >= 0 && c.right <= 390 && c.right - c.left > 300, `a card fits the width: ${JSON.stringify(c)}`);
    assert.ok(b.top >= a.bottom, 'stacked');
    assert.ok(a.bottom <= 844 && a.slider <= 844, `the first card and its slider are in the first screen: ${JSON.stringify(a)}`);
    assert.deepEqual(h.consoleErrors, []);
  } finally {
    await h.close();
  }
});

test('served from the repository, the example shop page finds the element in web/ and the model in tests/models', async () => {
  const h = await launch();
  try {
    const { page } = h;
    const missing = [];
    page.on('response', (r) => {
      if (r.status() === 404) missing.push(new URL(r.url()).pathname);
    });
    await page.goto(new URL('examples/shop/', h.url).href);
    await page.waitForFunction(() => [...document.querySelectorAll('popup-card')].every((e) => Number(e.dataset.shown ?? 0) >= 1) || document.querySelector('.missing'), null, { timeout: GEN_TIMEOUT });
    assert.equal(await page.$('.missing'), null, 'no "could not be loaded" message');
    const cards = await page.evaluate(() => [...document.querySelectorAll('popup-card')].map((e) => ({
      title: e.card.title, ok: e.card.report.ok, patches: e.card.stats.patches, src: e.getAttribute('src'),
    })));
    assert.deepEqual(cards.map((c) => [c.title, c.ok]), [['building-small-b', true], ['temple', true]]);
    for (const c of cards) assert.ok(c.patches > 5, `a real card: ${JSON.stringify(c)}`);
    assert.equal(cards[0].src, '../../tests/models/building-small-b.glb');
    // The one expected miss: the installed package it looks for first (a 404, nothing else).
    assert.deepEqual(missing, ['/examples/shop/node_modules/popup-card/popup-card.js']);
    // The browser reports that miss as a failed request and as a console error: nothing else.
    const other = h.consoleErrors.filter((e) => !e.includes('/examples/shop/node_modules/popup-card/popup-card.js') && !/Failed to load resource: .*404/.test(e));
    assert.deepEqual(other, [], 'no console error but that miss');
    assert.deepEqual(h.foreignRequests, []);
  } finally {
    await h.close();
  }
});
