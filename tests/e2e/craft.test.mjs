// End-to-end tests of the page as a craft tool: sheets, cut-outs drawn with the mouse, moved
// vertices, dragged planes, undo and redo, projects saved and opened again.
//
//   cd tests && npm test          (after scripts/build-web.sh)
//
// One browser for the file; the tests run in order and build on each other.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { launch, svgRoot, MODELS, GEN_TIMEOUT } from './harness.mjs';

const BUILDING = join(MODELS, 'building-small-b.glb');

let h;
let page;
let dir;
// Carried from test to test.
let plain; // stats of the building without edits
let plainCard; // {holes, …} of that card: its automatic openings are holes too
let plainGround; // its ground height control (the placement search may have set it)
let plainBackdrop;
let windowed; // stats with the window cut out
let windowedCard; // {holes, patches, cuts}
let projectPath;
let project;

before(async () => {
  // A larger window than page.test.mjs, so that the 2D view has room for fine drags.
  h = await launch({ viewport: { width: 1600, height: 1000 } });
  page = h.page;
  dir = mkdtempSync(join(tmpdir(), 'popup-craft-'));
});

after(async () => {
  await h?.close();
  if (dir) rmSync(dir, { recursive: true, force: true });
});

// -------------------------------------------------------------------------------------------
// Helpers

/** The card on screen, as far as the checks need it. */
const cardSummary = () =>
  page.evaluate(() => {
    const c = window.__popup.card;
    return {
      ok: c.report.ok,
      holes: c.report.holes,
      // The automatic openings' faces, which are holes too.
      openingFaces: c.openings.reduce((a, o) => a + o.faces, 0),
      problems: c.report.problems,
      patches: c.stats.patches,
      cuts: c.stats.cuts,
      sheet: [c.sheet.widthMm, c.sheet.heightMm],
      edits: window.__popup.edits,
      history: window.__popup.history,
    };
  });

/** Sheet mm → page pixels through the inline SVG's transform. */
const toScreen = (mm) =>
  page.evaluate(([x, y]) => {
    const svg = document.querySelector('#sheet2d svg.sheet-svg');
    const p = new DOMPoint(x, y).matrixTransform(svg.getScreenCTM());
    return [p.x, p.y];
  }, mm);

/** Drags the mouse from a to b (sheet mm) in the 2D view. */
async function dragMm(a, b) {
  const [ax, ay] = await toScreen(a);
  const [bx, by] = await toScreen(b);
  await page.mouse.move(ax, ay);
  await page.mouse.down();
  await page.mouse.move((ax + bx) / 2, (ay + by) / 2, { steps: 3 });
  await page.mouse.move(bx, by, { steps: 3 });
  await page.mouse.up();
}

/**
 * A window for a wall: a rectangle (sheet mm) well inside the outline of a large vertical
 * pop-up patch of the card on screen (two cells of wall kept all round).
 */
const findWindow = () =>
  page.evaluate(() => {
    const card = window.__popup.card;
    const k = card.frame.mmPerCell;
    const inside = (rings, x, y) => {
      let c = false;
      for (const r of rings) {
        for (let i = 0, n = r.length / 2, j = n - 1; i < n; j = i++) {
          const [ax, ay, bx, by] = [r[2 * i], r[2 * i + 1], r[2 * j], r[2 * j + 1]];
          if (ay > y !== by > y && x < ax + ((y - ay) * (bx - ax)) / (by - ay)) c = !c;
        }
      }
      return c;
    };
    const box = (p) => {
      const r = p.outline[0];
      let [x0, y0, x1, y1] = [Infinity, Infinity, -Infinity, -Infinity];
      for (let i = 0; i < r.length; i += 2) {
        x0 = Math.min(x0, r[i]);
        x1 = Math.max(x1, r[i]);
        y0 = Math.min(y0, r[i + 1]);
        y1 = Math.max(y1, r[i + 1]);
      }
      return { x0, y0, x1, y1, area: (x1 - x0) * (y1 - y0) };
    };
    const walls = card.patches
      .filter((p) => p.role === 'popup' && p.orientation === 'vertical')
      .map((p) => ({ p, b: box(p) }))
      .sort((a, b) => b.b.area - a.b.area);
    // Not a whole number of half cells: no face centre on the rectangle's edges.
    const pad = 2.3 * k;
    for (const { p, b } of walls) {
      for (const cells of [8, 6, 5]) {
        const size = cells * k;
        for (let y = b.y0 + pad; y + size + pad < b.y1; y += k) {
          for (let x = b.x0 + pad; x + size + pad < b.x1; x += k) {
            let ok = true;
            for (let a = 0; a <= 12 && ok; a++) {
              for (let c = 0; c <= 12 && ok; c++) {
                ok = inside(p.outline, x - pad + ((size + 2 * pad) * a) / 12, y - pad + ((size + 2 * pad) * c) / 12);
              }
            }
            if (ok) return { patch: p.index, rect: [[x, y], [x + size, y + size]], k };
          }
        }
      }
    }
    return null;
  });

