// @ts-check
// The 2D sheet: the print-style SVG with an overlay of the patches, its zoom (wheel) and pan
// (drag), and the highlighted patch.

import { $, SVG_NS } from './dom.js';
import { state, tool } from './state.js';
import { round3 } from './settings.js';
import { showError } from './messages.js';

/** @typedef {import('./pkg/popup.js').CardResult} CardResult */
/** @typedef {import('./state.js').Model} Model */
/** @typedef {[number, number, number, number]} Box A viewBox: x, y, width, height (mm). */

/** The overlay's path of each patch, by patch index. @type {SVGPathElement[]} */
let overlayPaths = [];

/**
 * Parses our own SVG output and keeps only inert SVG (no scripts, handlers or external refs).
 * @param {string} text
 * @returns {SVGSVGElement}
 */
export function parseSvg(text) {
  const doc = new DOMParser().parseFromString(text, 'image/svg+xml');
  const root = doc.documentElement;
  if (doc.getElementsByTagName('parsererror').length || root.localName !== 'svg') {
    throw new Error('the card SVG could not be parsed');
  }
  // An embedded PNG (the colour layer, DESIGN §3.10) is inert; any other image is not kept.
  const PNG = 'data:image/png;base64,';
  const inert = (/** @type {Element} */ el) => el.localName === 'image'
    && [...el.attributes].some((a) => /^(xlink:)?href$/i.test(a.name) && a.value.startsWith(PNG));
  for (const el of [...root.querySelectorAll('script, foreignObject, iframe, image, use')]) if (!inert(el)) el.remove();
  for (const el of [root, ...root.querySelectorAll('*')]) {
    for (const attr of [...el.attributes]) {
      const name = attr.name.toLowerCase();
      const value = attr.value.trim().toLowerCase();
      const href = name === 'href' || name === 'xlink:href';
      if (href && el.localName === 'image' && attr.value.startsWith(PNG)) continue;
      if (name.startsWith('on') || name === 'style' || (href && !value.startsWith('#'))) {
        el.removeAttribute(attr.name);
      }
    }
  }
  return /** @type {SVGSVGElement} */ (/** @type {unknown} */ (document.importNode(root, true)));
}

/**
 * The group of the SVG that holds one kind of line.
 * @param {SVGSVGElement} svg
 * @param {'cut' | 'mountain' | 'valley'} kind
 */
function layerOf(svg, kind) {
  for (const g of svg.querySelectorAll('g')) {
    const names = [g.id, g.getAttribute('class'), g.getAttribute('inkscape:label'), g.getAttribute('data-layer')]
      .filter(Boolean)
      .join(' ')
      .toLowerCase();
    if (names.includes(kind)) return g;
  }
  return null;
}

/** The legend's swatches in the strokes of the SVG's layers. @param {SVGSVGElement} svg */
function updateLegend(svg) {
  for (const kind of /** @type {const} */ (['cut', 'mountain', 'valley'])) {
    const g = layerOf(svg, kind);
    const swatch = $(`swatch-${kind}`);
    if (!g || !swatch) continue;
    const first = g.querySelector('line, path, polyline') ?? g;
    /** @param {string} a */
    const pick = (a) => first.getAttribute(a) ?? g.getAttribute(a);
    const stroke = pick('stroke');
    if (stroke) swatch.setAttribute('stroke', stroke);
    const dash = pick('stroke-dasharray');
    if (dash && dash !== 'none') swatch.setAttribute('stroke-dasharray', dash);
    else swatch.removeAttribute('stroke-dasharray');
  }
}

/** An SVG path of one ring (flattened xy, mm). @param {ArrayLike<number>} ring */
function ringPath(ring) {
  let d = '';
  for (let i = 0; i + 1 < ring.length; i += 2) {
    d += `${i === 0 ? 'M' : 'L'}${ring[i].toFixed(3)} ${ring[i + 1].toFixed(3)}`;
  }
  return d ? `${d}Z` : '';
}

