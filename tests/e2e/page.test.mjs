// End-to-end tests of the Popup page in headless Chromium (Playwright, Debian's /usr/bin/chromium).
//
//   cd tests && npm test          (scripts/test.sh builds web/pkg first)
//
// One browser and one page for the whole file; the tests run in order and build on each other:
// the sample on load, the 3D view, opening a real model, downloads, a corrupt file, cancelling.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { launch, readZip, ROOT, MODELS, GEN_TIMEOUT, foreground, pixels } from './harness.mjs';

const BUILDING = join(MODELS, 'building-small-b.glb');
const CORRUPT = join(ROOT, 'tests/fixtures/corrupt.glb');

let h;
let server;
let context;
let page;
let consoleErrors;
let foreignRequests;

before(async () => {
  if (!existsSync(BUILDING)) throw new Error(`${BUILDING} is missing: the test models live in tests/models of this repository`);
  h = await launch();
  ({ page, context, consoleErrors, foreignRequests } = h);
  server = { url: h.url };
});

after(async () => {
  await h?.close();
});

// -------------------------------------------------------------------------------------------
// Helpers

const cardsShown = () => h.cardsShown();
const waitForCard = (after) => h.waitForCard(after);
const stats = () => h.stats();
const frames = () => h.frames();

async function canvasShot() {
  await frames();
  return pixels(page, await page.locator('#view3d').screenshot());
}

/** Pictures from `canvasShot` compared: a's non-background share, and the share changed a→b. */
function analyse(A, B = null) {
  const n = A.width * A.height;
  const { share, colours } = foreground(A);
  let changed = null;
  if (B) {
    if (B.width !== A.width || B.height !== A.height) changed = 1;
    else {
      let c = 0;
      for (let i = 0; i < 4 * n; i += 4) {
        const d = Math.abs(A.data[i] - B.data[i]) + Math.abs(A.data[i + 1] - B.data[i + 1]) + Math.abs(A.data[i + 2] - B.data[i + 2]);
        if (d > 30) c++;
      }
      changed = c / n;
    }
  }
  return { width: A.width, height: A.height, colours, foreground: share, changed };
}

/** Parses an SVG in the page with DOMParser; returns what the checks need. */
function inspectSvg(text) {
  return page.evaluate((t) => {
    const doc = new DOMParser().parseFromString(t, 'image/svg+xml');
    const err = doc.getElementsByTagName('parsererror')[0];
    const root = doc.documentElement;
    const layer = (id) => {
      const g = doc.getElementById(id);
      return g ? { tag: g.localName, children: g.children.length } : null;
    };
    return {
      error: err ? err.textContent : null,
      root: root.localName,
      ns: root.namespaceURI,
      width: root.getAttribute('width'),
      height: root.getAttribute('height'),
      viewBox: root.getAttribute('viewBox'),
      cut: layer('cut'),
      mountain: layer('mountain'),
      valley: layer('valley'),
      lines: root.querySelectorAll('line').length,
      strokes: [...new Set([...root.querySelectorAll('line')].map((l) => l.getAttribute('stroke')))],
    };
  }, text);
}

async function downloadText(click) {
  const [dl] = await Promise.all([page.waitForEvent('download', { timeout: 20_000 }), click()]);
  const path = await dl.path();
  return { name: dl.suggestedFilename(), text: readFileSync(path, 'utf8'), path };
}

// -------------------------------------------------------------------------------------------
// The tests

