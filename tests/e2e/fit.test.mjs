// The page on a laptop screen (1280 × 800): nothing it shows is cut off or covered — the "Made
// for" select's options, the error banner beside the views, the placement thumbnails in the
// first screen, the download buttons — and what a fold budget reached is written out, not
// only in a tooltip.
//
//   cd tests && node --test e2e/fit.test.mjs

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { launch, ROOT, GEN_TIMEOUT } from './harness.mjs';

const VIEWPORT = { width: 1280, height: 800 };
const CORRUPT = join(ROOT, 'tests/fixtures/corrupt.glb');

let h;
let page;

before(async () => {
  h = await launch({ viewport: VIEWPORT });
  page = h.page;
  await page.goto(h.url);
  await h.waitForCard(0); // the sample, then the placement search and its best card
});

after(async () => {
  await h?.close();
});

/** The bounding boxes of the elements `selectors` names, in the page (CSS pixels). */
const rects = (selectors) =>
  page.evaluate((sel) => sel.map((s) => {
    const e = document.querySelector(s);
    const r = e.getBoundingClientRect();
    return { s, left: r.left, top: r.top, right: r.right, bottom: r.bottom };
  }), selectors);

const overlap = (a, b) => a.left < b.right && b.left < a.right && a.top < b.bottom && b.top < a.bottom;

test('the "Made for" select, and every other select of the settings, shows each option\'s text whole', async () => {
  const selects = await page.evaluate(() => {
    const probe = document.createElement('span');
    probe.style.whiteSpace = 'pre';
    probe.style.position = 'absolute';
    document.body.append(probe);
    const out = [...document.querySelectorAll('#controls select')].filter((sel) => sel.getClientRects().length > 0).map((sel) => {
      const cs = getComputedStyle(sel);
      // The room for the text: the box without its padding, borders and the drop-down arrow.
      const room = sel.clientWidth - parseFloat(cs.paddingLeft) - parseFloat(cs.paddingRight) - 20;
      probe.style.font = cs.font;
      const options = [...sel.options].map((o) => {
        probe.textContent = o.text;
        return { text: o.text, width: probe.getBoundingClientRect().width };
      });
      return { id: sel.id, room, options };
    });
    probe.remove();
    return out;
  });
  assert.ok(selects.some((s) => s.id === 'preset'), `the "Made for" select is among them: ${selects.map((s) => s.id)}`);
  const cut = selects.flatMap((s) => s.options.filter((o) => o.width > s.room).map((o) => `#${s.id}: "${o.text}" (${o.width.toFixed(0)} px in ${s.room.toFixed(0)} px)`));
  assert.deepEqual(cut, [], 'no option text is cut off');
  for (const s of selects) assert.ok(s.room > 20, `#${s.id} has room (${s.room} px)`);
  // What the shortened options no longer say is in their titles.
  const titles = await page.evaluate(() => [...document.getElementById('preset').options].filter((o) => o.value !== 'custom').map((o) => o.title));
  for (const t of titles) assert.match(t, /Min\. feature [\d.]+ mm/);
});

test('an error names the file once, and its banner covers neither view nor their controls', { timeout: GEN_TIMEOUT }, async () => {
  const n = await h.cardsShown();
  await page.setInputFiles('#file-input', CORRUPT);
  await page.waitForSelector('#error:not([hidden])', { timeout: GEN_TIMEOUT });
  const message = (await page.textContent('#error-text')).trim();
  assert.equal(message.split('corrupt.glb').length - 1, 1, `the file named once: ${message}`);
  const [banner, ...views] = await rects(['#error', '#view3d-wrap', '.view .view-controls', '#sheet2d', '.edit-tools']);
  assert.ok(banner.top >= 0 && banner.bottom <= VIEWPORT.height, `the banner is on screen: ${JSON.stringify(banner)}`);
  for (const v of views) assert.ok(!overlap(banner, v), `the banner ${JSON.stringify(banner)} does not cover ${v.s} ${JSON.stringify(v)}`);
  assert.equal(await h.cardsShown(), n, 'no new card');
  await page.click('#error-close');
  assert.equal(await page.isVisible('#error'), false);
});