async function expectRefusal(pattern) {
  await page.waitForSelector('#error:not([hidden])', { timeout: GEN_TIMEOUT });
  await h.idle();
  const message = (await page.textContent('#error-text')).trim();
  assert.match(message, pattern);
  return message;
}

// -------------------------------------------------------------------------------------------
// The tests

test('a window cut out of a wall with the mouse: verified, with a hole; SVG and FOLD downloads', { timeout: GEN_TIMEOUT * 2 }, async () => {
  await page.goto(h.url);
  await h.waitForCard(0);
  // The sheet is A4 portrait.
  await page.selectOption('#sheet', 'a4');
  await page.selectOption('#orientation', 'portrait');
  await h.idle();
  const n = await h.cardsShown();
  await page.setInputFiles('#file-input', BUILDING);
  await h.waitForCard(n);
  assert.equal((await page.textContent('#model-name')).trim(), 'building-small-b.glb');
  plain = await h.stats();
  plainCard = await cardSummary();
  plainGround = await page.inputValue('#ground');
  plainBackdrop = await page.inputValue('#backdrop');
  assert.equal(plain.verdict, 'passed');
  // No cut-out yet: the only holes are the automatic openings.
  assert.equal(plainCard.edits.cutouts.length, 0);
  assert.equal(plain.holes, `${plainCard.holes} cells`);
  assert.equal(plainCard.holes, plainCard.openingFaces, 'the holes are the faces of the automatic openings');
  assert.equal(plain.openings, String(await page.evaluate(() => window.__popup.card.openings.length)));
  assert.match(plain.slivers, /^\d+$/, 'slivers merged are shown');
  const before = await cardSummary();
  assert.deepEqual(before.sheet, [210, 297]);

  const win = await findWindow();
  assert.ok(win, 'a wall with room for a window');
  await page.click('#tool-cutout');
  assert.equal(await page.getAttribute('#tool-cutout', 'aria-pressed'), 'true');
  const m = await h.cardsShown();
  await dragMm(win.rect[0], win.rect[1]);
  await h.waitForCard(m);
  assert.equal(await page.isVisible('#error'), false, `no error: ${await page.textContent('#error-text')}`);

  const c = await cardSummary();
  assert.equal(c.ok, true, `the verifier passes: ${c.problems}`);
  assert.ok(c.holes > plainCard.holes, `the card has a hole: ${c.holes} cells, ${plainCard.holes} before`);
  // The cut-out is the dragged rectangle, in sheet mm.
  assert.equal(c.edits.cutouts.length, 1);
  const xs = c.edits.cutouts[0].map((p) => p[0]);
  const ys = c.edits.cutouts[0].map((p) => p[1]);
  for (const [got, want] of [[Math.min(...xs), win.rect[0][0]], [Math.max(...xs), win.rect[1][0]], [Math.min(...ys), win.rect[0][1]], [Math.max(...ys), win.rect[1][1]]]) {
    assert.ok(Math.abs(got - want) < 0.5, `cut-out corner ${got} is near ${want}`);
  }
  // A hole of (size/k)² cells, give or take the cells on its border.
  const cells = Math.round((win.rect[1][0] - win.rect[0][0]) / win.k);
  assert.equal(c.openingFaces, plainCard.openingFaces, 'the same automatic openings');
  const cut = c.holes - plainCard.holes;
  assert.ok(cut >= (cells - 1) ** 2 && cut <= (cells + 1) ** 2, `${cut} cells for a ${cells}-cell square`);
  windowed = await h.stats();
  windowedCard = c;
  assert.equal(windowed.verdict, 'passed');
  assert.equal(windowed.holes, `${c.holes} cells`);
  assert.notEqual(windowed.cuts, plain.cuts, 'the window is cut free');
  // Shown in the 2D view and listed.
  assert.equal(await page.locator('#sheet2d .edit-layer polygon.cutout').count(), 1);
  assert.equal(await page.locator('#edits-list li').count(), 1);
  assert.match(await page.textContent('#edits-list li'), /Cut-out 1/);

  // Downloads: the SVG is the A4 sheet, the FOLD parses.
  await page.selectOption('#svg-style', 'print');
  const svg = await h.download(() => page.click('#download-svg'));
  assert.equal(svg.name, 'building-small-b-print.svg');
  const root = await svgRoot(page, svg.text);
  assert.equal(root.error, null);
  assert.equal(root.width, '210mm');
  assert.equal(root.height, '297mm');
  assert.equal(root.viewBox, '0 0 210 297');
  const fold = await h.download(() => page.click('#download-fold'));
  assert.equal(fold.name, 'building-small-b.fold');
  const f = JSON.parse(fold.text);
  assert.ok(Array.isArray(f.vertices_coords) && f.vertices_coords.length > 0);
  assert.ok(Array.isArray(f.faces_vertices) && f.faces_vertices.length > 0);
  assert.ok(f.edges_assignment.includes('M') && f.edges_assignment.includes('V') && f.edges_assignment.includes('B'));

  // The project: the model's bytes, the settings and the cut-out.
  const saved = await h.download(() => page.click('#save-project'));
  assert.equal(saved.name, 'building-small-b.popup.json');
  project = JSON.parse(saved.text);
  assert.equal(project.format, 'popup-project');
  assert.equal(project.version, 1);
  assert.equal(project.model.files.length, 1);
  assert.equal(project.model.files[0].name, 'building-small-b.glb');
  assert.ok(Buffer.from(project.model.files[0].base64, 'base64').equals(readFileSync(BUILDING)), 'the model bytes round-trip');
  assert.equal(project.options.sheetWidthMm, 210);
  assert.equal(project.options.sheetHeightMm, 297);
  assert.equal(project.options.marginMm, 10);
  assert.equal(project.options.minFeatureMm, 1);
  assert.deepEqual(project.options.edits, c.edits);
  projectPath = join(dir, 'building-small-b.popup.json');
  writeFileSync(projectPath, saved.text);
});