test('the sample temple is generated and shown on load', { timeout: GEN_TIMEOUT + 30_000 }, async () => {
  await page.goto(server.url);
  await waitForCard(0);
  assert.match(await page.textContent('#model-name'), /temple/i);
  const s = await stats();
  assert.match(s.patches, /^\d+$/);
  assert.ok(Number(s.patches) >= 3, `patches: ${s.patches}`);
  assert.equal(s.verdict, 'passed');
  assert.match(s.deviation, /cells/);
  assert.equal(await page.isVisible('#error'), false, 'no error on load');

  // The 2D view holds the parsed print SVG with its layers and the patch overlay.
  const inline = await page.evaluate(() => {
    const svg = document.querySelector('#sheet2d svg');
    return svg && {
      layers: ['cut', 'mountain', 'valley'].filter((id) => svg.querySelector(`g#${id}`)),
      patches: svg.querySelectorAll('.patch-overlay path').length,
    };
  });
  assert.ok(inline, 'the 2D view shows the sheet');
  assert.deepEqual(inline.layers, ['cut', 'mountain', 'valley']);
  assert.equal(inline.patches, Number(s.patches));

  // The 3D view: a backend is named and the canvas is not blank.
  await page.waitForFunction(() => /WebGPU|WebGL2/.test(document.getElementById('backend').textContent), null, { timeout: 30_000 });
  const backend = (await page.textContent('#backend')).trim();
  const shot = await canvasShot();
  const a = await analyse(shot);
  assert.ok(a.width > 100 && a.height > 100, `canvas size ${a.width}×${a.height}`);
  assert.ok(a.foreground > 0.02 && a.colours > 8, `the 3D view (${backend}) is blank: ${JSON.stringify(a)}`);

  // docs/screenshot.png is rewritten only on request (UPDATE_DOCS=1), so that a test run
  // leaves the tree clean; otherwise the picture goes to tests/artifacts/ (ignored by git).
  const shotDir = process.env.UPDATE_DOCS === '1' ? join(ROOT, 'docs') : join(ROOT, 'tests/artifacts');
  mkdirSync(shotDir, { recursive: true });
  await page.screenshot({ path: join(shotDir, 'screenshot.png') });
});

test('the opening-angle slider changes the 3D picture', { timeout: 60_000 }, async () => {
  const at90 = await canvasShot();
  await page.locator('#angle').fill('35');
  assert.equal(await page.inputValue('#angle'), '35');
  const at35 = await canvasShot();
  const cmp = await analyse(at90, at35);
  assert.ok(cmp.changed > 0.005, `the picture did not change: ${JSON.stringify(cmp)}`);
  // Orbiting with the mouse moves the view too.
  const box = await page.locator('#view3d-wrap').boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 + 80, box.y + box.height / 2 + 20, { steps: 5 });
  await page.mouse.up();
  const orbited = await canvasShot();
  assert.ok((await analyse(at35, orbited)).changed > 0.005, 'orbit changed the picture');
  await page.click('#reset-view');
  await page.locator('#angle').fill('90');
});

test('opening building-small-b.glb makes a new card', { timeout: GEN_TIMEOUT + 30_000 }, async () => {
  const before = await stats();
  const n = await cardsShown();
  await page.setInputFiles('#file-input', BUILDING);
  await waitForCard(n);
  assert.equal((await page.textContent('#model-name')).trim(), 'building-small-b.glb');
  const s = await stats();
  assert.notDeepEqual(s, before, 'the stats changed');
  assert.ok(Number(s.triangles) > 0 && s.triangles !== before.triangles, `triangles: ${s.triangles}`);
  assert.equal(s.verdict, 'passed');
  assert.equal(await page.isVisible('#error'), false);
});