test('at 1280 × 800 the placement thumbnails are all in the first screen, none clipped', async () => {
  await page.evaluate(() => window.scrollTo(0, 0));
  const box = await page.evaluate(() => {
    const list = document.getElementById('placement-list');
    const l = list.getBoundingClientRect();
    return {
      hidden: document.getElementById('placement').hidden,
      list: { left: l.left, right: l.right, scroll: list.scrollWidth, client: list.clientWidth },
      items: [...list.querySelectorAll('.candidate')].map((c) => {
        const r = c.getBoundingClientRect();
        const img = c.querySelector('img')?.getBoundingClientRect();
        return { left: r.left, right: r.right, top: r.top, bottom: r.bottom, img: img ? img.width : 0 };
      }),
    };
  });
  assert.equal(box.hidden, false, 'the placement panel is shown');
  assert.ok(box.items.length >= 5, `at least five placements (${box.items.length})`);
  assert.ok(box.list.scroll <= box.list.client + 1, `no sideways scrolling in the list: ${JSON.stringify(box.list)}`);
  for (const [k, c] of box.items.entries()) {
    assert.ok(c.left >= box.list.left - 0.5 && c.right <= box.list.right + 0.5, `thumbnail ${k + 1} is whole: ${JSON.stringify(c)} in ${JSON.stringify(box.list)}`);
    assert.ok(c.top >= 0 && c.bottom <= VIEWPORT.height, `thumbnail ${k + 1} is in the first screen: ${JSON.stringify(c)}`);
    assert.ok(c.img >= 80, `thumbnail ${k + 1} is big enough to see (${c.img} px)`);
  }
});

test('at 1280 × 800 every download button is whole inside the settings panel, its label on show', async () => {
  const box = await page.evaluate(() => {
    const row = document.querySelector('.row.downloads');
    const panel = row.parentElement.getBoundingClientRect();
    return {
      panel: { left: panel.left, right: panel.right },
      row: { scroll: row.scrollWidth, client: row.clientWidth },
      buttons: [...row.querySelectorAll('button')].map((b) => {
        const r = b.getBoundingClientRect();
        return { id: b.id, left: r.left, right: r.right, scroll: b.scrollWidth, client: b.clientWidth };
      }),
    };
  });
  assert.ok(box.buttons.length >= 8, `${box.buttons.length} download buttons`);
  assert.ok(box.row.scroll <= box.row.client + 1, `no download button past the row's end: ${JSON.stringify(box.row)}`);
  for (const b of box.buttons) {
    assert.ok(b.left >= box.panel.left - 0.5 && b.right <= box.panel.right + 0.5, `${b.id} is inside the panel: ${JSON.stringify(b)} in ${JSON.stringify(box.panel)}`);
    assert.ok(b.scroll <= b.client + 1, `${b.id}'s label is not cut off: ${JSON.stringify(b)}`);
  }
});

test('what a fold budget reached is written under its field, beside what was set', { timeout: GEN_TIMEOUT * 2 }, async () => {
  assert.equal(await page.isVisible('#budget-note'), false, 'no budget, no note');
  await page.fill('#min-feature', '1');
  await page.press('#min-feature', 'Enter');
  await h.idle();
  const n = await h.cardsShown();
  await page.fill('#max-folds', '8');
  await page.press('#max-folds', 'Enter');
  await h.waitForCard(n);
  assert.equal(await page.isVisible('#budget-note'), true, 'the note is shown');
  const note = (await page.textContent('#budget-note')).trim();
  const m = note.match(/min\. feature ([\d.]+) mm \(set: 1 mm\)/);
  assert.ok(m && Number(m[1]) > 1, `the note gives the widened minimum feature and the one set: ${note}`);
  assert.match(note, /\bof 8\b/);
  assert.equal(await page.inputValue('#min-feature'), '1', 'the field keeps what was set');
  const [noteBox, panel] = await rects(['#budget-note', '#controls']);
  assert.ok(noteBox.left >= panel.left && noteBox.right <= panel.right, 'the note is inside the settings panel');
  // No budget: the note goes.
  const k = await h.cardsShown();
  await page.fill('#max-folds', '');
  await page.press('#max-folds', 'Enter');
  await h.waitForCard(k);
  assert.equal(await page.isVisible('#budget-note'), false);
});

test('no console errors, and no request outside the page\'s own origin', () => {
  assert.deepEqual(h.consoleErrors, []);
  assert.deepEqual(h.foreignRequests, []);
});