test('a cut-out that touches the edge of the card, or takes the foot of a wall, is refused; the card stays', { timeout: GEN_TIMEOUT * 2 }, async () => {
  const n = await h.cardsShown();
  const history = (await cardSummary()).history;
  // Over the card's top-left corner.
  const corner = await page.evaluate(() => {
    const r = document.querySelector('#sheet2d svg g#outline rect');
    return [Number(r.getAttribute('x')), Number(r.getAttribute('y'))];
  });
  await dragMm([corner[0] - 4, corner[1] - 4], [corner[0] + 12, corner[1] + 12]);
  const edge = await expectRefusal(/cut-out 2 .*outer edge/);
  assert.match(edge, /^building-small-b\.glb: /);
  assert.equal(await h.cardsShown(), n, 'no new card');
  assert.deepEqual(await h.stats(), windowed, 'the previous card is still shown');
  const c = await cardSummary();
  assert.equal(c.edits.cutouts.length, 1, 'the refused cut-out is not kept');
  assert.deepEqual(c.history, history, 'a refused edit is not a state of the history');
  assert.equal(await page.locator('#edits-list li').count(), 1);
  await page.click('#error-close');

  // A strip along the foot of the widest wall: what stands on it would hang from one fold.
  const strip = await page.evaluate(() => {
    const card = window.__popup.card;
    const k = card.frame.mmPerCell;
    let best = null;
    for (const p of card.patches) {
      if (p.role !== 'popup' || p.orientation !== 'vertical') continue;
      const r = p.outline[0];
      let [x0, y1, x1] = [Infinity, -Infinity, -Infinity];
      for (let i = 0; i < r.length; i += 2) {
        x0 = Math.min(x0, r[i]);
        x1 = Math.max(x1, r[i]);
        y1 = Math.max(y1, r[i + 1]);
      }
      if (!best || x1 - x0 > best.w) best = { w: x1 - x0, a: [x0 - 0.3 * k, y1 - 1.2 * k], b: [x1 + 0.3 * k, y1 + 0.2 * k] };
    }
    return best;
  });
  await dragMm(strip.a, strip.b);
  await expectRefusal(/cut-out 2 would break the card, so it was not made/);
  assert.equal(await h.cardsShown(), n);
  assert.deepEqual(await h.stats(), windowed);
  assert.equal((await cardSummary()).edits.cutouts.length, 1);
  await page.click('#error-close');
  await page.click('#tool-cutout');
  assert.equal(await page.getAttribute('#tool-cutout', 'aria-pressed'), 'false');
});

