// End-to-end tests of architecture that stays recognisable (issue #12): the view deviation in
// the stats, automatic openings (listed, outlined, closed as an undoable edit, a setting), and
// the placement search after a model is opened (thumbnails, the best applied by itself, the
// detected up axis, stopped by a new card or by the user).
//
//   cd tests && npm test          (after scripts/build-web.sh)
//
// One browser for the file; the tests run in order and build on each other.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { basename, join } from 'node:path';
import { launch, ROOT, GEN_TIMEOUT } from './harness.mjs';

const BUILDINGS = join(ROOT, 'tests/fixtures/buildings');
const BRIDGE = join(BUILDINGS, 'bridge.glb');
const HOUSE_Z = join(BUILDINGS, 'house-z.glb');
const COLONNADE = join(BUILDINGS, 'colonnade.glb');
const STAIR = join(BUILDINGS, 'stair.glb');

let h;
let page;

before(async () => {
  h = await launch();
  page = h.page;
});

after(async () => {
  await h?.close();
});

/** The card on screen and the page's placement, as far as the checks need them. */
const summary = () =>
  page.evaluate(() => {
    const p = window.__popup;
    const c = p.card;
    return {
      ok: c.report.ok,
      openings: c.openings,
      view: c.view,
      options: p.options,
      edits: p.edits,
      history: p.history,
      placement: p.placement && { status: p.placement.status, detectedUp: p.placement.detectedUp, candidates: p.placement.search?.candidates.map(({ svg, ...rest }) => ({ ...rest, svg: svg.length })) ?? [] },
    };
  });

/** The placement controls on screen. */
const placementControls = async () => ({
  rotate: Number(await page.inputValue('#rotate')),
  ground: Number(await page.inputValue('#ground')),
  backdrop: Number(await page.inputValue('#backdrop')),
  upAxis: await page.inputValue('#up-axis'),
});

/** Rotation modulo 360°, in (-180, 180]. */
const deg = (r) => {
  const x = ((r % 360) + 360) % 360;
  return x > 180 ? x - 360 : x;
};

/** Opens a model file and waits until the page has settled (its search done). */
async function open(path) {
  const n = await h.cardsShown();
  await page.setInputFiles('#file-input', path);
  await h.waitForCard(n);
  assert.equal(await page.isVisible('#error'), false, await page.textContent('#error-text'));
}

test('the view deviation is shown beside the fidelity, per view in its tooltip', { timeout: GEN_TIMEOUT * 2 }, async () => {
  await page.goto(h.url);
  await h.waitForCard(0);
  const c = await summary();
  assert.equal(c.view.views.length, 2);
  const text = (await page.textContent('#stat-view')).trim();
  assert.match(text, /^\d+\.\d mm · silhouette \d+ %$/);
  assert.equal(text, `${c.view.meanMm.toFixed(1)} mm · silhouette ${Math.round(100 * c.view.iou)} %`);
  const title = await page.getAttribute('#stat-view', 'title');
  assert.match(title, /from the front: \d+\.\d mm, silhouette \d+\.\d %/);
  assert.match(title, /from 20° above: \d+\.\d mm/);
  assert.match((await h.stats()).deviation, /cells/, 'the fidelity stays');
});

test('stair.glb: its six steps are held by supports and say so; "Supports for steps" off lets them go', { timeout: GEN_TIMEOUT * 3 }, async () => {
  await open(STAIR);
  const held = () => page.evaluate(() => ({ held: window.__popup.card.held, view: window.__popup.card.view.meanMm, ok: window.__popup.card.report.ok }));
  let c = await held();
  assert.ok(c.ok);
  assert.equal(c.held.length, 1, JSON.stringify(c.held));
  assert.equal(c.held[0].steps, 6);
  assert.equal(await page.textContent('#stat-held'), `6 by ${c.held[0].supports} supports`);
  const withSupports = c.view;
  let n = await h.cardsShown();
  await page.uncheck('#supports');
  await h.waitForCard(n);
  c = await held();
  assert.ok(c.ok);
  assert.deepEqual(c.held, []);
  assert.equal(await page.textContent('#stat-held'), 'none');
  assert.ok(c.view > withSupports * 1.4, `without supports ${c.view} mm, with ${withSupports} mm`);
  n = await h.cardsShown();
  await page.check('#supports');
  await h.waitForCard(n);
  assert.equal((await held()).held.length, 1);
});

