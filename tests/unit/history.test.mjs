// Unit tests of web/history.js: the states that undo and redo move between.
//   cd tests && npm run unit

import { test } from 'node:test';
import assert from 'node:assert/strict';
import {
  HISTORY_CARDS, HISTORY_MAX, canRedo, canUndo, createHistory, pruneHistory, pushHistory, replaceHistory,
} from '../../web/history.js';

const entry = (n) => ({ n, card: { n } });
const ns = (h) => h.entries.map((e) => e.n);
const withCards = (h) => h.entries.filter((e) => e.card).map((e) => e.n);

test('an empty history can neither undo nor redo', () => {
  const h = createHistory();
  assert.deepEqual(h, { entries: [], index: -1 });
  assert.equal(canUndo(h), false);
  assert.equal(canRedo(h), false);
  assert.notEqual(createHistory().entries, h.entries, 'a new history each time');
});

test('pushing makes the new state current', () => {
  const h = createHistory();
  pushHistory(h, entry(0));
  assert.equal(h.index, 0);
  assert.equal(canUndo(h), false);
  pushHistory(h, entry(1));
  pushHistory(h, entry(2));
  assert.deepEqual(ns(h), [0, 1, 2]);
  assert.equal(h.index, 2);
  assert.equal(canUndo(h), true);
  assert.equal(canRedo(h), false);
});

test('pushing after undo drops the states that could be redone', () => {
  const h = createHistory();
  for (let n = 0; n < 5; n++) pushHistory(h, entry(n));
  h.index = 1; // two undos
  assert.equal(canRedo(h), true);
  pushHistory(h, entry(9));
  assert.deepEqual(ns(h), [0, 1, 9]);
  assert.equal(h.index, 2);
  assert.equal(canRedo(h), false);
});

test(`at most ${HISTORY_MAX} states: the oldest go first`, () => {
  const h = createHistory();
  for (let n = 0; n < HISTORY_MAX + 7; n++) pushHistory(h, entry(n));
  assert.equal(h.entries.length, HISTORY_MAX);
  assert.equal(h.entries[0].n, 7);
  assert.equal(h.entries[HISTORY_MAX - 1].n, HISTORY_MAX + 6);
  assert.equal(h.index, HISTORY_MAX - 1);
});

test(`only the states within ${HISTORY_CARDS} of the current one keep their card`, () => {
  const h = createHistory();
  for (let n = 0; n < 12; n++) pushHistory(h, entry(n));
  assert.deepEqual(withCards(h), [7, 8, 9, 10, 11]);
  assert.equal(h.entries.length, 12, 'the states stay, without their cards');
  // Going back keeps the cards that are still near; a dropped card does not come back.
  h.index = 8;
  pruneHistory(h);
  assert.deepEqual(withCards(h), [7, 8, 9, 10, 11]);
  h.index = 3;
  pruneHistory(h);
  assert.deepEqual(withCards(h), [7]);
});

test('replacing puts a regenerated state in its place and makes it current', () => {
  const h = createHistory();
  for (let n = 0; n < 12; n++) pushHistory(h, entry(n));
  assert.equal(h.entries[2].card, null);
  replaceHistory(h, 2, entry(102));
  assert.equal(h.index, 2);
  assert.deepEqual(ns(h), [0, 1, 102, 3, 4, 5, 6, 7, 8, 9, 10, 11], 'nothing is dropped');
  assert.deepEqual(withCards(h), [102], 'cards more than 4 away (7…11) are dropped, dropped ones (3…6) stay so');
  assert.equal(canUndo(h), true);
  assert.equal(canRedo(h), true);
});
