// @ts-check
// Running the generator: a run from the controls (after a pause) or from an action, the busy
// bar, and the history of the cards shown.

import { $ } from './dom.js';
import { state } from './state.js';
import { NO_EDITS, followSheet, runOptions } from './settings.js';
import { readControls, writeControls } from './controls.js';
import { canRedo, canUndo, pruneHistory, pushHistory, replaceHistory } from './history.js';
import { aboutFile, clearError, showError } from './messages.js';

/** @typedef {import('./state.js').Model} Model */
/** @typedef {import('./state.js').Shown} Shown */
/** @typedef {import('./state.js').Controls} Controls */
/** @typedef {import('./state.js').EditList} EditList */
/** @typedef {import('./state.js').GenerateOptions} GenerateOptions */
/** @typedef {import('./pkg/popup.js').CardResult} CardResult */
/** @typedef {import('./generator.js').RunError} RunError */

/** The pause after a control changes before the card is made again, ms. */
export const DEBOUNCE_MS = 150;

/** @type {ReturnType<typeof setTimeout> | undefined} */
let debounceTimer;

/** Shows a card: set by {@link attachRunner} (card.js, which is above this module). @type {(card: CardResult, model: Model) => void} */
let showCard = () => {};

/** Runs the generator on the next model after a pause (a control changed). */
export function scheduleRun() {
  clearTimeout(debounceTimer);
  debounceTimer = setTimeout(() => runGenerator(state.model), DEBOUNCE_MS);
}

/** Drops a run scheduled by {@link scheduleRun}. */
export function cancelScheduledRun() {
  clearTimeout(debounceTimer);
}

/** The busy bar (and the body's `busy` class), reset to its start when shown. @param {boolean} on */
export function showBusy(on) {
  $('busy').hidden = !on;
  document.body.classList.toggle('busy', on);
  if (on) {
    $('progress-stage').textContent = 'Starting…';
    $('progress').value = 0;
  }
}

/** "voxelize_model" → "Voxelize model". @param {string} stage */
export function stageLabel(stage) {
  const s = String(stage).replace(/[-_]/g, ' ');
  return s.charAt(0).toUpperCase() + s.slice(1);
}

/** The generator's progress, on the busy bar. @param {string} stage @param {number} fraction */
export function showProgress(stage, fraction) {
  $('progress-stage').textContent = stageLabel(stage);
  $('progress').value = Math.max(0, Math.min(1, fraction));
}

/** The undo and redo buttons, enabled as the history allows. */
export function syncHistoryButtons() {
  $('undo').disabled = !canUndo(state.history);
  $('redo').disabled = !canRedo(state.history);
}

/** Drops the cards of states far from the current one, and updates the buttons. */
export function pruneHistoryCards() {
  pruneHistory(state.history);
  syncHistoryButtons();
}

/**
 * How a run makes its card; see {@link runGenerator}.
 * @typedef {{ controls?: Controls, edits?: EditList, options?: GenerateOptions, history?: { index: number }, label?: string }} RunHow
 */

/**
 * Runs the generator on `model` and shows the card, which the generator has verified. What the
 * card is made with:
 * - `how.controls`: the settings (default: the controls on the page);
 * - `how.edits`: the edits (default: those of the card on screen for the same model, following
 *   a new sheet; none for another model);
 * - `how.options`: exact options (a project, or a state of the history);
 * - `how.history`: `{index}` when going back or forth in the history; otherwise the new card
 *   is pushed onto it. A refused or failed run pushes nothing and keeps the card on screen.
 * Resolves to true when a card was shown.
 * @param {Model | null} model
 * @param {RunHow} [how]
 * @returns {Promise<boolean>}
 */
export async function runGenerator(model, how = {}) {
  if (!state.generator || !model) return false;
  clearTimeout(debounceTimer);
  const controls = how.controls ?? readControls();
  let edits = how.edits ?? (state.shown && model === state.shown.model ? state.shown.edits : NO_EDITS);
  if (!how.edits && !how.options) edits = followSheet(edits, controls, state.shown, state.popup?.sheetFrame);
  const options = how.options ?? runOptions(controls, edits, state.shown?.options, model.detectedUp);
  // A model whose up axis is not known yet, asked for 'auto': detected before its card.
  const detect = !how.options && !model.detectedUp && controls['up-axis'] === 'auto';
  const seq = ++state.runSeq;
  // Settings changed while this runs apply to this model, not to the one on screen.
  state.model = model;
  showBusy(true);
  try {
    const { card, ms, upAxis } = await state.generator.run(model.files, options, { detect });
    if (!performance.getEntriesByName('popup:card-received').length) performance.mark('popup:card-received');
    if (seq !== state.runSeq) return false;
    if (upAxis) {
      model.detectedUp = upAxis;
      options.upAxis = upAxis;
    }
    /** @type {Shown} */
    const shown = { model, controls, edits, options, card, ms };
    state.shown = shown;
    state.model = model;
    if (how.controls) writeControls(controls);
    clearError();
    if (how.history && Number.isInteger(how.history.index)) {
      replaceHistory(state.history, how.history.index, shown);
    } else {
      pushHistory(state.history, shown);
    }
    syncHistoryButtons();
    showCard(card, model);
    return true;
  } catch (e) {
    if (seq !== state.runSeq) return false; // superseded by a newer run
    const err = /** @type {RunError} */ (e);
    // The previous card stays, and so do the settings that made it.
    restoreShown();
    if (!err.cancelled && !err.reported) {
      showError(aboutFile(how.label ?? model.name, err.message));
    } else if (err.reported) {
      showError(err.message);
    }
    return false;
  } finally {
    if (seq === state.runSeq) showBusy(false);
  }
}

/** The controls and the next model back to the card on screen (after a failed run). */
export function restoreShown() {
  if (state.shown) {
    writeControls(state.shown.controls);
    state.model = state.shown.model;
  }
}

/**
 * Wires the busy bar's Cancel button; `hooks.showCard` shows a new card (card.js).
 * @param {{ showCard: (card: CardResult, model: Model) => void }} hooks
 */
export function attachRunner(hooks) {
  showCard = hooks.showCard;
  $('cancel').addEventListener('click', () => {
    state.generator?.cancel();
  });
}