test('bridge.glb: its automatic openings are listed and outlined; closing one is an undoable edit', { timeout: GEN_TIMEOUT * 3 }, async () => {
  await open(BRIDGE);
  let c = await summary();
  assert.equal(c.ok, true);
  const k = c.openings.length;
  assert.ok(k >= 1, `the bridge has openings: ${k}`);
  assert.equal(await page.locator('#openings-list li').count(), k);
  assert.equal(await page.locator('#sheet2d .edit-layer rect.opening').count(), k, 'outlined on the sheet');
  assert.equal((await h.stats()).openings, String(k));
  assert.match(await page.textContent('#openings-list li'), /Opening 1/);
  // The outline is the opening's box.
  const rect = await page.evaluate(() => {
    const r = document.querySelector('#sheet2d .edit-layer rect.opening[data-opening="0"]');
    return ['x', 'y', 'width', 'height'].map((a) => Number(r.getAttribute(a)));
  });
  const [x0, y0, x1, y1] = c.openings[0].bboxMm;
  for (const [got, want] of [[rect[0], x0], [rect[1], y0], [rect[2], x1 - x0], [rect[3], y1 - y0]]) assert.ok(Math.abs(got - want) < 1e-3, `${got} vs ${want}`);
  // Hovering the list item marks its outline.
  await page.hover('#openings-list li[data-opening="0"] span');
  assert.equal(await page.locator('#sheet2d rect.opening.hl').count(), 1);

  // × keeps it closed: a new card with one opening fewer.
  const history = c.history;
  const anchor = c.openings[0].anchorMm;
  let n = await h.cardsShown();
  await page.click('#openings-list li[data-opening="0"] button.remove');
  await h.waitForCard(n);
  assert.equal(await page.isVisible('#error'), false, await page.textContent('#error-text'));
  c = await summary();
  assert.equal(c.ok, true);
  assert.equal(c.openings.length, k - 1, 'one opening fewer');
  assert.equal(c.edits.closedOpenings.length, 1);
  assert.ok(Math.hypot(c.edits.closedOpenings[0][0] - anchor[0], c.edits.closedOpenings[0][1] - anchor[1]) < 0.01, 'its anchor is kept');
  assert.deepEqual(c.options.edits.closedOpenings, c.edits.closedOpenings, 'in the options the card was made with');
  assert.equal(c.history.index, history.index + 1, 'a state of the history');
  assert.equal(await page.locator('#openings-list li').count(), k - 1);
  assert.match(await page.textContent('#edits-list'), /Closed opening 1/);

  // Saved in the project.
  const saved = JSON.parse((await h.download(() => page.click('#save-project'))).text);
  assert.equal(saved.options.openings, true);
  assert.deepEqual(saved.options.edits.closedOpenings, c.edits.closedOpenings);

  // Undo brings it back; redo closes it again; its × in the edits opens it again.
  n = await h.cardsShown();
  await page.click('#undo');
  await h.waitForCard(n);
  c = await summary();
  assert.equal(c.openings.length, k, 'undo: the opening is back');
  assert.equal(c.edits.closedOpenings.length, 0);
  assert.equal(await page.locator('#openings-list li').count(), k);
  n = await h.cardsShown();
  await page.click('#redo');
  await h.waitForCard(n);
  assert.equal((await summary()).openings.length, k - 1);
  n = await h.cardsShown();
  await page.click('#edits-list li[data-closed="0"] button.remove');
  await h.waitForCard(n);
  c = await summary();
  assert.equal(c.openings.length, k);
  assert.equal(c.edits.closedOpenings.length, 0);
});

