// The "roof steps" pictures of docs/gallery/steps/ (DESIGN §3.3.1): the eaves house of
// tests/fixtures/buildings/house.glb dropped on the page, as the page gives it (its one-cell
// roof stairs: house-plain-3d.png, house-plain-layout.png) and with "Roof steps" at 5 mm
// (house-steps-…), resolution 128 on A4, the folds and view deviation of each printed.
//
//   bash scripts/build-web.sh && UPDATE_DOCS=1 node tests/e2e/gallery-steps.mjs
//
// Not part of `npm test`. Without UPDATE_DOCS=1 the pictures go to tests/artifacts/.

import { mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { launch, ROOT, shootViews, sizeViews } from './harness.mjs';

const OUT = process.env.UPDATE_DOCS === '1' ? join(ROOT, 'docs/gallery/steps') : join(ROOT, 'tests/artifacts/gallery-steps');
const WIDTH = 420;

const h = await launch({ viewport: { width: 1800, height: 1200 } });
const { page } = h;
try {
  mkdirSync(OUT, { recursive: true });
  await page.goto(`${h.url}?backend=webgl2`);
  await h.waitForCard(0);
  await sizeViews(page, WIDTH);

  async function shoot(name) {
    await shootViews(h, OUT, name);
    return page.evaluate(() => {
      const c = window.__popup.card;
      return { view: c.view.meanMm.toFixed(2), folds: c.stats.folds, step: c.options.stepMm, ok: c.report.ok };
    });
  }

  const n = await h.cardsShown();
  await page.setInputFiles('#file-input', join(ROOT, 'tests/fixtures/buildings/house.glb'));
  await h.waitForCard(n);
  // The search's best replaces the first card once; wait for it to settle.
  await page.waitForTimeout(3000);
  const plain = await shoot('house-plain');
  const m = await h.cardsShown();
  await page.fill('#step', '5');
  await page.dispatchEvent('#step', 'change');
  await h.waitForCard(m);
  const steps = await shoot('house-steps');
  if (!plain.ok || !steps.ok) throw new Error('a card failed the verifier');
  if (steps.step !== 5) throw new Error(`the card was not made with 5 mm steps: ${steps.step}`);
  console.log(`plain: ${plain.folds} folds, view deviation ${plain.view} mm`);
  console.log(`5 mm roof steps: ${steps.folds} folds, view deviation ${steps.view} mm`);
  if (h.consoleErrors.length) {
    console.error(h.consoleErrors.join('\n'));
    process.exitCode = 1;
  }
} finally {
  await h.close();
}
