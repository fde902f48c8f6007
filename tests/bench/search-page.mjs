// The page's whole answer for a newly opened model, in headless Chromium: from the file picked
// to the first card, to the placement search's answer, and to the searched card on screen (the
// card of the best placement, applied by itself; or the first card when it already is the
// best), as the page's own clock sees them. Prints each run and the medians, and the search's
// pick (so that two builds can be compared). A measurement, not a test.
//
//   bash scripts/build-web.sh && node tests/bench/search-page.mjs [MODEL.glb] [RUNS] [WEB_ROOT] [QUERY]
//   (default tests/models/building-small-c.glb, 5 runs after one to warm up; WEB_ROOT: another
//   checkout's built page, to compare, or "-"; QUERY: the page's, e.g. "search-workers=1")

import { resolve } from 'node:path';
import { launch, MODELS } from '../e2e/harness.mjs';
import { watchCards } from './watch.mjs';

const model = resolve(process.argv[2] ?? `${MODELS}/building-small-c.glb`);
const runs = Number(process.argv[3] ?? 5);
const root = process.argv[4] && process.argv[4] !== '-' ? resolve(process.argv[4]) : undefined;
const query = process.argv[5] ? `?${process.argv[5]}` : '';
const h = await launch(root ? { root } : {});
const { page } = h;
const median = (a) => [...a].sort((x, y) => x - y)[Math.floor(a.length / 2)];
try {
  await page.goto(`${h.url}${query}`);
  // The sample's card and its search first: the page is then idle.
  await page.waitForFunction(() => Number(document.body.dataset.cards ?? 0) >= 1, null, { timeout: 90_000 });
  await h.idle();
  const rows = [];
  let pick = null;
  for (let i = 0; i <= runs; i++) {
    await h.idle();
    await watchCards(page);
    const n0 = await h.cardsShown();
    await page.setInputFiles('#file-input', model);
    // The search's answer, then (applied) its card.
    await page.waitForFunction(() => {
      const t = /** @type {any} */ (window).__t;
      return t.placement.some((e) => ['applied', 'done', 'failed'].includes(e.p));
    }, null, { timeout: 120_000 });
    await h.idle();
    const t = await page.evaluate(() => /** @type {any} */ (window).__t);
    const p = await page.evaluate(() => {
      const s = /** @type {any} */ (window).__popup.placement?.search;
      return {
        options: /** @type {any} */ (window).__popup.options,
        folds: /** @type {any} */ (window).__popup.card.stats.folds,
        candidates: s?.candidates.map((c) => [c.rotateDeg, c.ground, c.backdrop, c.folds, c.score]),
        tried: s?.tried,
      };
    });
    const answer = t.placement.find((e) => ['applied', 'done', 'failed'].includes(e.p));
    const first = t.cards.find((c) => c.n > n0);
    const last = t.cards[t.cards.length - 1];
    const row = { first: first.t - t.picked, answer: answer.t - t.picked, searched: (answer.p === 'applied' ? last.t : Math.max(first.t, answer.t)) - t.picked, applied: answer.p === 'applied' };
    if (i > 0) rows.push(row);
    console.log(`run ${i}${i === 0 ? ' (warm-up)' : ''}: first card ${row.first.toFixed(0)} ms, search answered ${row.answer.toFixed(0)} ms, searched card ${row.searched.toFixed(0)} ms${row.applied ? ' (best applied)' : ''}`);
    pick = { card: { rotateDeg: p.options.rotateDeg, ground: p.options.ground, backdrop: p.options.backdrop, upAxis: p.options.upAxis, resolution: p.options.resolution, folds: p.folds }, tried: p.tried, candidates: p.candidates };
  }
  const hc = await page.evaluate(() => navigator.hardwareConcurrency);
  console.log(`${model.split('/').pop()}, ${runs} runs, hardwareConcurrency ${hc}${root ? `, page of ${root}` : ''}${query}: median first card ${median(rows.map((r) => r.first)).toFixed(0)} ms, search answered ${median(rows.map((r) => r.answer)).toFixed(0)} ms, file picked -> searched card ${median(rows.map((r) => r.searched)).toFixed(0)} ms`);
  console.log(`pick: ${JSON.stringify(pick)}`);
} finally {
  await h.close();
}
