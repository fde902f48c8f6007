// @ts-check
// Downloads: the card's SVG (in the chosen style), PDF and FOLD, and the project file.

import { $ } from './dom.js';
import { state } from './state.js';
import { projectOf } from './project.js';

/** @typedef {import('./pkg/popup.js').CardResult} CardResult */

/**
 * Saves `text` (or bytes) as a file named `filename`.
 * @param {string | Uint8Array} text
 * @param {string} filename
 * @param {string} type its MIME type
 */
export function download(text, filename, type) {
  const url = URL.createObjectURL(new Blob([/** @type {BlobPart} */ (text)], { type }));
  const a = document.createElement('a');
  a.href = url;
  a.download = filename;
  a.rel = 'noopener';
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

/** Wires the SVG, PDF, FOLD and Save project buttons. */
export function attachDownloads() {
  $('download-svg').addEventListener('click', () => {
    const card = state.shown?.card;
    if (!card) return;
    const style = /** @type {keyof CardResult['svg']} */ ($('svg-style').value);
    download(card.svg[style], `${card.title}-${style}.svg`, 'image/svg+xml');
  });

  $('download-pdf').addEventListener('click', () => {
    const card = state.shown?.card;
    if (!card) return;
    download(card.pdf, `${card.title}.pdf`, 'application/pdf');
  });

  $('download-fold').addEventListener('click', () => {
    const card = state.shown?.card;
    if (!card) return;
    download(card.fold, `${card.title}.fold`, 'application/json');
  });

  $('save-project').addEventListener('click', () => {
    const shown = state.shown;
    if (!shown) return;
    download(JSON.stringify(projectOf(shown)), `${shown.card.title}.popup.json`, 'application/json');
  });
}
