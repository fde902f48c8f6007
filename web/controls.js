// @ts-check
// Controls: the settings form on the page, read and written as a Controls object (settings.js).

import { $ } from './dom.js';
import { CONTROL_IDS, PRESETS, presetOf, sheetSize } from './settings.js';

/** @typedef {import('./settings.js').Controls} Controls */

/** The settings as the controls show them now (a checkbox as 'true' or 'false'). @returns {Controls} */
export function readControls() {
  const v = /** @type {Controls} */ ({});
  for (const id of CONTROL_IDS) {
    const el = /** @type {HTMLInputElement | HTMLSelectElement | HTMLTextAreaElement} */ ($(id));
    v[id] = el instanceof HTMLInputElement && el.type === 'checkbox' ? String(el.checked) : el.value;
  }
  return v;
}

/** Sets the controls to `values` (those given) and updates their labels. @param {Partial<Controls>} values */
export function writeControls(values) {
  for (const id of CONTROL_IDS) {
    const value = values[id];
    if (value === undefined) continue;
    const el = /** @type {HTMLInputElement | HTMLSelectElement | HTMLTextAreaElement} */ ($(id));
    if (el instanceof HTMLInputElement && el.type === 'checkbox') el.checked = value !== 'false';
    else el.value = value;
  }
  syncControlLabels();
}

/** The sliders' labels, and the custom sheet size fields (enabled, or showing the preset). */
export function syncControlLabels() {
  $('resolution-out').textContent = $('resolution').value;
  // The preset control follows the values (a change by hand makes it 'custom').
  const c = readControls();
  if ($('preset').value !== presetOf(c)) $('preset').value = presetOf(c);
  $('rotate-out').textContent = `${$('rotate').value}°`;
  $('ground-out').textContent = Number($('ground').value).toFixed(2);
  $('backdrop-out').textContent = Number($('backdrop').value).toFixed(2);
  $('smoothing-out').textContent = $('smoothing').value;
  const custom = $('sheet').value === 'custom';
  $('sheet-w').disabled = !custom;
  $('sheet-h').disabled = !custom;
  if (!custom) {
    const [w, h] = sheetSize(readControls());
    $('sheet-w').value = String(w);
    $('sheet-h').value = String(h);
  }
}

/**
 * Wires the settings controls: a change updates the labels and calls `onChange` (which runs
 * the generator after a pause).
 * @param {{ onChange: () => void }} hooks
 */
export function attachControls({ onChange }) {
  for (const id of /** @type {const} */ (['resolution', 'rotate', 'ground', 'backdrop', 'smoothing'])) {
    $(id).addEventListener('input', () => {
      syncControlLabels();
      onChange();
    });
  }
  for (const id of /** @type {const} */ (['up-axis', 'sheet', 'orientation', 'sheet-w', 'sheet-h', 'margin', 'min-feature', 'relief', 'step', 'min-island', 'strict-feature', 'straight-cuts', 'outlines', 'fit-grid', 'openings', 'supports', 'max-folds', 'model-colours', 'paper', 'perforate', 'message', 'message-on', 'message-position', 'message-size', 'message-mode'])) {
    // Number fields recompute on 'change' (Enter or leaving the field), not on every keystroke.
    $(id).addEventListener('change', () => {
      syncControlLabels();
      onChange();
    });
  }
  // A preset sets the resolution, the minimum feature and the fold budget (one run).
  $('preset').addEventListener('change', () => {
    const p = PRESETS[/** @type {keyof typeof PRESETS} */ ($('preset').value)];
    if (p) writeControls(p);
    syncControlLabels();
    onChange();
  });
  $('controls').addEventListener('submit', (e) => e.preventDefault());
}