test('SVG and FOLD downloads are well-formed and named after the model', { timeout: 60_000 }, async () => {
  await page.selectOption('#svg-style', 'print');
  const print = await downloadText(() => page.click('#download-svg'));
  assert.equal(print.name, 'building-small-b-print.svg');
  const p = await inspectSvg(print.text);
  assert.equal(p.error, null, `print SVG parses: ${p.error}`);
  assert.equal(p.root, 'svg');
  assert.equal(p.ns, 'http://www.w3.org/2000/svg');
  assert.match(p.width, /mm$/);
  assert.match(p.height, /mm$/);
  assert.ok(p.viewBox);
  for (const k of ['cut', 'mountain', 'valley']) {
    assert.ok(p[k], `print SVG has a ${k} layer`);
    assert.equal(p[k].tag, 'g');
  }
  assert.ok(p.cut.children > 0 && p.valley.children > 0, 'cuts and valleys drawn');

  await page.selectOption('#svg-style', 'cutter');
  const cutter = await downloadText(() => page.click('#download-svg'));
  assert.equal(cutter.name, 'building-small-b-cutter.svg');
  const c = await inspectSvg(cutter.text);
  assert.equal(c.error, null);
  assert.ok(c.cut && c.mountain && c.valley);

  await page.selectOption('#svg-style', 'simulator');
  const sim = await downloadText(() => page.click('#download-svg'));
  assert.equal(sim.name, 'building-small-b-simulator.svg');
  const m = await inspectSvg(sim.text);
  assert.equal(m.error, null);
  assert.ok(m.lines > 0);
  await page.selectOption('#svg-style', 'print');

  const pdf = await downloadText(() => page.click('#download-pdf'));
  assert.equal(pdf.name, 'building-small-b.pdf');
  assert.ok(pdf.text.startsWith('%PDF-'), 'a PDF');
  // A4 in points (1/72 inch): the page prints at the sheet's size.
  const box = /\/MediaBox \[([^\]]+)\]/.exec(pdf.text)[1].trim().split(/\s+/).map(Number);
  assert.ok(Math.abs(box[2] - 595.276) < 0.01 && Math.abs(box[3] - 841.89) < 0.01, String(box));
  assert.ok(pdf.text.includes('print at 100 %'));

  const fold = await downloadText(() => page.click('#download-fold'));
  assert.equal(fold.name, 'building-small-b.fold');
  const f = JSON.parse(fold.text);
  assert.ok(Array.isArray(f.vertices_coords) && f.vertices_coords.length > 0, 'FOLD vertices');
  assert.ok(Array.isArray(f.edges_assignment) && f.edges_assignment.includes('M') && f.edges_assignment.includes('V'));

  // DXF: R12 in mm, its four layers, the card's cuts and folds on them.
  const dxf = await downloadText(() => page.click('#download-dxf'));
  assert.equal(dxf.name, 'building-small-b.dxf');
  const lines = dxf.text.split('\n');
  const pairs = [];
  for (let k = 0; k + 1 < lines.length; k += 2) pairs.push([Number(lines[k].trim()), lines[k + 1]]);
  const after = (name) => pairs[pairs.findIndex(([c, v]) => c === 9 && v === name) + 1];
  assert.deepEqual(after('$ACADVER'), [1, 'AC1009']);
  assert.deepEqual(after('$INSUNITS'), [70, '4']);
  assert.deepEqual(pairs[pairs.length - 1], [0, 'EOF']);
  const layerOf = (type) => pairs.flatMap(([c, v], k) => (c === 0 && v === type ? [pairs[k + 1][1]] : []));
  for (const [name, colour] of [['OUTLINE', '1'], ['CUT', '1'], ['MOUNTAIN', '5'], ['VALLEY', '3']]) {
    const k = pairs.findIndex(([c, v], j) => j > 0 && c === 2 && v === name && pairs[j - 1][1] === 'LAYER');
    assert.ok(k > 0, `layer ${name}`);
    assert.deepEqual(pairs[k + 2], [62, colour], `layer ${name} colour`);
  }
  const polylines = layerOf('POLYLINE');
  assert.equal(polylines.filter((l) => l === 'OUTLINE').length, 1);
  assert.equal(polylines.filter((l) => l === 'CUT').length, p.cut.children, 'one polyline per cut');
  const segs = layerOf('LINE');
  assert.equal(segs.filter((l) => l === 'VALLEY').length, p.valley.children, 'the valleys');
  assert.equal(segs.filter((l) => l === 'MOUNTAIN').length, p.mountain.children, 'the mountains');

  // The zips are built on download (issue 25): the card carries none of their bytes.
  const carried = await page.evaluate(() => {
    const card = /** @type {any} */ (window).__popup.card;
    return {
      separate: 'separate' in card,
      zips: Object.values(card.printCut).filter((pc) => 'zip' in pc).length,
      key: Number.isInteger(card.cardKey),
      bytes: Object.entries(card).filter(([, v]) => v instanceof Uint8Array).map(([k]) => k),
      colour: card.colour !== null,
    };
  });
  const { colour, ...zipless } = carried;
  assert.deepEqual(zipless, { separate: false, zips: 0, key: true, bytes: ['pdf'] }, 'no zip on the card until asked for');

  // The separate cut, score and (with colours) print files: built on click, read back.
  const separate = await downloadText(() => page.click('#download-separate'));
  assert.equal(separate.name, 'building-small-b-separate.zip');
  const files = readZip(readFileSync(separate.path));
  const parts = ['cut.dxf', 'cut.svg', ...(colour ? ['print.svg'] : []), 'score.dxf', 'score.svg'];
  assert.deepEqual(files.map((f) => f.name).sort(), parts.map((f) => `building-small-b-${f}`).sort());
  for (const f of files) {
    const text = f.data.toString('utf8');
    if (f.name.endsWith('.svg')) assert.match(text, /^<\?xml|^<svg/, f.name);
    else assert.match(text.trim().split('\n').slice(-1)[0], /EOF/, f.name);
  }

  // Print then cut: each machine's button saves its zip of four files, or is disabled with
  // the reason (the figures and what to change) as its tooltip.
  const saved = [];
  for (const m of ['silhouette', 'cricut']) {
    const button = `#download-print-cut-${m}`;
    if (await page.isDisabled(button)) {
      const why = await page.getAttribute(button, 'title');
      assert.match(why, m === 'cricut' ? /Cricut.*171\.45 × 234\.95 mm.*--sheet/ : /Silhouette.*--margin \d+/, why);
      continue;
    }
    const zip = await downloadText(() => page.click(button));
    assert.equal(zip.name, `building-small-b-print-cut-${m}.zip`);
    const names = readZip(readFileSync(zip.path)).map((f) => f.name);
    assert.deepEqual(names, ['print.svg', 'print.pdf', 'cut.svg', 'cut.dxf'].map((f) => `building-small-b-${f}`));
    saved.push(m);
  }
  assert.ok(saved.length >= 1, 'a print-then-cut zip was built and read back');

  // The FOLD file for Origami Simulator, built on click: every face a triangle (what its
  // solver needs: nothing to ear-cut), the card's folds as M/V creases with their angles.
  const simFold = await downloadText(() => page.click('#download-fold-simulator'));
  assert.equal(simFold.name, 'building-small-b-simulator.fold');
  const simJson = JSON.parse(readFileSync(simFold.path, 'utf8'));
  assert.ok(simJson.faces_vertices.length > 100, `${simJson.faces_vertices.length} faces`);
  assert.ok(simJson.faces_vertices.every((f) => f.length === 3), 'every face a triangle');
  const kinds = new Set(simJson.edges_assignment);
  assert.ok(['M', 'V', 'B'].every((k) => kinds.has(k)), [...kinds].join());
  const creases = simJson.edges_assignment.map((a, i) => [a, simJson.edges_foldAngle[i]]).filter(([a]) => a === 'M' || a === 'V');
  assert.ok(creases.every(([a, deg]) => (a === 'M' ? deg < 0 : deg > 0)), 'mountains fold negative, valleys positive');
  assert.equal(await page.isVisible('#error'), false, 'no error shown');

  // A zip that cannot be built (here: the card no longer held, and its options now refused
  // when it is made again) shows the error and leaves the card on screen.
  const shownBefore = await stats();
  await page.evaluate(async () => {
    const { state } = await import('./web/state.js');
    const shown = /** @type {any} */ (state.shown);
    /** @type {any} */ (window).__kept = { key: shown.card.cardKey, options: shown.options };
    shown.card.cardKey = 0;
    shown.options = { ...shown.options, resolution: -5 };
  });
  await page.click('#download-separate');
  await page.waitForSelector('#error:not([hidden])', { timeout: GEN_TIMEOUT });
  assert.match(await page.textContent('#error-text'), /separate zip could not be made.*resolution/);
  assert.deepEqual(await stats(), shownBefore, 'the card stays');
  await page.evaluate(async () => {
    const { state } = await import('./web/state.js');
    const shown = /** @type {any} */ (state.shown);
    const kept = /** @type {any} */ (window).__kept;
    shown.card.cardKey = kept.key;
    shown.options = kept.options;
  });
  await page.click('#error-close');
});

