// @ts-check
// What the page benchmarks time: when the file was picked (or the Sample button clicked), and
// when each card and each placement state showed (the body's data-cards and data-placement),
// recorded in the page as window.__t = { picked, cards: [{ n, t }], placement: [{ p, t }] }.

/** Starts recording on `page` (again: the previous recording is dropped). @param {import('playwright-core').Page} page */
export async function watchCards(page) {
  await page.evaluate(() => {
    const w = /** @type {any} */ (window);
    w.__t = { cards: [], placement: [], picked: 0 };
    const mark = () => { w.__t.picked = performance.now(); };
    document.getElementById('file-input')?.addEventListener('change', mark, { capture: true, once: true });
    document.getElementById('load-sample')?.addEventListener('click', mark, { capture: true, once: true });
    w.__obs?.disconnect();
    w.__obs = new MutationObserver(() => {
      const t = performance.now();
      const cards = Number(document.body.dataset.cards ?? 0);
      if (!w.__t.cards.length || w.__t.cards[w.__t.cards.length - 1].n !== cards) w.__t.cards.push({ n: cards, t });
      const p = document.body.dataset.placement;
      if (!w.__t.placement.length || w.__t.placement[w.__t.placement.length - 1].p !== p) w.__t.placement.push({ p, t });
    });
    w.__obs.observe(document.body, { attributes: true, attributeFilter: ['data-cards', 'data-placement'] });
  });
}
