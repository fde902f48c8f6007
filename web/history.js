// @ts-check
// History: every card shown (settings, edits and model) is a state; undo and redo move between
// them. Nearby states keep their card; farther ones drop it and are regenerated (and so
// re-verified) when they are visited. Pure: no DOM (tests/unit/history.test.mjs).

/** States kept at most; the oldest go first. */
export const HISTORY_MAX = 100;
/** Cards kept in memory for undo and redo on each side of the current state. */
export const HISTORY_CARDS = 4;

/**
 * The states and which one is on screen (-1: none yet).
 * @template {{ card: unknown }} E
 * @typedef {{ entries: E[], index: number }} History
 */

/**
 * An empty history.
 * @template {{ card: unknown }} E
 * @returns {History<E>}
 */
export function createHistory() {
  return { entries: [], index: -1 };
}

/**
 * Makes `entry` the current state: the states after the current one are dropped, and the
 * oldest when there are more than {@link HISTORY_MAX}.
 * @template {{ card: unknown }} E
 * @param {History<E>} h
 * @param {E} entry
 */
export function pushHistory(h, entry) {
  h.entries.splice(h.index + 1);
  h.entries.push(entry);
  while (h.entries.length > HISTORY_MAX) h.entries.shift();
  h.index = h.entries.length - 1;
  pruneHistory(h);
}

/**
 * Puts `entry` (a state regenerated on a visit) at `index` and makes it the current one.
 * @template {{ card: unknown }} E
 * @param {History<E>} h
 * @param {number} index
 * @param {E} entry
 */
export function replaceHistory(h, index, entry) {
  h.entries[index] = entry;
  h.index = index;
  pruneHistory(h);
}

/**
 * Drops the cards of the states more than {@link HISTORY_CARDS} away from the current one.
 * @template {{ card: unknown }} E
 * @param {History<E>} h
 */
export function pruneHistory(h) {
  h.entries.forEach((e, k) => {
    if (Math.abs(k - h.index) > HISTORY_CARDS) /** @type {{ card: unknown }} */ (e).card = null;
  });
}

/** @param {History<{ card: unknown }>} h */
export const canUndo = (h) => h.index > 0;

/** @param {History<{ card: unknown }>} h */
export const canRedo = (h) => h.index < h.entries.length - 1;