test('a corrupt file shows an error and keeps the previous card', { timeout: GEN_TIMEOUT }, async () => {
  const before = await stats();
  const n = await cardsShown();
  const svgBefore = await page.evaluate(() => document.querySelector('#sheet2d svg')?.outerHTML.length);
  await page.setInputFiles('#file-input', CORRUPT);
  await page.waitForSelector('#error:not([hidden])', { timeout: GEN_TIMEOUT });
  const message = (await page.textContent('#error-text')).trim();
  assert.match(message, /corrupt\.glb/);
  assert.equal(message.split('corrupt.glb').length - 1, 1, `the message names the file once: ${message}`);
  assert.ok(message.length > 'corrupt.glb: '.length + 5, `a useful message: ${message}`);
  assert.equal(await page.getAttribute('#error', 'role'), 'alert');
  assert.equal(await cardsShown(), n, 'no new card');
  assert.deepEqual(await stats(), before, 'the previous card is still shown');
  assert.equal((await page.textContent('#model-name')).trim(), 'building-small-b.glb');
  assert.equal(await page.evaluate(() => document.querySelector('#sheet2d svg')?.outerHTML.length), svgBefore);
  await page.click('#error-close');
  assert.equal(await page.isVisible('#error'), false);
});

test('an invalid setting is reported by name and the previous settings come back', { timeout: GEN_TIMEOUT }, async () => {
  const before = await stats();
  const n = await cardsShown();
  await page.selectOption('#sheet', 'custom');
  await waitForCard(n); // A4 as a custom size: the same sheet, a new card
  const m = await cardsShown();
  await page.fill('#sheet-w', '10');
  await page.press('#sheet-w', 'Enter');
  await page.waitForSelector('#error:not([hidden])', { timeout: GEN_TIMEOUT });
  assert.match(await page.textContent('#error-text'), /sheet width/);
  assert.equal(await cardsShown(), m);
  assert.equal(await page.inputValue('#sheet-w'), '210', 'the width of the card on screen is back');
  assert.deepEqual(await stats(), before);
  await page.click('#error-close');
  await page.selectOption('#sheet', 'a4');
  await waitForCard(m);
});