test('"Automatic openings" off makes the card without them; on again brings them back', { timeout: GEN_TIMEOUT * 2 }, async () => {
  const k = (await summary()).openings.length;
  assert.equal(await page.isChecked('#openings'), true, 'on by default');
  let n = await h.cardsShown();
  await page.uncheck('#openings');
  await h.waitForCard(n);
  let c = await summary();
  assert.equal(c.options.openings, false);
  assert.equal(c.openings.length, 0);
  assert.equal(await page.isVisible('#openings-box'), false, 'no list');
  assert.equal(await page.locator('#sheet2d rect.opening').count(), 0);
  n = await h.cardsShown();
  await page.check('#openings');
  await h.waitForCard(n);
  c = await summary();
  assert.equal(c.options.openings, true);
  assert.equal(c.openings.length, k);
});

test('after a model is opened, placement thumbnails appear; a click applies one, undoably', { timeout: GEN_TIMEOUT * 2 }, async () => {
  let c = await summary();
  assert.equal(c.placement.status, 'done');
  const thumbs = page.locator('#placement-list .candidate');
  const count = await thumbs.count();
  assert.ok(count >= 2 && count <= 5, `${count} thumbnails`);
  assert.equal(count, Math.min(5, c.placement.candidates.length));
  // Each shows its layout (an SVG from a blob URL) and a label.
  const imgs = await page.evaluate(() => [...document.querySelectorAll('#placement-list .candidate img')].map((i) => ({ src: i.src, ok: i.complete && i.naturalWidth > 0 })));
  for (const i of imgs) assert.match(i.src, /^blob:/);
  await page.waitForFunction(() => [...document.querySelectorAll('#placement-list .candidate img')].every((i) => i.complete && i.naturalWidth > 0), null, { timeout: 10_000 });
  assert.match(await thumbs.nth(0).textContent(), /^Best · -?\d+° · backdrop \d\.\d\d · ground \d\.\d\d · \d+\.\d mm$/);
  // The best was applied by itself when the bridge was opened: it is the placement on screen.
  const best = c.placement.candidates[0];
  assert.equal(await thumbs.nth(0).getAttribute('aria-pressed'), 'true');
  const now = await placementControls();
  assert.equal(now.rotate, deg(best.rotateDeg));
  assert.equal(now.backdrop, best.backdrop);
  assert.equal(now.ground, best.ground);

  // Another rotation or backdrop.
  const j = c.placement.candidates.findIndex((x, i) => i > 0 && i < count && (deg(x.rotateDeg) !== now.rotate || x.backdrop !== now.backdrop));
  assert.ok(j > 0, 'a thumbnail with another rotation or backdrop');
  const pick = c.placement.candidates[j];
  const history = c.history;
  const n = await h.cardsShown();
  await thumbs.nth(j).click();
  await h.waitForCard(n);
  assert.equal(await page.isVisible('#error'), false, await page.textContent('#error-text'));
  const after = await placementControls();
  assert.equal(after.rotate, deg(pick.rotateDeg));
  assert.equal(after.backdrop, pick.backdrop);
  assert.equal(after.ground, pick.ground);
  assert.equal(await page.textContent('#rotate-out'), `${deg(pick.rotateDeg)}°`);
  c = await summary();
  assert.equal(c.ok, true);
  assert.equal(deg(c.options.rotateDeg), deg(pick.rotateDeg));
  assert.equal(c.options.backdrop, pick.backdrop);
  assert.equal(c.history.index, history.index + 1);
  assert.equal(await thumbs.nth(j).getAttribute('aria-pressed'), 'true');
  assert.equal(await thumbs.nth(0).getAttribute('aria-pressed'), 'false');
  assert.equal(await page.locator('#placement-list .candidate').count(), count, 'the thumbnails stay');

  // Undo: the best placement again.
  const m = await h.cardsShown();
  await page.click('#undo');
  await h.waitForCard(m);
  assert.deepEqual(await placementControls(), now);
});