test('undo and redo (buttons and keys) bring back the previous cards and their stats', { timeout: GEN_TIMEOUT * 2 }, async () => {
  const start = (await cardSummary()).history;
  let n = await h.cardsShown();
  await page.click('#undo');
  await h.waitForCard(n);
  assert.deepEqual(await h.stats(), plain, 'undo: the card without the window');
  let c = await cardSummary();
  assert.equal(c.holes, plainCard.holes);
  assert.equal(c.edits.cutouts.length, 0);
  assert.equal(c.history.index, start.index - 1);
  assert.equal(await page.isVisible('#edits'), false);
  assert.equal(await page.isDisabled('#redo'), false);

  n = await h.cardsShown();
  await page.click('#redo');
  await h.waitForCard(n);
  assert.deepEqual(await h.stats(), windowed, 'redo: the window is back');
  assert.equal((await cardSummary()).holes, windowedCard.holes);
  assert.equal(await page.isDisabled('#redo'), true);

  // The keys, away from any text field.
  await page.locator('#sheet2d').focus().catch(() => {});
  await page.evaluate(() => document.activeElement?.blur?.());
  n = await h.cardsShown();
  await page.keyboard.press('Control+z');
  await h.waitForCard(n);
  assert.deepEqual(await h.stats(), plain, 'Ctrl+Z');
  n = await h.cardsShown();
  await page.keyboard.press('Control+Shift+z');
  await h.waitForCard(n);
  assert.deepEqual(await h.stats(), windowed, 'Ctrl+Shift+Z');
  n = await h.cardsShown();
  await page.keyboard.press('Control+z');
  await h.waitForCard(n);
  n = await h.cardsShown();
  await page.keyboard.press('Control+y');
  await h.waitForCard(n);
  assert.deepEqual(await h.stats(), windowed, 'Ctrl+Y');
  assert.deepEqual((await cardSummary()).history, start);
});

test('a polygon cut-out: click its corners, double-click the last; undo takes it back', { timeout: GEN_TIMEOUT }, async () => {
  await page.click('#tool-cutout');
  const win = await findWindow();
  assert.ok(win, 'room for another cut-out');
  const [[x0, y0], [x1, y1]] = win.rect;
  const corners = [[x0, y0], [x1, y0], [x0, y1]];
  const screen = [];
  for (const c of corners) screen.push(await toScreen(c));
  const n = await h.cardsShown();
  await page.mouse.click(...screen[0]);
  await page.mouse.click(...screen[1]);
  assert.equal(await page.locator('#sheet2d .tool-layer polyline.rubber').count(), 1, 'the polygon being drawn is shown');
  await page.mouse.dblclick(...screen[2]);
  await h.waitForCard(n);
  assert.equal(await page.isVisible('#error'), false, await page.textContent('#error-text'));
  const c = await cardSummary();
  assert.equal(c.ok, true);
  assert.equal(c.edits.cutouts.length, 2);
  assert.equal(c.edits.cutouts[1].length, 3, 'a triangle');
  assert.ok(c.holes > windowedCard.holes, `more cells cut out: ${c.holes}`);
  assert.equal(await page.locator('#sheet2d .edit-layer polygon.cutout').count(), 2);
  await page.click('#tool-cutout');
  const m = await h.cardsShown();
  await page.click('#undo');
  await h.waitForCard(m);
  assert.deepEqual(await h.stats(), windowed);
});