test('a settings change recomputes; Cancel keeps the card and its settings', { timeout: GEN_TIMEOUT * 2 }, async () => {
  // A changed setting makes a new card of the same model.
  const n = await cardsShown();
  await page.locator('#resolution').fill('48');
  await waitForCard(n);
  assert.equal((await page.textContent('#model-name')).trim(), 'building-small-b.glb');
  assert.match((await stats()).grid, /×/);
  const shown = await stats();
  const m = await cardsShown();

  // A slow run, cancelled while it runs.
  await page.locator('#resolution').fill('512');
  await page.waitForSelector('#busy:not([hidden])', { timeout: 10_000 });
  // Clicked at once, in the page: the run takes about a second, less than Playwright's
  // actionability checks may wait for.
  await page.evaluate(() => document.getElementById('cancel').click());
  await page.waitForSelector('#busy', { state: 'hidden', timeout: 10_000 });
  assert.equal(await cardsShown(), m, 'the cancelled run made no card');
  assert.equal(await page.inputValue('#resolution'), '48', 'the settings of the card on screen are back');
  assert.equal(await page.textContent('#resolution-out'), '48');
  assert.deepEqual(await stats(), shown);
  assert.equal(await page.isVisible('#error'), false, 'cancelling is not an error');
  // The restarted worker still works.
  await page.locator('#resolution').fill('40');
  await waitForCard(await cardsShown());
  assert.equal(await page.inputValue('#resolution'), '40');
});

