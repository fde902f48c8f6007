// A soak of the page: many cards in one page session — the shared models and the sample, N
// from 32 to 512, cut-outs, cancels and undo between them — checking that every card arrives
// or fails with its message, that nothing shown is lost (a failed or cancelled run keeps the
// card on screen; undo brings back exactly the card of that state), that the main thread is
// never blocked for more than BLOCK_MS (long tasks, PerformanceObserver), and that the worker's
// wasm memory stays under MEMORY_BOUND (the page restarts a worker grown past
// MEMORY_RECYCLE_BYTES between jobs, web/generator.js).
//
//   cd tests && node --test e2e/soak.test.mjs                   (SOAK_CARDS=24, in npm test)
//   cd tests && SOAK_CARDS=300 node --test e2e/soak.test.mjs    (the full soak)
//
// SOAK_SEED picks another sequence of steps. The figures are printed at the end.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { launch, MODELS, GEN_TIMEOUT } from './harness.mjs';

const CARDS = Number(process.env.SOAK_CARDS ?? 24);
const SEED = Number(process.env.SOAK_SEED ?? 7);
/** The longest the main thread may be blocked, ms. */
const BLOCK_MS = 150;
/** The most wasm memory a worker may hold, bytes. */
const MEMORY_BOUND = 512 * 1024 * 1024;
const MODEL_FILES = ['building-garage', 'building-small-b', 'building-small-c', 'grass-trees-tall'];
const SIZES = [32, 48, 64, 80, 96, 128, 160, 192, 256, 384, 512];

let h;
let page;

before(async () => {
  h = await launch();
  page = h.page;
  // Before the page's own scripts: every long task of the main thread, from the start.
  await page.addInitScript(() => {
    const w = /** @type {any} */ (window);
    w.__soak = { longest: 0, over: [], tasks: 0 };
    new PerformanceObserver((list) => {
      for (const e of list.getEntries()) {
        w.__soak.tasks++;
        w.__soak.longest = Math.max(w.__soak.longest, e.duration);
        if (e.duration > 150) w.__soak.over.push({ ms: Math.round(e.duration), at: Math.round(e.startTime) });
      }
    }).observe({ type: 'longtask', buffered: true });
  });
});

after(async () => {
  await h?.close();
});

/** A small deterministic generator: the same steps on every run of one seed. */
function rng(seed) {
  let s = seed >>> 0 || 1;
  return (n) => {
    s ^= s << 13;
    s >>>= 0;
    s ^= s >>> 17;
    s ^= s << 5;
    s >>>= 0;
    return s % n;
  };
}

/** What identifies the card on screen: its model, grid, counts, fidelity and edits. */
const summary = () =>
  page.evaluate(() => {
    const p = /** @type {any} */ (window).__popup;
    const c = p.card;
    if (!c) return null;
    return JSON.stringify({
      model: document.getElementById('model-name').textContent.trim(),
      stats: c.stats,
      error: c.fidelity.error,
      ok: c.report.ok,
      edits: p.edits,
      patches: document.querySelectorAll('#sheet2d .patch-overlay path').length,
    });
  });

const history = () => page.evaluate(() => /** @type {any} */ (window).__popup.history);

/**
 * A square well inside the largest vertical pop-up patch of the card on screen (sheet mm),
 * six cells across with two cells of wall all round; null if there is none. Light work: a
 * few candidate squares, each tested at 49 points.
 */
const findWindow = () =>
  page.evaluate(() => {
    const card = /** @type {any} */ (window).__popup.card;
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
    let best = null;
    for (const p of card.patches) {
      if (p.role !== 'popup' || p.orientation !== 'vertical') continue;
      const r = p.outline[0];
      let [x0, y0, x1, y1] = [Infinity, Infinity, -Infinity, -Infinity];
      for (let i = 0; i < r.length; i += 2) {
        [x0, x1, y0, y1] = [Math.min(x0, r[i]), Math.max(x1, r[i]), Math.min(y0, r[i + 1]), Math.max(y1, r[i + 1])];
      }
      if (!best || (x1 - x0) * (y1 - y0) > best.area) best = { p, x0, y0, x1, y1, area: (x1 - x0) * (y1 - y0) };
    }
    if (!best) return null;
    const size = 6 * k;
    const pad = 2.3 * k;
    const { x0, y0, x1, y1 } = best;
    for (const [fx, fy] of [[0.5, 0.5], [0.3, 0.5], [0.7, 0.5], [0.5, 0.3], [0.5, 0.7]]) {
      const x = x0 + (x1 - x0) * fx - size / 2;
      const y = y0 + (y1 - y0) * fy - size / 2;
      let ok = true;
      for (let a = 0; a <= 6 && ok; a++) {
        for (let c = 0; c <= 6 && ok; c++) {
          ok = inside(best.p.outline, x - pad + ((size + 2 * pad) * a) / 6, y - pad + ((size + 2 * pad) * c) / 6);
        }
      }
      if (ok) return [[x, y], [x + size, y + size]];
    }
    return null;
  });

