// @ts-check
// Downloads: the card's SVG (in the chosen style), PDF, FOLD and DXF, the separate cut, score
// and print files in one zip, print then cut for Silhouette and Cricut (zips), and the project
// file. The zips are built when their button is clicked, by the generator's worker from the
// card's layout it holds (Generator.zip): a card carries none of their bytes.

import { $ } from './dom.js';
import { state } from './state.js';
import { projectOf } from './project.js';
import { cardFileName, download } from './save.js';
import { showError } from './messages.js';

/** @typedef {import('./pkg/popup.js').CardResult} CardResult */
/** @typedef {import('./pkg/popup.js').FileKind} FileKind */

/**
 * Builds the shown card's file `kind` (a zip, or the FOLD file for Origami Simulator) and
 * saves it (`cardFileName`); the button is busy meanwhile. A file that cannot be built shows
 * the error and leaves the card as it is.
 * @param {HTMLButtonElement} button @param {FileKind} kind
 */
async function downloadFile(button, kind) {
  const shown = state.shown;
  if (!shown || !state.generator || button.dataset.busy) return;
  button.dataset.busy = '1';
  button.setAttribute('aria-busy', 'true');
  try {
    const bytes = await state.generator.file(shown.card, shown.model.files, shown.options, kind);
    const { name, type } = cardFileName(shown.card.title, kind);
    download(bytes, name, type);
  } catch (e) {
    const err = /** @type {{ message?: string, cancelled?: boolean }} */ (e);
    if (!err?.cancelled) showError(`The ${kind === 'fold-simulator' ? 'Origami Simulator FOLD file' : `${kind} zip`} could not be made: ${err?.message ?? e}`);
  } finally {
    delete button.dataset.busy;
    button.removeAttribute('aria-busy');
  }
}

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

  $('download-fold-simulator').addEventListener('click', () => downloadFile($('download-fold-simulator'), 'fold-simulator'));

  $('download-dxf').addEventListener('click', () => {
    const card = state.shown?.card;
    if (!card) return;
    download(card.dxf, `${card.title}.dxf`, 'application/dxf');
  });

  $('download-separate').addEventListener('click', () => downloadFile($('download-separate'), 'separate'));

  for (const m of /** @type {const} */ (['silhouette', 'cricut'])) {
    const button = $(`download-print-cut-${m}`);
    button.addEventListener('click', () => {
      if (!state.shown?.card.printCut[m].error) downloadFile(button, `print-cut-${m}`);
    });
  }

  $('save-project').addEventListener('click', () => {
    const shown = state.shown;
    if (!shown) return;
    download(JSON.stringify(projectOf(shown)), `${shown.card.title}.popup.json`, 'application/json');
  });
}
