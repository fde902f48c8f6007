// @ts-check
// The page's elements by id, typed, and a helper for SVG elements. Nothing here runs at import
// time: a module may import this before the document exists (the unit tests do).

export const SVG_NS = 'http://www.w3.org/2000/svg';

/**
 * The elements of index.html that the scripts use, by id. An id not listed here is typed as
 * an HTMLElement.
 * @typedef {{
 *   'error': HTMLDivElement, 'error-text': HTMLSpanElement, 'error-close': HTMLButtonElement,
 *   'busy': HTMLDivElement, 'progress-stage': HTMLSpanElement, 'progress': HTMLProgressElement,
 *   'cancel': HTMLButtonElement,
 *   'model-name': HTMLOutputElement, 'file-input': HTMLInputElement, 'load-sample': HTMLButtonElement,
 *   'project-input': HTMLInputElement, 'save-project': HTMLButtonElement,
 *   'undo': HTMLButtonElement, 'redo': HTMLButtonElement,
 *   'controls': HTMLFormElement,
 *   'resolution': HTMLInputElement, 'rotate': HTMLInputElement, 'ground': HTMLInputElement,
 *   'backdrop': HTMLInputElement, 'smoothing': HTMLInputElement, 'up-axis': HTMLSelectElement,
 *   'sheet': HTMLSelectElement, 'orientation': HTMLSelectElement, 'sheet-w': HTMLInputElement,
 *   'sheet-h': HTMLInputElement, 'margin': HTMLInputElement, 'min-feature': HTMLInputElement,
 *   'relief': HTMLInputElement, 'step': HTMLInputElement, 'min-island': HTMLInputElement, 'strict-feature': HTMLInputElement,
 *   'straight-cuts': HTMLInputElement, 'outlines': HTMLInputElement,
 *   'fit-grid': HTMLInputElement,
 *   'max-folds': HTMLInputElement, 'preset': HTMLSelectElement, 'budget-note': HTMLParagraphElement,
 *   'resolution-out': HTMLOutputElement, 'rotate-out': HTMLOutputElement,
 *   'ground-out': HTMLOutputElement, 'backdrop-out': HTMLOutputElement,
 *   'smoothing-out': HTMLOutputElement,
 *   'svg-style': HTMLSelectElement, 'download-svg': HTMLButtonElement,
 *   'download-fold': HTMLButtonElement, 'download-fold-simulator': HTMLButtonElement, 'download-pdf': HTMLButtonElement,
 *   'download-dxf': HTMLButtonElement, 'download-separate': HTMLButtonElement,
 *   'download-print-cut-silhouette': HTMLButtonElement, 'download-print-cut-cricut': HTMLButtonElement, 'perforate': HTMLSelectElement,
 *   'view3d-wrap': HTMLDivElement, 'view3d': HTMLCanvasElement, 'backend': HTMLSpanElement,
 *   'plane-badge': HTMLSpanElement, 'angle': HTMLInputElement, 'angle-out': HTMLOutputElement,
 *   'play': HTMLButtonElement, 'ghost': HTMLInputElement, 'reset-view': HTMLButtonElement,
 *   'tool-planes': HTMLButtonElement,
 *   'tool-cutout': HTMLButtonElement, 'tool-vertex': HTMLButtonElement,
 *   'tool-hint': HTMLSpanElement, 'fit-2d': HTMLButtonElement, 'sheet2d': HTMLDivElement,
 *   'edits': HTMLDivElement, 'edits-list': HTMLUListElement, 'clear-edits': HTMLButtonElement,
 *   'model-colours': HTMLInputElement, 'paper': HTMLInputElement, 'warnings': HTMLUListElement,
 *   'message': HTMLTextAreaElement, 'message-on': HTMLSelectElement, 'message-size': HTMLInputElement,
 *   'message-mode': HTMLSelectElement, 'message-position': HTMLSelectElement,
 *   'openings': HTMLInputElement, 'supports': HTMLInputElement, 'openings-box': HTMLDivElement, 'openings-list': HTMLUListElement,
 *   'placement': HTMLDivElement, 'placement-status': HTMLSpanElement,
 *   'placement-stop': HTMLButtonElement, 'placement-retry': HTMLButtonElement,
 *   'placement-list': HTMLUListElement,
 *   'swatch-cut': SVGLineElement, 'swatch-mountain': SVGLineElement,
 *   'swatch-valley': SVGLineElement,
 *   'stat-verdict': HTMLElement, 'verifier-problems': HTMLUListElement,
 *   'timings': HTMLTableElement, 'version': HTMLSpanElement,
 * }} PageElements
 */

/**
 * The element with this id (as `document.getElementById`: the page's markup is fixed, so the
 * scripts do not check for null).
 * @template {string} K
 * @param {K} id
 * @returns {K extends keyof PageElements ? PageElements[K] : HTMLElement}
 */
export function $(id) {
  return /** @type {any} */ (document.getElementById(id));
}

/**
 * A new SVG element with these attributes.
 * @template {keyof SVGElementTagNameMap} T
 * @param {T} tag
 * @param {Record<string, string | number>} attrs
 * @returns {SVGElementTagNameMap[T]}
 */
export function svgEl(tag, attrs) {
  const el = document.createElementNS(SVG_NS, tag);
  for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, String(v));
  return el;
}