/**
 * Shows the card's print SVG on the sheet, with the patch overlay under its lines and an empty
 * edit layer over them (edit2d.js draws it).
 * @param {CardResult} card
 */
export function show2d(card) {
  const host = $('sheet2d');
  let svg;
  try {
    svg = parseSvg(card.svg.print);
  } catch (err) {
    host.replaceChildren();
    showError(/** @type {Error} */ (err).message);
    return;
  }
  svg.removeAttribute('width');
  svg.removeAttribute('height');
  svg.setAttribute('preserveAspectRatio', 'xMidYMid meet');
  svg.setAttribute('role', 'img');
  svg.classList.add('sheet-svg');
  if (!svg.getAttribute('viewBox')) svg.setAttribute('viewBox', `0 0 ${card.sheet.widthMm} ${card.sheet.heightMm}`);

  const overlay = document.createElementNS(SVG_NS, 'g');
  overlay.setAttribute('class', 'patch-overlay');
  overlayPaths = card.patches.map((p) => {
    const path = document.createElementNS(SVG_NS, 'path');
    path.setAttribute('d', p.outline.map(ringPath).join(''));
    path.setAttribute('fill-rule', 'evenodd');
    path.setAttribute('class', `patch ${p.role} ${p.orientation}`);
    path.dataset.patch = String(p.index);
    overlay.append(path);
    return path;
  });
  // Under the lines, so that the lines stay visible over a highlighted patch; over the colour
  // layer (the model's colours), so that the highlight shows on it.
  const under = [...svg.children].find((c) => c.localName === 'rect' || (c.localName === 'g' && c.id === 'colour'));
  if (under) under.after(overlay);
  else svg.prepend(overlay);
  // Edits and the tools' feedback go over the lines.
  const edits = document.createElementNS(SVG_NS, 'g');
  edits.setAttribute('class', 'edit-layer');
  svg.append(edits);
  host.replaceChildren(svg);
  apply2dView(card);
  updateLegend(svg);
  state.highlight = -1;
}

// Zoom (wheel) and pan (drag; with a tool on, the middle or right button) of the 2D view, kept
// while the same model is edited on the same sheet, so that an edit does not move the view.
/** @type {{ box: Box | null, key: string, model?: Model | null }} */
const view2d = { box: null, key: '' };

/** A new model or sheet shows the whole sheet; otherwise the zoom stays. @param {CardResult} card */
function apply2dView(card) {
  const key = `${card.sheet.widthMm}x${card.sheet.heightMm}`;
  if (view2d.key !== key || view2d.model !== state.shown?.model) {
    view2d.box = null;
    view2d.key = key;
    view2d.model = state.shown?.model;
  }
  set2dBox(view2d.box);
}

/** Shows `box` of the sheet (kept within it; null: the whole sheet). @param {Box | null} box */
function set2dBox(box) {
  const card = state.shown?.card;
  const svg = sheetSvg();
  if (!card || !svg) return;
  const [W, H] = [card.sheet.widthMm, card.sheet.heightMm];
  if (box) {
    const w = Math.min(W, Math.max(W / 50, box[2]));
    const h = (w * H) / W;
    box = w >= W * 0.999 ? null : [Math.min(Math.max(0, box[0]), W - w), Math.min(Math.max(0, box[1]), H - h), w, h];
  }
  view2d.box = box;
  svg.setAttribute('viewBox', (box ?? [0, 0, W, H]).map((v) => round3(v)).join(' '));
  $('fit-2d').disabled = !box;
}

/** The SVG on the sheet, if a card is shown. */
export const sheetSvg = () => /** @type {SVGSVGElement | null} */ ($('sheet2d').querySelector('svg.sheet-svg'));

/**
 * A pointer position in sheet mm (the inline SVG's viewBox), and the size of a pixel there.
 * @param {{ clientX: number, clientY: number }} e
 * @returns {{ mm: [number, number], mmPerPx: number } | null}
 */
