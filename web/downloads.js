// @ts-check
// Downloads: the card's SVG (in the chosen style), PDF, FOLD and DXF, the separate cut, score
// and print files in one zip, print then cut for Silhouette and Cricut (zips), and the project
// file.

import { $ } from './dom.js';
import { state } from './state.js';
import { projectOf } from './project.js';
import { download } from './save.js';

/** @typedef {import('./pkg/popup.js').CardResult} CardResult */

/** Wires the SVG, PDF, FOLD, DXF and Save project buttons. */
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

  $('download-dxf').addEventListener('click', () => {
    const card = state.shown?.card;
    if (!card) return;
    download(card.dxf, `${card.title}.dxf`, 'application/dxf');
  });

  $('download-separate').addEventListener('click', () => {
    const card = state.shown?.card;
    if (!card) return;
    download(card.separate, `${card.title}-separate.zip`, 'application/zip');
  });

  for (const m of /** @type {const} */ (['silhouette', 'cricut'])) {
    $(`download-print-cut-${m}`).addEventListener('click', () => {
      const zip = state.shown?.card.printCut[m].zip;
      if (zip) download(zip, `${state.shown?.card.title}-print-cut-${m}.zip`, 'application/zip');
    });
  }

  $('save-project').addEventListener('click', () => {
    const shown = state.shown;
    if (!shown) return;
    download(JSON.stringify(projectOf(shown)), `${shown.card.title}.popup.json`, 'application/json');
  });
}