test('the saved project opens in a fresh page to the same card, re-verified', { timeout: GEN_TIMEOUT * 2 }, async () => {
  await page.goto(h.url);
  await h.waitForCard(0);
  assert.match(await page.textContent('#model-name'), /temple/i);
  const n = await h.cardsShown();
  await page.setInputFiles('#project-input', projectPath);
  await h.waitForCard(n);
  assert.equal(await page.isVisible('#error'), false, await page.textContent('#error-text'));
  assert.equal((await page.textContent('#model-name')).trim(), 'building-small-b.glb');
  const s = await h.stats();
  assert.deepEqual(s, windowed, 'the same stats: patches, folds, cuts, fidelity, holes');
  for (const k of ['patches', 'folds', 'cuts', 'deviation', 'exact', 'verdict']) assert.equal(s[k], windowed[k], k);
  const c = await cardSummary();
  assert.equal(c.ok, true);
  assert.equal(c.holes, windowedCard.holes, 'the same hole');
  assert.deepEqual(c.edits, project.options.edits);
  assert.deepEqual(await page.evaluate(() => window.__popup.options), project.options, 'the options exactly');
  assert.equal(await page.inputValue('#sheet'), 'a4');
  assert.equal(await page.inputValue('#orientation'), 'portrait');
  assert.equal(await page.inputValue('#margin'), '10');
  assert.equal(await page.locator('#edits-list li').count(), 1);

  // Saved again, the project is the same file.
  const again = await h.download(() => page.click('#save-project'));
  assert.deepEqual(JSON.parse(again.text), project);

  // Dropped on the page, after undoing to the sample, it opens the same way.
  let m = await h.cardsShown();
  await page.click('#undo');
  await h.waitForCard(m);
  assert.match(await page.textContent('#model-name'), /temple/i);
  m = await h.cardsShown();
  const dt = await page.evaluateHandle((text) => {
    const t = new DataTransfer();
    t.items.add(new File([text], 'building-small-b.popup.json', { type: 'application/json' }));
    return t;
  }, readFileSync(projectPath, 'utf8'));
  await page.dispatchEvent('main', 'dragenter', { dataTransfer: dt });
  await page.dispatchEvent('main', 'drop', { dataTransfer: dt });
  await h.waitForCard(m);
  assert.equal((await page.textContent('#model-name')).trim(), 'building-small-b.glb');
  assert.deepEqual(await h.stats(), windowed);
});

test('a bad project file is reported by name and the card stays', { timeout: GEN_TIMEOUT }, async () => {
  const n = await h.cardsShown();
  const shown = await h.stats();
  const cases = [
    ['not-json.popup.json', '{"format": "popup-project", ', /not-json\.popup\.json: .*not JSON/],
    ['other.popup.json', JSON.stringify({ format: 'something-else', version: 1 }), /other\.popup\.json: this is not a Popup project/],
    ['future.popup.json', JSON.stringify({ ...project, version: 2 }), /future\.popup\.json: project version 2 is not supported/],
    ['nofiles.popup.json', JSON.stringify({ ...project, model: { files: [] } }), /nofiles\.popup\.json: .*no files/],
    ['badopt.popup.json', JSON.stringify({ ...project, options: { ...project.options, resolution: 3 } }), /badopt\.popup\.json: resolution 3 is too small/],
  ];
  for (const [name, text, pattern] of cases) {
    const path = join(dir, name);
    writeFileSync(path, text);
    await page.setInputFiles('#project-input', path);
    await expectRefusal(pattern);
    assert.equal(await h.cardsShown(), n, name);
    assert.deepEqual(await h.stats(), shown, name);
    assert.equal(await page.inputValue('#resolution'), String(project.options.resolution), `${name}: the settings on screen are back`);
    await page.click('#error-close');
  }
});