test('house-z.glb: the up axis is detected as Z and the best placement applied by itself', { timeout: GEN_TIMEOUT * 2 }, async () => {
  const before = (await summary()).history;
  await open(HOUSE_Z);
  const c = await summary();
  assert.equal(c.placement.detectedUp, 'z');
  assert.equal(c.options.upAxis, 'z', 'the card is made Z-up');
  assert.equal(await page.inputValue('#up-axis'), 'auto');
  assert.equal((await page.textContent('#up-axis option[value="auto"]')).trim(), 'auto (detected: z)');
  // The first card is made Z-up already (the axis detected before it); the best placement
  // follows as a second state if it is another.
  const states = c.history.index - before.index;
  assert.ok(states === 1 || states === 2, `${states} states`);
  if (states === 2) {
    const n = await h.cardsShown();
    await page.click('#undo');
    await h.waitForCard(n);
    const first = (await summary()).options;
    assert.equal(first.upAxis, 'z', 'undo: the first card, read Z-up as detected');
    assert.deepEqual([first.rotateDeg, first.ground, first.backdrop], [0, 0, 0], 'the plain placement');
    const m = await h.cardsShown();
    await page.click('#redo');
    await h.waitForCard(m);
    assert.equal((await summary()).options.upAxis, 'z');
  }
});

/**
 * Arms `action` to run in the page the moment a placement search starts: 'rotate' (the
 * rotation slider to 20°), 'drop' (a model file dropped on the page) or 'stop' (the Stop
 * button). Resolves once armed; `acted()` resolves when it ran.
 */
async function whenSearching(action, file) {
  const b64 = file ? readFileSync(file).toString('base64') : null;
  const name = file ? basename(file) : null;
  await page.evaluate(([action, b64, name]) => {
    window.__acted = new Promise((resolve) => {
      const act = () => {
        if (action === 'rotate') {
          const r = document.getElementById('rotate');
          r.value = '20';
          r.dispatchEvent(new Event('input', { bubbles: true }));
        } else if (action === 'drop') {
          const t = new DataTransfer();
          t.items.add(new File([Uint8Array.from(atob(b64), (c) => c.charCodeAt(0))], name));
          document.querySelector('main').dispatchEvent(new DragEvent('drop', { dataTransfer: t, bubbles: true, cancelable: true }));
        } else if (action === 'stop') {
          document.getElementById('placement-stop').click();
        }
        resolve(true);
      };
      const mo = new MutationObserver(() => {
        if (document.body.dataset.placement === 'searching') {
          mo.disconnect();
          act();
        }
      });
      mo.observe(document.body, { attributes: true, attributeFilter: ['data-placement'] });
    });
  }, [action, b64, name]);
}
const acted = () => page.evaluate(() => window.__acted);