/** Drags from a to b (sheet mm) in the 2D view. */
async function dragMm(a, b) {
  const [[ax, ay], [bx, by]] = await page.evaluate(([a, b]) => {
    const svg = document.querySelector('#sheet2d svg.sheet-svg');
    return [a, b].map(([x, y]) => {
      const p = new DOMPoint(x, y).matrixTransform(svg.getScreenCTM());
      return [p.x, p.y];
    });
  }, [a, b]);
  await page.mouse.move(ax, ay);
  await page.mouse.down();
  await page.mouse.move((ax + bx) / 2, (ay + by) / 2, { steps: 3 });
  await page.mouse.move(bx, by, { steps: 3 });
  await page.mouse.up();
}

/**
 * Waits for the outcome of a step that asks for a card: a new card (and the page settled:
 * no run, no placement search), or the error banner with a message. Returns which.
 */
async function outcome(n) {
  const which = await page
    .waitForFunction(
      (n) => {
        if (Number(document.body.dataset.cards ?? 0) > n) return 'card';
        const e = document.getElementById('error');
        return !e.hidden && document.getElementById('error-text').textContent.trim() ? 'error' : false;
      },
      n,
      { timeout: GEN_TIMEOUT },
    )
    .then((r) => r.jsonValue());
  await h.idle();
  return which;
}

