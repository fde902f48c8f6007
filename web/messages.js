// @ts-check
// Messages: the error banner above the page.

import { $ } from './dom.js';

/**
 * `message` about the file of `label` (its name, or its name and a note in brackets, as
 * "house.glb (placement)"), naming the file once: as it is when it names the file already
 * (the generator's messages quote the file they are about), else after `label: `.
 * @param {string} label @param {string} message
 */
export function aboutFile(label, message) {
  const name = label.replace(/\s+\([^()]*\)$/, '');
  return label && !(name && message.includes(name)) ? `${label}: ${message}` : message;
}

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