test('a placement changed by hand is not overridden; a new model or Stop stops the search, and cards still come', { timeout: GEN_TIMEOUT * 3 }, async () => {
  // The user moves the model while its search runs: the card comes first, the search runs
  // again after it, and the best is not applied over the user's placement.
  let n = await h.cardsShown();
  await whenSearching('rotate');
  await page.setInputFiles('#file-input', COLONNADE);
  await acted();
  await h.waitForCard(n + 1);
  let c = await summary();
  assert.equal((await page.textContent('#model-name')).trim(), 'colonnade.glb');
  assert.equal(c.placement.status, 'done', 'the search ran again after the card');
  assert.equal(c.options.rotateDeg, 20, 'the user\'s placement is not overridden by the best');
  assert.equal(await page.inputValue('#rotate'), '20');
  assert.equal(await h.cardsShown(), n + 2, 'the first card and the user\'s, no other');
  assert.ok(await page.locator('#placement-list .candidate').count() >= 2);
  assert.equal(await page.locator('#placement-list .candidate[aria-pressed="true"]').count(), 0, 'none is on screen');

  // A new model while the search runs: that search is dropped, the new model's is made.
  n = await h.cardsShown();
  await whenSearching('drop', HOUSE_Z);
  await page.setInputFiles('#file-input', BRIDGE);
  await acted();
  await page.waitForFunction(() => document.getElementById('model-name').textContent.trim() === 'house-z.glb', null, { timeout: GEN_TIMEOUT });
  await h.waitForCard(n + 1);
  c = await summary();
  assert.equal(c.placement.status, 'done');
  assert.equal(c.placement.detectedUp, 'z');
  assert.equal(c.options.upAxis, 'z');
  assert.equal(await page.isVisible('#error'), false, await page.textContent('#error-text'));

  // Stop: the search ends, the card stays, and a setting change still makes a card.
  n = await h.cardsShown();
  await whenSearching('stop');
  await page.setInputFiles('#file-input', BRIDGE);
  await acted();
  await h.waitForCard(n);
  assert.equal(await h.cardsShown(), n + 1, 'the first card only');
  assert.equal((await summary()).placement.status, 'stopped');
  assert.match(await page.textContent('#placement-status'), /stopped/);
  assert.equal(await page.isVisible('#placement-retry'), true);
  assert.equal(await page.isVisible('#placement-stop'), false);
  assert.equal(await page.locator('#placement-list .candidate').count(), 0);
  assert.equal((await page.textContent('#model-name')).trim(), 'bridge.glb');
  assert.equal(await page.isVisible('#error'), false);
  n = await h.cardsShown();
  await page.locator('#resolution').fill('96');
  await h.waitForCard(n);
  assert.equal((await summary()).placement.status, 'stopped', 'a stopped search stays stopped');
  assert.equal(await h.cardsShown(), n + 1);
  // Search again: the thumbnails, and the best on screen (the user has not placed the bridge).
  await page.click('#placement-retry');
  await h.idle();
  c = await summary();
  assert.equal(c.placement.status, 'done');
  assert.ok(await page.locator('#placement-list .candidate').count() >= 2);
  const best = c.placement.candidates[0];
  assert.equal(deg(c.options.rotateDeg), deg(best.rotateDeg));
  assert.equal(c.options.backdrop, best.backdrop);
  assert.equal(await page.getAttribute('#placement-list .candidate[data-candidate="0"]', 'aria-pressed'), 'true');
});

