// @ts-check
// Saving a file from the browser (the page's downloads and <popup-card>'s `download()`).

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

/**
 * The name and MIME type a card's file built on download is saved under (`cardFile`): the
 * zips `TITLE-KIND.zip`, the FOLD file for Origami Simulator `TITLE-simulator.fold`.
 * @param {string} title @param {import('./pkg/popup.js').FileKind} kind
 * @returns {{ name: string, type: string }}
 */
export function cardFileName(title, kind) {
  if (kind === 'fold-simulator') return { name: `${title}-simulator.fold`, type: 'application/json' };
  return { name: `${title}-${kind}.zip`, type: 'application/zip' };
}
