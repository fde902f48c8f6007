// @ts-check
// Messages: the error banner above the page.

import { $ } from './dom.js';

/** Shows `message` in the banner (it stays until dismissed or until a card is shown). */
export function showError(/** @type {string} */ message) {
  $('error-text').textContent = message;
  $('error').hidden = false;
}

export function clearError() {
  $('error').hidden = true;
  $('error-text').textContent = '';
}

/** Wires the banner's close button. */
export function attachMessages() {
  $('error-close').addEventListener('click', clearError);
}
