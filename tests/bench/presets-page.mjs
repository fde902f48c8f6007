// The page's whole answer per model and preset, in headless Chromium on the built page with its
// worker pool: for each model × preset, the time from the file picked (the Sample button for
// the built-in temple) to the searched card on screen (the card of the best placement, applied
// by itself; or the first card when it already is the best), as the page's own clock sees it.
// The preset is chosen first (its own run on the model before is not timed); "default" is the
// page's settings as it loads. Median of RUNS runs after one to warm up; prints a markdown
// table. A measurement, not a test. Run by scripts/bench.sh.
//
//   bash scripts/build-web.sh && node tests/bench/presets-page.mjs [--runs 3]
//     [--models building-small-c,building-small-b,grass-trees-tall,sample]
//     [--presets default,hand,cutter,laser] [--root WEB_ROOT] [--query search-workers=1]
//   (a model is tests/models/NAME.glb, a path to a .glb, or `sample`)

import { existsSync } from 'node:fs';
import { resolve } from 'node:path';
import { launch, MODELS } from '../e2e/harness.mjs';
import { watchCards } from './watch.mjs';

const args = process.argv.slice(2);
let runs = 3;
let models = ['building-small-c', 'building-small-b', 'grass-trees-tall', 'sample'];
let presets = ['default', 'hand', 'cutter', 'laser'];
let root;
let query = '';
for (let i = 0; i < args.length; i += 2) {
  if (args[i] === '--runs') runs = Number(args[i + 1]);
  else if (args[i] === '--models') models = args[i + 1].split(',');
  else if (args[i] === '--presets') presets = args[i + 1].split(',');
  else if (args[i] === '--root') root = resolve(args[i + 1]);
  else if (args[i] === '--query') query = `?${args[i + 1]}`;
  else throw new Error(`presets-page: unknown argument ${args[i]}`);
}
const fileOf = (name) => {
  if (name === 'sample') return null;
  const path = existsSync(name) ? resolve(name) : `${MODELS}/${name}.glb`;
  if (!existsSync(path)) throw new Error(`presets-page: no model ${name} (${path})`);
  return path;
};
const median = (a) => [...a].sort((x, y) => x - y)[Math.floor(a.length / 2)];

const h = await launch(root ? { root } : {});
const { page } = h;
const TIMEOUT = 300_000;
const idle = () =>
  page.waitForFunction(() => document.getElementById('busy').hidden && document.body.dataset.placement !== 'searching', null, { timeout: TIMEOUT });

/** Opens the model (picks its file, or clicks Sample) and times it to the searched card. */
async function once(file) {
  await idle();
  await watchCards(page);
  const n0 = await h.cardsShown();
  if (file) await page.setInputFiles('#file-input', file);
  else await page.click('#load-sample');
  await page.waitForFunction((n) => Number(document.body.dataset.cards ?? 0) > n, n0, { timeout: TIMEOUT });
  await idle();
  const t = await page.evaluate(() => /** @type {any} */ (window).__t);
  const folds = await page.evaluate(() => /** @type {any} */ (window).__popup.card.stats.folds);
  const first = t.cards.find((c) => c.n > n0);
  const last = t.cards[t.cards.length - 1];
  const answer = t.placement.find((e) => ['applied', 'done', 'failed'].includes(e.p));
  const end = !answer ? last.t : answer.p === 'applied' ? last.t : Math.max(first.t, answer.t);
  return { ms: end - t.picked, first: first.t - t.picked, folds, searched: Boolean(answer), failed: answer?.p === 'failed' };
}

const rows = [];
try {
  for (const name of models) {
    const file = fileOf(name);
    for (const preset of presets) {
      // A fresh page per row: the page's own settings, then the preset.
      await page.goto(`${h.url}${query}`);
      await page.waitForFunction(() => Number(document.body.dataset.cards ?? 0) >= 1, null, { timeout: TIMEOUT });
      await idle();
      if (preset !== 'default') {
        const n = await h.cardsShown();
        await page.selectOption('#preset', preset);
        await page.waitForFunction((k) => Number(document.body.dataset.cards ?? 0) > k, n, { timeout: TIMEOUT });
        await idle();
      }
      const got = [];
      for (let i = 0; i <= runs; i++) {
        const r = await once(file);
        if (i > 0) got.push(r);
      }
      const row = {
        model: name === 'sample' ? 'sample (temple)' : name,
        preset,
        ms: median(got.map((r) => r.ms)),
        first: median(got.map((r) => r.first)),
        folds: median(got.map((r) => r.folds)),
        n: got.length,
        note: got.some((r) => r.failed) ? 'search failed' : got.every((r) => r.searched) ? '' : 'no search',
      };
      rows.push(row);
      console.error(`${row.model} ${preset}: ${got.map((r) => r.ms.toFixed(0)).join(', ')} ms`);
    }
  }
} finally {
  const hc = await page.evaluate(() => navigator.hardwareConcurrency).catch(() => '?');
  await h.close();
  console.log(`hardwareConcurrency ${hc}${root ? `, page of ${root}` : ''}${query}; median of the runs after one to warm up`);
  console.log('');
  console.log('| model | preset | ms to the searched card | ms to the first card | folds | runs |');
  console.log('|---|---|---|---|---|---|');
  for (const r of rows) {
    console.log(`| ${r.model} | ${r.preset} | ${r.ms.toFixed(0)}${r.note ? ` (${r.note})` : ''} | ${r.first.toFixed(0)} | ${r.folds} | ${r.n} |`);
  }
}