test('"Made for": a preset sets resolution, minimum feature and fold budget; the cost is shown', { timeout: GEN_TIMEOUT * 3 }, async () => {
  let n = await h.cardsShown();
  await page.selectOption('#preset', 'hand');
  await h.waitForCard(n);
  assert.equal(await page.inputValue('#resolution'), '128');
  assert.equal(await page.inputValue('#min-feature'), '2');
  assert.equal(await page.inputValue('#max-folds'), '150');
  assert.equal(await page.inputValue('#relief'), '1.5');
  assert.equal(await page.isChecked('#strict-feature'), true);
  assert.equal(await page.isChecked('#straight-cuts'), true);
  const card = await page.evaluate(() => {
    const c = window.__popup.card;
    return { folds: c.stats.folds, budget: c.budget, cost: c.cost, ok: c.report.ok, maxFolds: c.options.maxFolds, options: c.options };
  });
  // The page's preset is the generator's (`presetOptions`), field by field.
  // (The generator module runs in the worker; here it is started once more, for this look.)
  const generator = await page.evaluate(async () => {
    const m = await import('./web/pkg/popup.js');
    await m.default();
    return m.presetOptions('hand');
  });
  for (const k of ['resolution', 'minFeatureMm', 'reliefMm', 'minIslandMm2', 'strictFeature', 'straightCuts', 'maxFolds']) {
    assert.deepEqual(card.options[k], generator[k], k);
  }
  assert.ok(card.ok);
  assert.equal(card.maxFolds, 150);
  assert.ok(card.folds <= 150, `${card.folds} folds`);
  assert.ok(card.budget && card.budget.met, JSON.stringify(card.budget));
  assert.ok(card.cost.cutLengthMm > 0 && card.cost.handMinutes > 0, JSON.stringify(card.cost));
  const stats = await h.stats();
  assert.match(stats.hand, /^about \d+ min$/);
  assert.match(stats.cutting, /m, \d+ corners · narrowest [\d.]+ mm$/);
  // A value changed by hand makes the preset "custom"; the laser has no budget.
  n = await h.cardsShown();
  await page.fill('#min-feature', '1.5');
  await page.press('#min-feature', 'Enter');
  await h.waitForCard(n);
  assert.equal(await page.inputValue('#preset'), 'custom');
  n = await h.cardsShown();
  await page.selectOption('#preset', 'laser');
  await h.waitForCard(n);
  assert.equal(await page.inputValue('#max-folds'), '');
  assert.equal(await page.evaluate(() => window.__popup.card.budget), null);
  assert.equal(await page.isChecked('#straight-cuts'), false, 'the laser smooths the cut lines');
  assert.equal(await page.evaluate(() => window.__popup.card.options.straightCuts), false);
  n = await h.cardsShown();
  await page.selectOption('#preset', 'cutter');
  await h.waitForCard(n);
  assert.equal(await page.isChecked('#straight-cuts'), true);
  // The checkbox by hand: a new card with the cut lines smoothed, and the preset "custom".
  n = await h.cardsShown();
  await page.uncheck('#straight-cuts');
  await h.waitForCard(n);
  assert.equal(await page.inputValue('#preset'), 'custom');
  assert.equal(await page.evaluate(() => window.__popup.card.options.straightCuts), false);
  // The grid on the model's planes: a new card, verified, drawn otherwise; off again, the
  // card before it.
  const plain = await page.evaluate(() => window.__popup.card.svg.print);
  n = await h.cardsShown();
  await page.check('#fit-grid');
  await h.waitForCard(n);
  const fitted = await page.evaluate(() => ({ on: window.__popup.card.options.fitGrid, ok: window.__popup.card.report.ok, svg: window.__popup.card.svg.print }));
  assert.equal(fitted.on, true);
  assert.equal(fitted.ok, true, 'the verifier passes the fitted card');
  assert.notEqual(fitted.svg, plain, 'the grid laid on the planes draws another card');
  n = await h.cardsShown();
  await page.uncheck('#fit-grid');
  await h.waitForCard(n);
  assert.equal(await page.evaluate(() => window.__popup.card.svg.print), plain);
});

