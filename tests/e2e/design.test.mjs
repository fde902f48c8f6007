// The page's design controls: a message typed in the settings is drawn on the card as letter
// outlines (no live text), at the free edge or near the fold as asked; a character the font lacks is refused by name and
// the previous card stays; "Roof steps" makes a new card with the step asked.
//
//   cd tests && node --test e2e/design.test.mjs

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { launch, GEN_TIMEOUT } from './harness.mjs';

let h;
let page;

before(async () => {
  h = await launch();
  page = h.page;
  await page.goto(h.url);
  await h.waitForCard(0); // the sample temple, then its searched card
});

after(async () => {
  await h?.close();
});

/** Sets a field and waits for the card it makes. */
async function set(id, value) {
  const n = await h.cardsShown();
  await page.fill(`#${id}`, value);
  await page.dispatchEvent(`#${id}`, 'change');
  await h.waitForCard(n);
}

const card = () =>
  page.evaluate(() => {
    const c = window.__popup.card;
    return { ok: c.report.ok, message: c.message, stepMm: c.options.stepMm };
  });

test('a message typed in the settings is drawn on the ground as outlines, and verified', { timeout: GEN_TIMEOUT * 2 }, async () => {
  await set('message', 'Happy Birthday\nAnna');
  const c = await card();
  assert.ok(c.ok, 'the verifier passes the card with its message');
  assert.ok(c.message, 'the card says where its message went');
  assert.equal(c.message.on, 'ground');
  assert.equal(c.message.letters, 'HappyBirthdayAnna'.length);
  // On the ground, in the sheet's lower half (SVG y down: larger than the central fold).
  const [, y0, , y1] = c.message.boundsMm;
  // Layout row s = 0, the central fold, is at the frame's origin (DESIGN §1).
  const fold = await page.evaluate(() => window.__popup.card.frame.originMm[1]);
  assert.ok(Math.min(y0, y1) > fold, `the message (${y0}–${y1} mm) lies below the fold (${fold} mm)`);
  // The sheet shown: the letters are paths, no <text> holds them.
  const shown = await page.evaluate(() => {
    const svg = document.querySelector('#sheet2d svg.sheet-svg');
    return { texts: [...svg.querySelectorAll('text')].map((t) => t.textContent), message: svg.querySelectorAll('#message path').length };
  });
  assert.ok(!shown.texts.some((t) => /Happy|Anna/.test(t)), `no live text: ${shown.texts}`);
  assert.ok(shown.message > 0, 'the message is drawn on the sheet as paths');
});

/** Sets a slider (input and change, as a drag ends) and waits for the card it makes. */
async function slide(id, value) {
  const n = await h.cardsShown();
  await page.evaluate(
    ([id, value]) => {
      const el = /** @type {HTMLInputElement} */ (document.getElementById(id));
      el.value = String(value);
      el.dispatchEvent(new Event('input', { bubbles: true }));
      el.dispatchEvent(new Event('change', { bubbles: true }));
    },
    [id, value],
  );
  await h.waitForCard(n);
}

test('"Near the fold" puts the message further from the free edge than "At the free edge"', { timeout: GEN_TIMEOUT * 3 }, async () => {
  // The searched temple stands on its stylobate out to the ground's free edge, so no flat
  // ground is clear near the fold (the page says so, and keeps the card). With its foot cut at
  // 15 % of its height, the ground in front of it is clear.
  await slide('ground', 0.15);
  const edge = (await card()).message;
  const n = await h.cardsShown();
  await page.selectOption('#message-position', 'fold');
  await h.waitForCard(n);
  const fold = await card();
  assert.ok(fold.ok && fold.message, 'a verified card with its message');
  assert.ok(fold.message.fromEdgeMm > edge.fromEdgeMm + 5, `fold ${fold.message.fromEdgeMm} mm, edge ${edge.fromEdgeMm} mm from the free edge`);
  const m = await h.cardsShown();
  await page.selectOption('#message-position', 'edge');
  await h.waitForCard(m);
  assert.equal((await card()).message.fromEdgeMm, edge.fromEdgeMm, 'back at the edge');
});

test('a character the font lacks is refused by name, and the previous card stays', { timeout: GEN_TIMEOUT }, async () => {
  const before = await h.stats();
  const n = await h.cardsShown();
  await page.fill('#message', 'Ωmega');
  await page.dispatchEvent('#message', 'change');
  await page.waitForSelector('#error:not([hidden])', { timeout: GEN_TIMEOUT });
  const text = (await page.textContent('#error-text')).trim();
  assert.match(text, /U\+03A9/, text);
  assert.equal(await h.cardsShown(), n, 'no new card');
  assert.deepEqual(await h.stats(), before, 'the previous card is still shown');
  await page.click('#error-close');
  await set('message', '');
  assert.equal((await card()).message, null, 'no message, none drawn');
});

test('"Roof steps" makes a new card with the step asked, and 0 turns it off', { timeout: GEN_TIMEOUT * 2 }, async () => {
  await set('step', '5');
  const c = await card();
  assert.equal(c.stepMm, 5);
  assert.ok(c.ok);
  await set('step', '0');
  assert.equal((await card()).stepMm, 0);
});
