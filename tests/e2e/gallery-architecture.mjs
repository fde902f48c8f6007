// The "before / after" gallery of the hard buildings (docs/gallery/architecture/): for each
// procedural building of tests/fixtures/buildings/, the card as the method gave it before
// automatic openings, supports and the placement search (placement at the model's foot and
// back, up Y, no openings, no supports: NAME-before-3d.png, NAME-before-layout.png) and as the page now gives it by
// itself (NAME-after-…), at resolution 128 on A4, with the view deviation of each printed.
//
//   bash scripts/build-web.sh && UPDATE_DOCS=1 node tests/e2e/gallery-architecture.mjs
//
// Not part of `npm test`. Without UPDATE_DOCS=1 the pictures go to tests/artifacts/.

import { mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { launch, ROOT, shootViews, sizeViews } from './harness.mjs';

const OUT =
  process.env.UPDATE_DOCS === '1' ? join(ROOT, 'docs/gallery/architecture') : join(ROOT, 'tests/artifacts/gallery-architecture');
const WIDTH = 420;
const BUILDINGS = ['colonnade', 'bridge', 'house', 'stair', 'pyramid', 'house-z'];

const h = await launch({ viewport: { width: 1800, height: 1200 } });
const { page } = h;
const rows = [];
try {
  mkdirSync(OUT, { recursive: true });
  await page.goto(`${h.url}?backend=webgl2`);
  await h.waitForCard(0);
  await sizeViews(page, WIDTH);

  /** Sets a control and lets the page regenerate. */
  async function set(id, value) {
    const n = await h.cardsShown();
    const changed = await page.evaluate(
      ([id, value]) => {
        const el = /** @type {HTMLInputElement} */ (document.getElementById(id));
        const now = el.type === 'checkbox' ? el.checked : el.value;
        if (String(now) === String(value)) return false;
        if (el.type === 'checkbox') el.checked = Boolean(value);
        else el.value = String(value);
        el.dispatchEvent(new Event('input', { bubbles: true }));
        el.dispatchEvent(new Event('change', { bubbles: true }));
        return true;
      },
      [id, value],
    );
    if (changed) await h.waitForCard(n);
  }

  async function shoot(name) {
    await shootViews(h, OUT, name);
    return page.evaluate(() => {
      const c = window.__popup.card;
      const o = c.options;
      return {
        view: c.view.meanMm.toFixed(2),
        iou: c.view.iou.toFixed(3),
        e: c.fidelity.error.toFixed(0),
        folds: c.stats.folds,
        openings: c.openings.length,
        placement: `up ${o.upAxis}, ${o.rotateDeg}°, backdrop ${o.backdrop}, ground ${o.ground}`,
        ok: c.report.ok,
      };
    });
  }

  for (const b of BUILDINGS) {
    // After: the page as it is, the file dropped, the search's best applied by itself.
    const n = await h.cardsShown();
    await page.setInputFiles('#file-input', join(ROOT, 'tests/fixtures/buildings', `${b}.glb`));
    await h.waitForCard(n);
    const after = await shoot(`${b}-after`);
    // Before: the plain placement, up Y, no openings, no supports.
    await set('openings', false);
    await set('supports', false);
    await set('up-axis', 'y');
    for (const id of ['rotate', 'ground', 'backdrop']) await set(id, 0);
    const before = await shoot(`${b}-before`);
    await set('openings', true);
    await set('supports', true);
    await set('up-axis', 'auto');
    if (!before.ok || !after.ok) throw new Error(`${b}: a card failed the verifier`);
    rows.push({ b, before, after });
  }
  console.log('| building | before: view deviation (IoU), E, folds | after | after: placement, openings |');
  console.log('| --- | --- | --- | --- |');
  for (const { b, before: x, after: y } of rows) {
    console.log(
      `| ${b} | ${x.view} mm (${x.iou}), E ${x.e}, ${x.folds} folds | ${y.view} mm (${y.iou}), E ${y.e}, ${y.folds} folds | ${y.placement}, ${y.openings} openings |`,
    );
  }
  if (h.consoleErrors.length) {
    console.error(h.consoleErrors.join('\n'));
    process.exitCode = 1;
  }
} finally {
  await h.close();
}