test('a new model starts fresh (the plain placement, its up axis detected, the settings kept), with one progress bar per card', { timeout: GEN_TIMEOUT * 3 }, async () => {
  // The previous model turned by hand, the hand preset with a tight fold budget.
  let n = await h.cardsShown();
  await page.selectOption('#preset', 'hand');
  await h.waitForCard(n);
  n = await h.cardsShown();
  await page.fill('#max-folds', '15');
  await page.press('#max-folds', 'Enter');
  await h.waitForCard(n);
  n = await h.cardsShown();
  await page.evaluate(() => {
    const r = document.getElementById('rotate');
    r.value = '30';
    r.dispatchEvent(new Event('input', { bubbles: true }));
  });
  await h.waitForCard(n);
  assert.equal((await summary()).options.rotateDeg, 30);
  // Every card's options as it is shown, and the progress bar's stage and value as they change.
  await page.evaluate(() => {
    const w = /** @type {any} */ (window);
    w.__cards = [];
    w.__bar = [];
    new MutationObserver(() => w.__cards.push({ options: { ...w.__popup.options }, budget: w.__popup.card.budget }))
      .observe(document.body, { attributes: true, attributeFilter: ['data-cards'] });
    const note = () => w.__bar.push({ busy: !document.getElementById('busy').hidden, stage: document.getElementById('progress-stage').textContent, value: document.getElementById('progress').value });
    new MutationObserver(note).observe(document.getElementById('busy'), { attributes: true, attributeFilter: ['hidden'] });
    new MutationObserver(note).observe(document.getElementById('progress-stage'), { childList: true, characterData: true, subtree: true });
    new MutationObserver(note).observe(document.getElementById('progress'), { attributes: true });
  });
  await open(HOUSE_Z);
  const { cards, bar } = await page.evaluate(() => ({ cards: window.__cards, bar: window.__bar }));
  assert.ok(cards.length >= 1, 'a card');
  const first = cards[0].options;
  assert.deepEqual([first.rotateDeg, first.ground, first.backdrop], [0, 0, 0], 'the plain placement, not the previous model\'s');
  assert.equal(first.upAxis, 'z', 'the up axis detected for the first card');
  assert.deepEqual([first.resolution, first.minFeatureMm, first.maxFolds], [128, 2, 15], 'the settings as the user set them');
  assert.ok(cards[0].budget.tries > 1, `the fold budget took several tries: ${JSON.stringify(cards[0].budget)}`);
  // One bar per card: within each time the bar is up, its value never goes back and "Done"
  // comes at most once, last.
  const runs = [];
  for (const e of bar) {
    if (e.busy && (runs.length === 0 || runs[runs.length - 1].ended)) runs.push({ events: [], ended: false });
    const run = runs[runs.length - 1];
    if (!run) continue;
    if (!e.busy) run.ended = true;
    else run.events.push(e);
  }
  assert.ok(runs.length >= 1, 'the bar was shown');
  for (const run of runs) {
    const values = run.events.map((e) => e.value);
    for (let k = 1; k < values.length; k++) assert.ok(values[k] >= values[k - 1], `the bar went back: ${JSON.stringify(run.events)}`);
    // (each change is seen by two observers, the stage's and the value's: count arrivals at "Done")
    const done = run.events.map((e, k) => (e.stage === 'Done' && (k === 0 || run.events[k - 1].stage !== 'Done') ? k : -1)).filter((k) => k >= 0);
    assert.ok(done.length <= 1, `"Done" ${done.length} times: ${JSON.stringify(run.events)}`);
    if (done.length) assert.ok(run.events.slice(done[0]).every((e) => e.stage === 'Done'), `a stage after "Done": ${JSON.stringify(run.events)}`);
  }
  // The fold budget's stage was shown in the first run.
  assert.ok(runs[0].events.some((e) => e.stage === 'Fold budget'), JSON.stringify(runs[0].events));
});

/** The single-instance search of building-small-c (the test below), for the one after it. */
let onePick;