export function sheetPoint(e) {
  const svg = sheetSvg();
  const m = svg?.getScreenCTM();
  if (!m) return null;
  const p = new DOMPoint(e.clientX, e.clientY).matrixTransform(m.inverse());
  return { mm: [p.x, p.y], mmPerPx: 1 / Math.hypot(m.a, m.b) };
}

/** @type {SVGPathElement[]} */
let host2dHighlighted = [];

/** Highlights patch `patch` of the overlay (-1: none). @param {number} patch */
export function highlight2d(patch) {
  for (const p of host2dHighlighted) p.classList.remove('hl');
  host2dHighlighted = [];
  if (patch >= 0 && overlayPaths[patch]) {
    overlayPaths[patch].classList.add('hl');
    host2dHighlighted.push(overlayPaths[patch]);
  }
}

/**
 * Wires the sheet's Fit button, zoom and pan, and hovering (without a tool) that highlights
 * the patch under the pointer. Before edit2d.js's handlers: a pan stops the tool seeing the
 * press.
 * @param {{ onHover: (patch: number) => void, onZoom: () => void }} hooks `onHover`: the patch
 *   under the pointer (-1: none); `onZoom`: after a zoom (the tool redraws its marks)
 */
export function attachSheet2d({ onHover, onZoom }) {
  $('fit-2d').addEventListener('click', () => set2dBox(null));

  const host = $('sheet2d');
  host.addEventListener('wheel', (e) => {
    const card = state.shown?.card;
    const at = card && sheetPoint(e);
    if (!card || !at) return;
    e.preventDefault();
    const [W, H] = [card.sheet.widthMm, card.sheet.heightMm];
    const box = view2d.box ?? [0, 0, W, H];
    const unit = e.deltaMode === 1 ? 16 : e.deltaMode === 2 ? 400 : 1;
    const w = Math.min(W, Math.max(W / 50, box[2] * Math.exp(e.deltaY * unit * 0.0015)));
    const f = w / box[2];
    // The point under the pointer stays there.
    set2dBox([at.mm[0] - (at.mm[0] - box[0]) * f, at.mm[1] - (at.mm[1] - box[1]) * f, w, (w * H) / W]);
    onZoom();
  }, { passive: false });
  /** @type {{ id: number, x: number, y: number, box: Box, mmPerPx: number } | null} */
  let pan = null;
  host.addEventListener('contextmenu', (e) => {
    if (view2d.box || tool.kind) e.preventDefault();
  });
  host.addEventListener('pointerdown', (e) => {
    const byButton = e.button === 1 || e.button === 2;
    if (!view2d.box || !(byButton || (e.button === 0 && !tool.kind))) return;
    const at = sheetPoint(e);
    if (!at) return;
    e.preventDefault();
    e.stopImmediatePropagation();
    host.setPointerCapture(e.pointerId);
    pan = { id: e.pointerId, x: e.clientX, y: e.clientY, box: /** @type {Box} */ ([...view2d.box]), mmPerPx: at.mmPerPx };
    host.classList.add('panning');
  });
  host.addEventListener('pointermove', (e) => {
    if (!pan || e.pointerId !== pan.id) return;
    e.stopImmediatePropagation();
    const [x, y, w, h] = pan.box;
    set2dBox([x - (e.clientX - pan.x) * pan.mmPerPx, y - (e.clientY - pan.y) * pan.mmPerPx, w, h]);
  });
  /** @param {PointerEvent} e */
  const end = (e) => {
    if (!pan || e.pointerId !== pan.id) return;
    e.stopImmediatePropagation();
    pan = null;
    host.classList.remove('panning');
  };
  host.addEventListener('pointerup', end);
  host.addEventListener('pointercancel', end);

  host.addEventListener('pointermove', (e) => {
    if (tool.kind) return;
    const t = e.target;
    const patch = t instanceof SVGElement && t.dataset.patch !== undefined ? Number(t.dataset.patch) : -1;
    onHover(patch);
  });
  host.addEventListener('pointerleave', () => onHover(-1));
}