test(`${CARDS} cards in one page session: mixed models, sizes, cut-outs, cancels and undo`, { timeout: 120_000 + CARDS * 60_000 }, async () => {
  const t0 = Date.now();
  await page.goto(h.url);
  await h.waitForCard(0);
  const next = rng(SEED);
  // What each state of the history showed: undo must bring back exactly that.
  const shownAt = new Map();
  // A step may show two cards (a model's first card, then its best placement): the states it
  // passed are forgotten, then the one on screen is remembered.
  let seen = await history();
  const remember = async () => {
    const hi = await history();
    for (const k of [...shownAt.keys()]) if (k >= Math.min(seen.index + 1, hi.length)) shownAt.delete(k);
    shownAt.set(hi.index, await summary());
    seen = hi;
  };
  await remember();
  // The soak's own figures start now (the page's start-up: compiling, the first card, apart).
  const startup = await page.evaluate(() => {
    const w = /** @type {any} */ (window);
    const s = { ...w.__soak };
    Object.assign(w.__soak, { longest: 0, over: [], tasks: 0 });
    return s;
  });
  const counts = { cards: 1, failures: 0, cancels: 0, undos: 0, cutouts: 0, refusals: 0, models: 1 };
  const failures = [];
  let resolution = 128;
  let step = 0;
  while (counts.cards < CARDS) {
    step++;
    const before = await summary();
    const n = await h.cardsShown();
    const roll = next(100);
    let what;
    if (roll < 18) {
      // Another model (a shared GLB or the sample): its card, then its placement search.
      const k = next(MODEL_FILES.length + 1);
      what = k < MODEL_FILES.length ? `open ${MODEL_FILES[k]}` : 'open the sample';
      if (k < MODEL_FILES.length) await page.setInputFiles('#file-input', join(MODELS, `${MODEL_FILES[k]}.glb`));
      else await page.click('#load-sample');
      counts.models++;
    } else if (roll < 28) {
      // A run cancelled while it runs: no card, the card on screen and its settings stay.
      what = 'cancel';
      await page.locator('#resolution').fill(String(resolution === 512 ? 384 : 512));
      await page.waitForSelector('#busy:not([hidden])', { timeout: 10_000 });
      await page.evaluate(() => document.getElementById('cancel').click());
      await page.waitForSelector('#busy', { state: 'hidden', timeout: 10_000 });
      await h.idle();
      assert.equal(await h.cardsShown(), n, `step ${step}: the cancelled run made no card`);
      assert.equal(await summary(), before, `step ${step}: the card on screen stays after a cancel`);
      assert.equal(Number(await page.inputValue('#resolution')), resolution, `step ${step}: its settings come back`);
      counts.cancels++;
      continue;
    } else if (roll < 40 && (await history()).index > 0) {
      // Undo: the card of the state before, exactly as it was shown.
      what = 'undo';
      const want = shownAt.get((await history()).index - 1);
      await page.click('#undo');
      assert.equal(await outcome(n), 'card', `step ${step}: undo shows a card`);
      if (want !== undefined) assert.equal(await summary(), want, `step ${step}: undo brings back the card of that state`);
      counts.undos++;
    } else if (roll < 55 && resolution <= 192) {
      // A cut-out in the largest wall; it may be refused (with its reason) and the card stays.
      const win = await findWindow();
      if (!win) continue;
      what = 'cut-out';
      await page.click('#tool-cutout');
      await dragMm(win[0], win[1]);
      await page.click('#tool-cutout');
      counts.cutouts++;
    } else {
      // Another resolution, 32 to 512 (512 one time in eleven).
      resolution = SIZES[next(SIZES.length)];
      if (resolution === Number(await page.inputValue('#resolution'))) continue;
      what = `N = ${resolution}`;
      await page.locator('#resolution').fill(String(resolution));
    }
    const got = await outcome(n);
    if (got === 'error') {
      const message = (await page.textContent('#error-text')).trim();
      assert.ok(message.length > 10, `step ${step} (${what}): a message that says what went wrong: "${message}"`);
      assert.equal(await summary(), before, `step ${step} (${what}): the card on screen stays after "${message}"`);
      // A cut-out is refused where it would break the card (also when a new resolution puts
      // an earlier one on another grid): the reason names it.
      if (/cut-out \d+/.test(message)) counts.refusals++;
      else {
        counts.failures++;
        failures.push(`${what}: ${message}`);
      }
      await page.click('#error-close');
    } else {
      counts.cards = await h.cardsShown();
      assert.equal(await page.isVisible('#error'), false, `step ${step} (${what}): no error with the card`);
      assert.equal((await h.stats()).verdict, 'passed', `step ${step} (${what}): the verifier passed`);
      await remember();
    }
    resolution = Number(await page.inputValue('#resolution'));
    const worker = await page.evaluate(() => /** @type {any} */ (window).__popup.worker);
    assert.ok(worker.peak < MEMORY_BOUND, `step ${step} (${what}): the worker's wasm memory reached ${(worker.peak / 2 ** 20).toFixed(0)} MiB`);
  }
  const soak = await page.evaluate(() => /** @type {any} */ (window).__soak);
  const worker = await page.evaluate(() => /** @type {any} */ (window).__popup.worker);
  const mb = (b) => (b / 2 ** 20).toFixed(0);
  console.log(
    `soak: ${counts.cards} cards in ${step} steps (${((Date.now() - t0) / 1000).toFixed(0)} s): ${counts.models} models opened, ` +
      `${counts.undos} undos, ${counts.cancels} cancels, ${counts.cutouts} cut-outs (${counts.refusals} refused), ` +
      `${counts.failures} failed runs; longest main-thread task ${soak.longest.toFixed(0)} ms (${soak.tasks} long tasks; ` +
      `start-up ${startup.longest.toFixed(0)} ms); ` +
      `worker wasm memory peak ${mb(worker.peak)} MiB, ${worker.recycled} worker restarts for memory`,
  );
  assert.deepEqual(failures, [], 'no run failed');
  assert.ok(soak.longest <= BLOCK_MS, `the main thread was blocked for ${soak.longest.toFixed(0)} ms: ${JSON.stringify(soak.over)}`);
  assert.deepEqual(h.consoleErrors, []);
  assert.deepEqual(h.foreignRequests, []);
});
