// @ts-check
// Undo and redo: the buttons and the keys (Ctrl+Z, Ctrl+Shift+Z, Ctrl+Y; Esc cancels a 2D
// tool gesture). A state that kept its card is shown at once; one that did not is regenerated.

import { $ } from './dom.js';
import { state } from './state.js';
import { writeControls } from './controls.js';
import { clearError } from './messages.js';
import { cancelScheduledRun, pruneHistoryCards, runGenerator, showBusy } from './run.js';
import { showCard } from './card.js';
import { cancelToolGesture } from './edit2d.js';

/** @typedef {import('./state.js').Shown} Shown */

/**
 * Goes to state `k` of the history. Resolves to true when its card is shown.
 * @param {number} k
 * @returns {Promise<boolean>}
 */
export async function goHistory(k) {
  const h = state.history;
  if (!state.generator || k < 0 || k >= h.entries.length || k === h.index) return false;
  const e = h.entries[k];
  cancelToolGesture();
  if (!e.card) {
    return runGenerator(e.model, { controls: e.controls, edits: e.edits, options: e.options, history: { index: k } });
  }
  // A kept card: shown at once. A run in progress is stopped; its result would be stale.
  cancelScheduledRun();
  state.runSeq++;
  if (state.generator.busy) state.generator.cancel();
  showBusy(false);
  h.index = k;
  state.shown = /** @type {Shown} */ (e);
  state.model = e.model;
  writeControls(e.controls);
  clearError();
  pruneHistoryCards();
  showCard(e.card, e.model);
  return true;
}

export const undo = () => goHistory(state.history.index - 1);
export const redo = () => goHistory(state.history.index + 1);

/** Wires the Undo and Redo buttons and the keys. */
export function attachUndo() {
  $('undo').addEventListener('click', undo);
  $('redo').addEventListener('click', redo);
  window.addEventListener('keydown', (e) => {
    if (e.key === 'Escape') {
      cancelToolGesture();
      return;
    }
    if (!(e.ctrlKey || e.metaKey) || e.altKey) return;
    const t = e.target;
    // Text fields keep their own undo.
    if ((t instanceof HTMLInputElement && ['number', 'text', 'search'].includes(t.type)) || t instanceof HTMLTextAreaElement) return;
    const key = e.key.toLowerCase();
    if (key === 'z' && !e.shiftKey) undo();
    else if ((key === 'z' && e.shiftKey) || key === 'y') redo();
    else return;
    e.preventDefault();
  });
}