test('the placement search on the pool of workers picks what one worker picks, with one progress bar', { timeout: GEN_TIMEOUT * 3 }, async () => {
  const model = join(ROOT, 'tests/models/building-small-c.glb');
  await page.evaluate(() => {
    const w = /** @type {any} */ (window);
    w.__cards = [];
    w.__searchBar = [];
    new MutationObserver(() => w.__cards.push({ options: { ...w.__popup.options } }))
      .observe(document.body, { attributes: true, attributeFilter: ['data-cards'] });
    const note = () => w.__searchBar.push({
      shown: !document.getElementById('placement-progress-wrap').hidden,
      stage: document.getElementById('placement-stage').textContent,
      value: document.getElementById('placement-progress').value,
    });
    for (const id of ['placement-progress-wrap', 'placement-progress']) new MutationObserver(note).observe(document.getElementById(id), { attributes: true });
    new MutationObserver(note).observe(document.getElementById('placement-stage'), { childList: true, characterData: true, subtree: true });
  });
  await open(model);
  const { cards, bar, placement, shown, workers } = await page.evaluate(() => ({
    cards: window.__cards,
    bar: window.__searchBar,
    placement: window.__popup.placement,
    shown: window.__popup.options,
    workers: window.__popup.placement.workers,
  }));
  assert.equal(placement.status, 'done');
  assert.ok(workers >= 2, `the search ran on ${workers} workers`);
  // The same search in one instance of the module (searchPlacement, on this thread) with the
  // first card's options.
  const options = { ...cards[0].options };
  delete options.edits;
  const bytes = [...readFileSync(model)];
  const one = await page.evaluate(async ({ bytes, options }) => {
    const m = await import('/web/pkg/popup.js');
    await m.default({ module_or_path: '/web/pkg/popup_bg.wasm' });
    const s = m.searchPlacement([{ name: 'building-small-c.glb', bytes: new Uint8Array(bytes) }], options);
    return { upAxis: s.upAxis, tried: s.tried, walls: s.walls, candidates: s.candidates.map(({ svg, ...rest }) => ({ ...rest, svg: svg.length > 0 })) };
  }, { bytes, options });
  const pool = placement.search;
  onePick = one;
  assert.equal(pool.tried, one.tried);
  assert.deepEqual(pool.walls, one.walls);
  assert.deepEqual(pool.candidates.map(({ svg, ...rest }) => ({ ...rest, svg: svg.length > 0 })), one.candidates, 'the same candidates, figure for figure');
  // The searched card on screen: the best placement, at the full resolution.
  const best = one.candidates[0];
  assert.deepEqual([deg(shown.rotateDeg), shown.ground, shown.backdrop, shown.upAxis], [deg(best.rotateDeg), best.ground, best.backdrop, best.upAxis]);
  assert.equal(best.resolution, shown.resolution);
  // One bar for the whole search: shown once, its value never going back, through both rounds.
  const shows = bar.filter((e, k) => e.shown && (k === 0 || !bar[k - 1].shown)).length;
  assert.equal(shows, 1, `the search's bar came ${shows} times: ${JSON.stringify(bar)}`);
  const values = bar.filter((e) => e.shown).map((e) => e.value);
  for (let k = 1; k < values.length; k++) assert.ok(values[k] >= values[k - 1], `the bar went back: ${JSON.stringify(bar)}`);
  const stages = bar.map((e) => e.stage);
  assert.ok(stages.some((x) => /^Placement: rotations/.test(x)) && stages.some((x) => /^Placement: depths/.test(x)), JSON.stringify(stages));
  assert.equal(await page.isVisible('#placement-progress-wrap'), false, 'the bar goes when the search is done');
});

test('a search worker that stops in the middle of a try is replaced and the try grown again: the same answer, the card kept', { timeout: GEN_TIMEOUT * 3 }, async () => {
  assert.ok(onePick, 'the test before ran');
  const before = await page.evaluate(() => window.__popup.card.stats.folds);
  // The moment a worker of the pool grows a try, it stops (as a trap or a crash shows itself).
  await page.evaluate(() => {
    const w = /** @type {any} */ (window);
    w.__crashed = null;
    const pool = w.__popup.searchPool;
    const started = pool.started;
    const tick = () => {
      const victim = pool.workers.find((x) => x.call?.type === 'grow');
      if (!victim) {
        setTimeout(tick, 2);
        return;
      }
      w.__crashed = { started };
      victim.worker.dispatchEvent(new ErrorEvent('error', { message: 'stopped by the test' }));
    };
    const mo = new MutationObserver(() => {
      if (document.body.dataset.placement === 'searching') {
        mo.disconnect();
        tick();
      }
    });
    mo.observe(document.body, { attributes: true, attributeFilter: ['data-placement'] });
  });
  await open(join(ROOT, 'tests/models/building-small-c.glb'));
  const { crashed, started, placement, folds } = await page.evaluate(() => ({
    crashed: window.__crashed,
    started: window.__popup.searchPool.started,
    placement: window.__popup.placement,
    folds: window.__popup.card.stats.folds,
  }));
  assert.ok(crashed, 'a worker was stopped in a try');
  assert.ok(started > crashed.started, 'a fresh worker took its place');
  assert.equal(placement.status, 'done');
  assert.deepEqual(placement.search.candidates.map(({ svg, ...rest }) => ({ ...rest, svg: svg.length > 0 })), onePick.candidates, 'the same answer');
  assert.equal(folds, before, 'the searched card is the one before');
  assert.equal(await page.isVisible('#error'), false);
});

test('no console errors, and no request outside the page\'s own origin', () => {
  assert.deepEqual(h.consoleErrors, []);
  assert.deepEqual(h.foreignRequests, []);
});