test('hovering a patch in 2D highlights it in 3D, and the other way round', { timeout: 60_000 }, async () => {
  // 2D → 3D: the patch under the pointer gets the highlight class, and the 3D picture changes.
  const before3d = await canvasShot();
  const target = page.locator('#sheet2d .patch-overlay path.popup').first();
  const box = await target.boundingBox();
  assert.ok(box, 'a pop-up patch is drawn in 2D');
  const patch = await target.getAttribute('data-patch');
  // Hover a point inside the patch itself (its bounding box may hold holes or other patches).
  const inside = await page.evaluate((i) => {
    const path = document.querySelector(`#sheet2d .patch-overlay path[data-patch="${i}"]`);
    const svg = path.ownerSVGElement;
    const len = path.getTotalLength();
    const m = path.getScreenCTM();
    const pt = svg.createSVGPoint();
    const b = path.getBBox();
    for (let k = 0; k < 400; k++) {
      pt.x = b.x + b.width * ((k % 20) + 0.5) / 20;
      pt.y = b.y + b.height * (Math.floor(k / 20) + 0.5) / 20;
      if (path.isPointInFill(pt)) {
        const s = pt.matrixTransform(m);
        const hit = document.elementFromPoint(s.x, s.y);
        if (hit === path) return { x: s.x, y: s.y, len };
      }
    }
    return null;
  }, patch);
  assert.ok(inside, `a point inside patch ${patch}`);
  await page.mouse.move(inside.x, inside.y);
  await page.waitForSelector(`#sheet2d path.hl[data-patch="${patch}"]`, { timeout: 5_000 });
  const lit = await canvasShot();
  assert.ok((await analyse(before3d, lit)).changed > 0.0005, 'the 3D view shows the highlight');

  // 3D → 2D: hovering the card in 3D highlights the patch picked there.
  const view = await page.locator('#view3d').boundingBox();
  let picked = null;
  for (const [fx, fy] of [[0.5, 0.5], [0.5, 0.4], [0.4, 0.55], [0.6, 0.45], [0.5, 0.65]]) {
    await page.mouse.move(view.x + view.width * fx, view.y + view.height * fy, { steps: 2 });
    await frames();
    await frames();
    picked = await page.evaluate(() => document.querySelector('#sheet2d path.hl')?.dataset.patch ?? null);
    if (picked !== null) break;
  }
  assert.ok(picked !== null, 'hovering the 3D card highlights a patch in 2D');
  await page.mouse.move(5, 5);
});

test('Play animates the opening angle; the ghost shows the model', { timeout: 30_000 }, async () => {
  const still = await canvasShot();
  await page.click('#play');
  await page.waitForFunction(() => Number(document.getElementById('angle').value) < 80, null, { timeout: 5_000 });
  await page.click('#play');
  assert.equal((await page.textContent('#play')).trim(), 'Play');
  const moved = await canvasShot();
  assert.ok((await analyse(still, moved)).changed > 0.005, 'the animation moved the card');
  await page.locator('#angle').fill('90');
  const at90 = await canvasShot();
  await page.check('#ghost');
  const ghost = await canvasShot();
  assert.ok((await analyse(at90, ghost)).changed > 0.002, 'the ghost is drawn');
  await page.uncheck('#ghost');
});