test('A5 landscape gives a 210 × 148 mm SVG, with the cut-out on the same cells', { timeout: GEN_TIMEOUT * 2 }, async () => {
  await page.selectOption('#sheet', 'a5');
  await page.selectOption('#orientation', 'landscape');
  await page.waitForFunction(() => {
    const c = window.__popup.card;
    return c.sheet.widthMm === 210 && c.sheet.heightMm === 148 && document.getElementById('busy').hidden;
  }, null, { timeout: GEN_TIMEOUT });
  assert.equal(await page.isVisible('#error'), false, await page.textContent('#error-text'));
  const c = await cardSummary();
  assert.equal(c.ok, true);
  // The automatic openings depend on the sheet (a narrow one is not cut on a small sheet).
  assert.equal(c.holes - c.openingFaces, windowedCard.holes - windowedCard.openingFaces, 'the cut-out followed the card onto the new sheet');
  const svg = await h.download(() => page.click('#download-svg'));
  const root = await svgRoot(page, svg.text);
  assert.equal(root.width, '210mm');
  assert.equal(root.height, '148mm');
  assert.equal(root.viewBox, '0 0 210 148');
  // A3 and a margin are there too.
  assert.ok(await page.locator('#sheet option[value="a3"]').count());
  await page.selectOption('#sheet', 'a4');
  await page.selectOption('#orientation', 'portrait');
  await page.waitForFunction(() => window.__popup.card.sheet.heightMm === 297 && document.getElementById('busy').hidden, null, { timeout: GEN_TIMEOUT });
  assert.equal((await cardSummary()).holes, windowedCard.holes);
});

