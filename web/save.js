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