test('a .gltf with its .bin, opened together, makes the same card as the .glb', { timeout: GEN_TIMEOUT }, async () => {
  // Split the shared GLB into a .gltf (JSON naming an external buffer) and its .bin.
  const glb = readFileSync(BUILDING);
  const jsonLen = glb.readUInt32LE(12);
  const json = JSON.parse(glb.subarray(20, 20 + jsonLen).toString('utf8'));
  const binStart = 20 + jsonLen;
  const binLen = glb.readUInt32LE(binStart);
  const bin = glb.subarray(binStart + 8, binStart + 8 + binLen);
  json.buffers[0].uri = 'house.bin';
  const dir = mkdtempSync(join(tmpdir(), 'popup-gltf-'));
  try {
    writeFileSync(join(dir, 'house.gltf'), JSON.stringify(json));
    writeFileSync(join(dir, 'house.bin'), bin);
    await page.locator('#resolution').fill('128');
    await waitForCard(await cardsShown());
    const fromGlb = await stats();
    const n = await cardsShown();
    await page.setInputFiles('#file-input', [join(dir, 'house.gltf'), join(dir, 'house.bin')]);
    await waitForCard(n);
    assert.equal((await page.textContent('#model-name')).trim(), 'house.gltf');
    const fromGltf = await stats();
    assert.equal(fromGltf.triangles, fromGlb.triangles);
    assert.equal(fromGltf.patches, fromGlb.patches);
    const fold = await downloadText(() => page.click('#download-fold'));
    assert.equal(fold.name, 'house.fold');
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});

test('dropping a file anywhere on the page opens it', { timeout: GEN_TIMEOUT }, async () => {
  const b64 = readFileSync(join(MODELS, 'building-garage.glb')).toString('base64');
  const n = await cardsShown();
  const dt = await page.evaluateHandle((data) => {
    const t = new DataTransfer();
    t.items.add(new File([Uint8Array.from(atob(data), (c) => c.charCodeAt(0))], 'building-garage.glb'));
    return t;
  }, b64);
  await page.dispatchEvent('main', 'dragenter', { dataTransfer: dt });
  await page.dispatchEvent('main', 'dragover', { dataTransfer: dt });
  assert.ok(await page.evaluate(() => document.body.classList.contains('dragging')), 'the drop zone is highlighted');
  assert.ok(await page.isVisible('#drop-overlay'));
  await page.dispatchEvent('main', 'drop', { dataTransfer: dt });
  await waitForCard(n);
  assert.equal(await page.evaluate(() => document.body.classList.contains('dragging')), false);
  assert.equal((await page.textContent('#model-name')).trim(), 'building-garage.glb');
  assert.equal((await stats()).verdict, 'passed');
});

test('the page answers while an N = 512 card is made: generation is off the main thread', { timeout: GEN_TIMEOUT }, async () => {
  // A zero-delay timer loop on the main thread records its longest wait. Generating on the
  // main thread would block it for the whole run; in the worker only taking the result in
  // (structured clone, the 2D view, the mesh upload) blocks it, for a small part of the run.
  await page.evaluate(() => {
    window.__gap = { max: 0, ticks: 0, on: true };
    let last = performance.now();
    const tick = () => {
      const t = performance.now();
      window.__gap.max = Math.max(window.__gap.max, t - last);
      window.__gap.ticks++;
      last = t;
      if (window.__gap.on) setTimeout(tick, 0);
    };
    setTimeout(tick, 0);
  });
  const n = await cardsShown();
  const t0 = Date.now();
  await page.locator('#resolution').fill('512');
  await waitForCard(n);
  const wall = Date.now() - t0;
  const gap = await page.evaluate(() => {
    window.__gap.on = false;
    return window.__gap;
  });
  assert.equal((await stats()).verdict, 'passed');
  assert.ok(gap.ticks > 20, `the timer loop ran ${gap.ticks} times`);
  assert.ok(gap.max < Math.max(150, wall / 3), `the main thread was blocked for ${gap.max.toFixed(0)} ms of a ${wall} ms run`);
  await page.locator('#resolution').fill('64');
  await waitForCard(n + 1);
});

test('the WebGL2 backend draws the card too', { timeout: GEN_TIMEOUT }, async () => {
  const gl = await context.newPage();
  gl.on('console', (msg) => {
    if (msg.type() === 'error') consoleErrors.push(`webgl2 page: ${msg.text()}`);
  });
  gl.on('pageerror', (err) => consoleErrors.push(`webgl2 page error: ${err.stack ?? err.message}`));
  try {
    await gl.goto(`${server.url}?backend=webgl2`);
    await gl.waitForFunction(() => Number(document.body.dataset.cards ?? 0) > 0, null, { timeout: GEN_TIMEOUT });
    await gl.waitForFunction(() => document.getElementById('backend').textContent === 'WebGL2', null, { timeout: 30_000 });
    await gl.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    const a = analyse(await pixels(gl, await gl.locator('#view3d').screenshot()));
    assert.ok(a.foreground > 0.02 && a.colours > 8, `the WebGL2 view is blank: ${JSON.stringify(a)}`);
  } finally {
    await gl.close();
  }
});

test('no console errors, and no request outside the page\'s own origin', () => {
  assert.deepEqual(consoleErrors, []);
  assert.deepEqual(foreignRequests, []);
});