test('a cut-line vertex dragged in 2D moves within its safe zone; a vertex off the cuts is refused', { timeout: GEN_TIMEOUT * 2 }, async () => {
  await page.click('#tool-vertex');
  assert.equal(await page.getAttribute('#tool-vertex', 'aria-pressed'), 'true');
  assert.ok(await page.locator('#sheet2d .edit-layer path.cut-vertices').count(), 'the movable vertices are shown');
  // A cut vertex off the fold lines, with no other cut vertex close by.
  const pick = await page.evaluate(() => {
    const card = window.__popup.card;
    const cv = card.cutVertices;
    const k = card.frame.mmPerCell;
    const n = cv.onFold.length;
    for (let j = 0; j < n; j++) {
      if (cv.onFold[j]) continue;
      const [x, y] = [cv.positionsMm[2 * j], cv.positionsMm[2 * j + 1]];
      let near = 0;
      for (let i = 0; i < n; i++) if (i !== j && Math.hypot(cv.positionsMm[2 * i] - x, cv.positionsMm[2 * i + 1] - y) < 1.5 * k) near++;
      if (near <= 2 && cv.lattice[2 * j] > 3) return { col: cv.lattice[2 * j], row: cv.lattice[2 * j + 1], at: [x, y], k, home: [card.frame.originMm[0] + cv.lattice[2 * j] * k, card.frame.originMm[1] + cv.lattice[2 * j + 1] * k] };
    }
    return null;
  });
  assert.ok(pick, 'a cut vertex to move');
  // Zoomed in on it with the wheel (the point under the pointer stays put).
  const viewBox = () => page.getAttribute('#sheet2d svg.sheet-svg', 'viewBox');
  assert.equal(await viewBox(), '0 0 210 297');
  assert.equal(await page.isDisabled('#fit-2d'), true);
  // Whole pixels: wheel events carry whole-pixel coordinates.
  const [sx, sy] = (await toScreen(pick.at)).map(Math.round);
  const anchor = await page.evaluate(([x, y]) => {
    const svg = document.querySelector('#sheet2d svg.sheet-svg');
    const p = new DOMPoint(x, y).matrixTransform(svg.getScreenCTM().inverse());
    return [p.x, p.y];
  }, [sx, sy]);
  await page.mouse.move(sx, sy);
  await page.mouse.wheel(0, -500);
  await page.mouse.wheel(0, -500);
  await page.waitForFunction(() => document.querySelector('#sheet2d svg.sheet-svg').getAttribute('viewBox') !== '0 0 210 297');
  const zoomed = await viewBox();
  const zw = Number(zoomed.split(' ')[2]);
  assert.ok(zw < 60, `zoomed in: ${zoomed}`);
  const [tx, ty] = await toScreen(anchor);
  assert.ok(Math.hypot(tx - sx, ty - sy) < 1, `the point under the pointer stays: ${[sx, sy, tx, ty, zoomed]}`);
  assert.equal(await page.isDisabled('#fit-2d'), false);
  let n = await h.cardsShown();
  // Dragged 4 cells to the right: it stops at the edge of its safe zone (0.4 cell from home).
  await dragMm(pick.at, [pick.at[0] + 4 * pick.k, pick.at[1]]);
  await h.waitForCard(n);
  assert.equal(await viewBox(), zoomed, 'an edit keeps the zoom');
  assert.equal(await page.isVisible('#error'), false, await page.textContent('#error-text'));
  let c = await cardSummary();
  assert.equal(c.ok, true);
  assert.equal(c.edits.moves.length, 1);
  assert.equal(c.edits.moves[0].col, pick.col);
  assert.equal(c.edits.moves[0].row, pick.row);
  const now = await page.evaluate(({ col, row }) => {
    const cv = window.__popup.card.cutVertices;
    for (let j = 0; j < cv.onFold.length; j++) if (cv.lattice[2 * j] === col && cv.lattice[2 * j + 1] === row) return [cv.positionsMm[2 * j], cv.positionsMm[2 * j + 1]];
    return null;
  }, pick);
  assert.ok(now, 'the vertex is still on a cut');
  assert.ok(Math.abs(now[0] - (pick.home[0] + 0.4 * pick.k)) < 0.01 * pick.k, `clamped to the safe zone: ${now[0]} vs ${pick.home[0] + 0.4 * pick.k}`);
  assert.match(await page.textContent('#edits-list'), new RegExp(`Vertex ${pick.col}, ${pick.row}`));

  await page.click('#fit-2d');
  assert.equal(await viewBox(), '0 0 210 297');

  // A lattice vertex far from every cut.
  const off = await page.evaluate(() => {
    const card = window.__popup.card;
    const cv = card.cutVertices;
    const k = card.frame.mmPerCell;
    const svg = document.querySelector('#sheet2d svg.sheet-svg');
    const mmPerPx = 1 / svg.getScreenCTM().a;
    const g = card.stats.grid;
    for (let row = -g.nz + 4; row < g.ny - 4; row += 3) {
      for (let col = 4; col < g.nx - 4; col += 3) {
        const [x, y] = [card.frame.originMm[0] + col * k, card.frame.originMm[1] + row * k];
        let far = true;
        for (let j = 0; j < cv.onFold.length && far; j++) far = Math.hypot(cv.positionsMm[2 * j] - x, cv.positionsMm[2 * j + 1] - y) > Math.max(2 * k, 16 * mmPerPx);
        if (far) return { at: [x, y], col, row, k };
      }
    }
    return null;
  });
  assert.ok(off, 'a vertex off the cuts');
  n = await h.cardsShown();
  const shown = await h.stats();
  await dragMm(off.at, [off.at[0] + 6 * off.k, off.at[1]]);
  await expectRefusal(new RegExp(`vertex \\(${off.col}, ${off.row}\\) is not on a cut line`));
  assert.equal(await h.cardsShown(), n);
  assert.deepEqual(await h.stats(), shown);
  await page.click('#error-close');
  await page.click('#tool-vertex');

  // Edits removed from the list, one by one.
  n = await h.cardsShown();
  await page.click('#edits-list li[data-move="0"] button.remove');
  await h.waitForCard(n);
  c = await cardSummary();
  assert.equal(c.edits.moves.length, 0);
  assert.equal(c.edits.cutouts.length, 1);
  n = await h.cardsShown();
  await page.click('#edits-list li[data-cutout="0"] button.remove');
  await h.waitForCard(n);
  c = await cardSummary();
  assert.equal(c.holes, plainCard.holes);
  assert.deepEqual(await h.stats(), plain, 'without edits, the plain card again');
});

