// The gallery of docs/gallery/: for the sample temple, every model in tests/models/*.glb
// dropped with its texture (tests/models/Textures/colormap.png: the card in the model's
// colours) and the temple in material colours (tests/fixtures/temple-colour.glb) (resolution
// 128, A4), the 3D view at 90° in its default view (NAME-3d.png) and the 2D layout
// (NAME-layout.png), each about 600 px wide, taken from the page with the WebGL2 backend.
//
//   bash scripts/build-web.sh && UPDATE_DOCS=1 node tests/e2e/gallery.mjs
//
// Not part of `npm test`. Without UPDATE_DOCS=1 the pictures go to tests/artifacts/gallery/.

import { mkdirSync, readdirSync, statSync } from 'node:fs';
import { basename, join } from 'node:path';
import { launch, MODELS, ROOT, shootViews, sizeViews } from './harness.mjs';

const OUT = process.env.UPDATE_DOCS === '1' ? join(ROOT, 'docs/gallery') : join(ROOT, 'tests/artifacts/gallery');
const WIDTH = 600;

const h = await launch({ viewport: { width: 1800, height: 1200 } });
const { page } = h;
try {
  mkdirSync(OUT, { recursive: true });
  await page.goto(`${h.url}?backend=webgl2`);
  await h.waitForCard(0);
  await page.waitForFunction(() => document.getElementById('backend').textContent === 'WebGL2', null, { timeout: 30_000 });

  await sizeViews(page, WIDTH);

  const models = readdirSync(MODELS)
    .filter((f) => f.toLowerCase().endsWith('.glb'))
    .sort();
  const shots = [];

  async function shoot(name) {
    await shootViews(h, OUT, name, { reset: false });
    const p3 = join(OUT, `${name}-3d.png`);
    const p2 = join(OUT, `${name}-layout.png`);
    const stats = await page.evaluate(() => {
      const c = window.__popup.card;
      return `${c.stats.patches} patches, verifier ${c.report.ok ? 'pass' : 'FAIL'}`;
    });
    shots.push(`${name}: ${stats}; ${basename(p3)} ${(statSync(p3).size / 1024).toFixed(0)} KiB, ${basename(p2)} ${(statSync(p2).size / 1024).toFixed(0)} KiB`);
  }

  // The sample, as the page opens on it (resolution 128 is the default).
  if ((await page.inputValue('#resolution')) !== '128') throw new Error('the page did not open at resolution 128');
  await page.click('#reset-view');
  await shoot('temple');

  const inputs = models.map((f) => [f, [join(MODELS, f), join(MODELS, 'Textures/colormap.png')]]);
  inputs.push(['temple-colour.glb', [join(ROOT, 'tests/fixtures/temple-colour.glb')]]);
  for (const [file, paths] of inputs) {
    const n = await h.cardsShown();
    await page.setInputFiles('#file-input', paths);
    await h.waitForCard(n);
    const err = await page.isVisible('#error');
    if (err) throw new Error(`${file}: ${await page.textContent('#error-text')}`);
    // A new model gets the default view; the opening stays at 90°.
    if ((await page.inputValue('#angle')) !== '90') throw new Error('the card is not at 90°');
    await shoot(file.replace(/\.glb$/i, ''));
  }
  for (const s of shots) console.log(s);
  console.log(`wrote ${shots.length * 2} pictures to ${OUT}`);
  if (h.consoleErrors.length) {
    console.error(h.consoleErrors.join('\n'));
    process.exitCode = 1;
  }
} finally {
  await h.close();
}
