// The placement search's pool (web/pool.js): how many workers, and its one progress run.
//   cd tests && npm run unit

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { MAX_WORKERS, SearchProgress, poolSize } from '../../web/pool.js';

test('the pool has as many workers as the browser has processors, 1 to MAX_WORKERS', () => {
  assert.equal(poolSize(2), 2);
  assert.equal(poolSize(1), 1);
  assert.equal(poolSize(6), 6);
  assert.equal(poolSize(64), MAX_WORKERS);
  // A browser that does not say: two.
  assert.equal(poolSize(undefined), 2);
  assert.equal(poolSize(0), 2);
});

test('the search progress is one run 0..1 that never goes back, whatever round 2 turns out to be', () => {
  for (const round2 of [1, 4, 7, 12]) {
    const p = new SearchProgress(128);
    const seen = [p.fraction()];
    const round1 = Array.from({ length: 6 }, () => ({ resolution: 32, rotateDeg: 0 }));
    p.round_(round1);
    for (const t of round1) {
      p.tried(t.resolution);
      seen.push(p.fraction());
    }
    const tries = Array.from({ length: round2 }, () => ({ resolution: 128, rotateDeg: 0 }));
    p.round_(tries);
    for (const t of tries) {
      p.tried(t.resolution);
      seen.push(p.fraction());
    }
    for (let k = 1; k < seen.length; k++) assert.ok(seen[k] >= seen[k - 1], `${round2}: ${seen}`);
    assert.equal(seen[0], 0);
    assert.equal(seen[seen.length - 1], 1);
    // Round 1 (coarse) is a small share of the bar.
    assert.ok(seen[6] < 0.25, `${round2}: ${seen}`);
  }
});