test('ground and backdrop dragged in the 3D view move the sliders and make a new card', { timeout: GEN_TIMEOUT * 2 }, async () => {
  const box = await page.locator('#view3d-wrap').boundingBox();
  await page.click('#tool-planes');
  assert.equal(await page.getAttribute('#tool-planes', 'aria-pressed'), 'true');
  let n = await h.cardsShown();
  // Lower half, upwards by a fifth of the view: the ground rises by 0.2.
  const x = box.x + box.width / 2;
  await page.mouse.move(x, box.y + box.height * 0.8);
  await page.mouse.down();
  await page.mouse.move(x, box.y + box.height * 0.7, { steps: 3 });
  await page.mouse.move(x, box.y + box.height * 0.6, { steps: 3 });
  assert.equal(await page.isVisible('#plane-badge'), true);
  await page.mouse.up();
  await h.waitForCard(n);
  assert.equal(await page.isVisible('#error'), false, await page.textContent('#error-text'));
  const ground = Number(await page.inputValue('#ground'));
  assert.ok(Math.abs(ground - (Number(plainGround) + 0.2)) < 0.02, `ground ${ground}, from ${plainGround}`);
  assert.equal(await page.textContent('#ground-out'), ground.toFixed(2));
  let c = await page.evaluate(() => ({ ok: window.__popup.card.report.ok, o: window.__popup.options }));
  assert.equal(c.ok, true);
  assert.equal(c.o.ground, ground);
  await page.click('#tool-planes');

  // Alt+drag in the upper half, downwards: the backdrop comes forwards.
  n = await h.cardsShown();
  await page.keyboard.down('Alt');
  await page.mouse.move(x, box.y + box.height * 0.2);
  await page.mouse.down();
  await page.mouse.move(x, box.y + box.height * 0.3, { steps: 4 });
  await page.mouse.up();
  await page.keyboard.up('Alt');
  await h.waitForCard(n);
  assert.equal(await page.isVisible('#error'), false, await page.textContent('#error-text'));
  const backdrop = Number(await page.inputValue('#backdrop'));
  assert.ok(Math.abs(backdrop - (Number(plainBackdrop) + 0.1)) < 0.02, `backdrop ${backdrop}, from ${plainBackdrop}`);
  c = await page.evaluate(() => ({ ok: window.__popup.card.report.ok, o: window.__popup.options }));
  assert.equal(c.ok, true);
  assert.equal(c.o.backdrop, backdrop);
  assert.equal(c.o.ground, ground, 'the ground stays');

  // Both are states of the history.
  n = await h.cardsShown();
  await page.click('#undo');
  await h.waitForCard(n);
  assert.equal(await page.inputValue('#backdrop'), plainBackdrop);
  assert.equal(Number(await page.inputValue('#ground')), ground);
});

test('undo far back: states whose card was let go are made again, to the same stats', { timeout: GEN_TIMEOUT * 2 }, async () => {
  // Now: the ground moved (the backdrop undone). One state back is the plain card.
  const start = (await cardSummary()).history;
  for (const v of ['19', '18', '17', '16', '15']) {
    const n = await h.cardsShown();
    await page.locator('#smoothing').fill(v);
    await h.waitForCard(n);
  }
  const now = (await cardSummary()).history;
  assert.equal(now.index, start.index + 5);
  assert.equal(now.length, now.index + 1, 'a new change drops the redo branch');
  for (let k = 0; k < 6; k++) {
    const n = await h.cardsShown();
    await page.click('#undo');
    await h.waitForCard(n);
  }
  assert.equal((await cardSummary()).history.index, start.index - 1);
  assert.equal(await page.inputValue('#ground'), plainGround);
  assert.equal(await page.inputValue('#smoothing'), '20');
  assert.deepEqual(await h.stats(), plain, 'the plain card, made again');
});

test('no console errors, and no request outside the page\'s own origin', () => {
  assert.deepEqual(h.consoleErrors, []);
  assert.deepEqual(h.foreignRequests, []);
});
