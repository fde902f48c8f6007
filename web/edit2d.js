// @ts-check
// Editing in the 2D view: cut-outs and moved cut-line vertices. Every edit makes a new card,
// which the generator verifies; a refused edit leaves the card on screen as it was.

import { $, svgEl } from './dom.js';
import { state, tool } from './state.js';
import { NO_EDITS, round3 } from './settings.js';
import { runGenerator } from './run.js';
import { sheetPoint, sheetSvg } from './sheet2d.js';
import { setHighlight } from './highlight.js';

/** @typedef {import('./state.js').EditList} EditList */
/** @typedef {import('./state.js').Point} Point */
/** @typedef {import('./state.js').PickedVertex} PickedVertex */
/** @typedef {import('./state.js').ToolKind} ToolKind */
/** @typedef {import('./state.js').ToolDrag} ToolDrag */
/** @typedef {import('./pkg/popup.js').CardResult} CardResult */
/** @typedef {import('./pkg/popup.js').CutVertices} CutVertices */
/** @typedef {import('./pkg/popup.js').Opening} Opening */

/** @type {Record<ToolKind, string>} */
const TOOL_HINTS = {
  cutout: 'Drag a rectangle, or click points and double-click to close a polygon. Esc cancels.',
  vertex: 'Drag a vertex of a cut line (dots); it stays within its safe zone.',
};

/** Turns tool `kind` on, or off when it is on. @param {ToolKind} kind */
function setTool(kind) {
  tool.kind = tool.kind === kind ? null : kind;
  tool.drag = null;
  tool.poly = [];
  $('tool-cutout').setAttribute('aria-pressed', String(tool.kind === 'cutout'));
  $('tool-vertex').setAttribute('aria-pressed', String(tool.kind === 'vertex'));
  $('sheet2d').dataset.tool = tool.kind ?? '';
  $('tool-hint').textContent = tool.kind ? TOOL_HINTS[tool.kind] : '';
  if (tool.kind) setHighlight(-1);
  drawEdits();
}

/** Drops the drag or the polygon in progress (Esc, or another state of the history). */
export function cancelToolGesture() {
  if (!tool.drag && tool.poly.length === 0) return;
  tool.drag = null;
  tool.poly = [];
  drawTool();
}

/** @param {Point[]} poly */
const pointsAttr = (poly) => poly.map(([x, y]) => `${x.toFixed(3)},${y.toFixed(3)}`).join(' ');

/** The edits of the card on screen, drawn over it, then the tool's own marks. */
export function drawEdits() {
  const layer = sheetSvg()?.querySelector('.edit-layer');
  if (!layer) return;
  const shown = state.shown;
  const edits = shown?.edits ?? NO_EDITS;
  /** @type {SVGElement[]} */
  const kids = [];
  // The automatic openings: dashed boxes, under the cut-outs.
  (shown?.card?.openings ?? []).forEach((o, k) => {
    const [x0, y0, x1, y1] = o.bboxMm;
    kids.push(svgEl('rect', { class: 'opening', 'data-opening': k, x: x0, y: y0, width: x1 - x0, height: y1 - y0 }));
  });
  edits.cutouts.forEach((poly, k) => {
    kids.push(svgEl('polygon', { class: 'cutout', 'data-cutout': k, points: pointsAttr(poly) }));
  });
  const cv = shown?.card?.cutVertices;
  if (cv && edits.moves.length) {
    for (const mv of edits.moves) {
      const j = cutVertexIndex(cv, mv.col, mv.row);
      if (j < 0) continue;
      kids.push(svgEl('circle', { class: 'moved', cx: cv.positionsMm[2 * j], cy: cv.positionsMm[2 * j + 1], r: 1 }));
    }
  }
  if (tool.kind === 'vertex' && cv) {
    // Every movable vertex as a dot, in one path.
    const r = Math.min(0.6, 0.3 * /** @type {NonNullable<typeof shown>} */ (shown).card.frame.mmPerCell);
    let d = '';
    for (let j = 0; j < cv.onFold.length; j++) {
      const x = cv.positionsMm[2 * j];
      const y = cv.positionsMm[2 * j + 1];
      d += `M${(x - r).toFixed(2)} ${y.toFixed(2)}a${r} ${r} 0 1 0 ${2 * r} 0a${r} ${r} 0 1 0 ${-2 * r} 0`;
    }
    kids.push(svgEl('path', { class: 'cut-vertices', d }));
  }
  const toolLayer = svgEl('g', { class: 'tool-layer' });
  kids.push(toolLayer);
  layer.replaceChildren(...kids);
  drawTool();
}

/** The index of lattice vertex (col, row) among the cut vertices, or -1. @param {CutVertices} cv @param {number} col @param {number} row */
function cutVertexIndex(cv, col, row) {
  for (let j = 0; j < cv.onFold.length; j++) {
    if (cv.lattice[2 * j] === col && cv.lattice[2 * j + 1] === row) return j;
  }
  return -1;
}

/** The rubber band, the polygon being drawn, or the vertex being dragged. */
export function drawTool() {
  const g = sheetSvg()?.querySelector('.tool-layer');
  if (!g) return;
  /** @type {SVGElement[]} */
  const kids = [];
  const d = tool.drag;
  if (tool.kind === 'cutout') {
    if (d?.moved) {
      const [x0, y0] = d.start;
      const [x1, y1] = d.now;
      kids.push(svgEl('rect', { class: 'rubber', x: Math.min(x0, x1), y: Math.min(y0, y1), width: Math.abs(x1 - x0), height: Math.abs(y1 - y0) }));
    }
    if (tool.poly.length) {
      const pts = d && !d.moved ? tool.poly : [...tool.poly, ...(tool.hover ? [tool.hover] : [])];
      kids.push(svgEl('polyline', { class: 'rubber', points: pointsAttr(pts) }));
      for (const [x, y] of tool.poly) kids.push(svgEl('circle', { class: 'poly-point', cx: x, cy: y, r: 0.8 }));
    }
  } else if (tool.kind === 'vertex' && d?.vertex) {
    const [x, y] = d.vertex.at;
    kids.push(svgEl('circle', { class: `picked${d.vertex.onCut ? '' : ' off-cut'}`, cx: x, cy: y, r: 1.2 }));
    if (d.moved) {
      kids.push(svgEl('line', { class: 'rubber', x1: x, y1: y, x2: d.now[0], y2: d.now[1] }));
      kids.push(svgEl('circle', { class: 'picked target', cx: d.now[0], cy: d.now[1], r: 0.8 }));
    }
  }
  g.replaceChildren(...kids);
}

/**
 * The lattice vertex a press at `p` (mm) picks: the nearest cut-line vertex when one is near,
 * else the lattice vertex under the pointer (which the generator refuses to move, saying why).
 * @param {Point} p
 * @param {number} mmPerPx
 * @returns {PickedVertex | null}
 */
function pickVertex(p, mmPerPx) {
  const card = /** @type {NonNullable<typeof state.shown>} */ (state.shown).card;
  const cv = card.cutVertices;
  const k = card.frame.mmPerCell;
  const [ox, oy] = card.frame.originMm;
  let best = -1;
  let bestD = Infinity;
  for (let j = 0; j < cv.onFold.length; j++) {
    const d = Math.hypot(cv.positionsMm[2 * j] - p[0], cv.positionsMm[2 * j + 1] - p[1]);
    if (d < bestD) [best, bestD] = [j, d];
  }
  if (best >= 0 && bestD <= Math.max(0.75 * k, 10 * mmPerPx)) {
    return { col: cv.lattice[2 * best], row: cv.lattice[2 * best + 1], at: [cv.positionsMm[2 * best], cv.positionsMm[2 * best + 1]], onCut: true };
  }
  const col = Math.round((p[0] - ox) / k);
  const row = Math.round((p[1] - oy) / k);
  const g = card.stats.grid;
  if (col < 0 || col > g.nx || row < -g.nz || row > g.ny) return null;
  return { col, row, at: [ox + col * k, oy + row * k], onCut: false };
}

/** Makes the card on screen again with `edits`. @param {EditList} edits */
function runEdit(edits) {
  if (!state.shown) return Promise.resolve(false);
  return runGenerator(state.shown.model, { edits });
}

/** @param {Point[]} poly */
function addCutout(poly) {
  const e = /** @type {NonNullable<typeof state.shown>} */ (state.shown).edits;
  return runEdit({ ...e, cutouts: [...e.cutouts, poly.map(([x, y]) => /** @type {Point} */ ([round3(x), round3(y)]))] });
}

/** @param {PickedVertex} v @param {Point} to */
function moveVertex(v, to) {
  const e = /** @type {NonNullable<typeof state.shown>} */ (state.shown).edits;
  const moves = e.moves.filter((m) => m.col !== v.col || m.row !== v.row);
  moves.push({ col: v.col, row: v.row, toMm: [round3(to[0]), round3(to[1])] });
  return runEdit({ ...e, moves });
}

/** Keeps automatic opening `o` closed (its anchor goes into the edits). @param {Opening} o */
function closeOpening(o) {
  const e = /** @type {NonNullable<typeof state.shown>} */ (state.shown).edits;
  const at = /** @type {Point} */ ([round3(o.anchorMm[0]), round3(o.anchorMm[1])]);
  return runEdit({ ...e, closedOpenings: [...e.closedOpenings, at] });
}

function commitPolygon() {
  const poly = tool.poly;
  tool.poly = [];
  drawTool();
  if (poly.length >= 3) addCutout(poly);
}

/**
 * A list item with a label and a × button that removes what it names.
 * @param {string} label
 * @param {string} title
 * @param {() => void} remove
 * @param {Record<string, number>} attrs its data- attributes
 * @param {string} [verb] what the button does, for its accessible name
 */
function listItem(label, title, remove, attrs, verb = 'Remove') {
  const li = document.createElement('li');
  for (const [k, v] of Object.entries(attrs)) li.dataset[k] = String(v);
  const span = document.createElement('span');
  span.textContent = label;
  span.title = title;
  const x = document.createElement('button');
  x.type = 'button';
  x.className = 'remove';
  x.textContent = '×';
  x.setAttribute('aria-label', `${verb} ${label.toLowerCase()}`);
  x.addEventListener('click', remove);
  li.append(span, x);
  return li;
}

/** Highlights the mark `selector` of the sheet while the pointer is over `li`. @param {HTMLLIElement} li @param {string} selector */
function markOnHover(li, selector) {
  /** @param {boolean} on */
  const mark = (on) => sheetSvg()?.querySelector(selector)?.classList.toggle('hl', on);
  li.addEventListener('pointerenter', () => mark(true));
  li.addEventListener('pointerleave', () => mark(false));
}

/**
 * The automatic openings of `card` under the 2D view, each with a button that keeps it closed
 * (an edit: undo opens it again).
 * @param {CardResult | null | undefined} card
 */
export function showOpeningsList(card) {
  const openings = card?.openings ?? [];
  const items = openings.map((o, k) => {
    const [x0, y0, x1, y1] = o.bboxMm;
    const li = listItem(`Opening ${k + 1}`, `${(x1 - x0).toFixed(1)} × ${(y1 - y0).toFixed(1)} mm, ${o.areaMm2.toFixed(0)} mm², ${o.faces} faces; × keeps it closed`, () => {
      closeOpening(o);
    }, { opening: k }, 'Close');
    markOnHover(li, `.opening[data-opening="${k}"]`);
    return li;
  });
  $('openings-list').replaceChildren(...items);
  $('openings-box').hidden = items.length === 0;
}

/**
 * The list of edits under the 2D view, each with a button that removes it.
 * @param {EditList} edits
 */
export function showEditsList(edits) {
  /** @type {HTMLLIElement[]} */
  const items = [];
  /**
   * @param {string} label
   * @param {string} title
   * @param {() => void} remove
   * @param {Record<string, number>} attrs
   */
  const item = (label, title, remove, attrs) => {
    const li = listItem(label, title, remove, attrs);
    items.push(li);
    return li;
  };
  const closed = edits.closedOpenings ?? [];
  /** @param {Partial<EditList>} over */
  const without = (over) => runEdit({ cutouts: edits.cutouts, moves: edits.moves, closedOpenings: closed, ...over });
  edits.cutouts.forEach((poly, k) => {
    const xs = poly.map((p) => p[0]);
    const ys = poly.map((p) => p[1]);
    const size = `${(Math.max(...xs) - Math.min(...xs)).toFixed(1)} × ${(Math.max(...ys) - Math.min(...ys)).toFixed(1)} mm`;
    const li = item(`Cut-out ${k + 1}`, `${poly.length} points, ${size}`, () => {
      without({ cutouts: edits.cutouts.filter((_, j) => j !== k) });
    }, { cutout: k });
    markOnHover(li, `.cutout[data-cutout="${k}"]`);
  });
  edits.moves.forEach((m, k) => {
    item(`Vertex ${m.col}, ${m.row}`, `moved to ${m.toMm[0].toFixed(1)}, ${m.toMm[1].toFixed(1)} mm`, () => {
      without({ moves: edits.moves.filter((_, j) => j !== k) });
    }, { move: k });
  });
  closed.forEach((p, k) => {
    item(`Closed opening ${k + 1}`, `an automatic opening kept closed (at ${p[0].toFixed(1)}, ${p[1].toFixed(1)} mm); × opens it again`, () => {
      without({ closedOpenings: closed.filter((_, j) => j !== k) });
    }, { closed: k });
  });
  $('edits-list').replaceChildren(...items);
  $('edits').hidden = items.length === 0;
}

/**
 * Wires the tool buttons, the tools' pointer handlers on the sheet (after sheet2d.js's, which
 * take presses that pan) and Clear edits.
 */
export function attachEdit2d() {
  $('tool-cutout').addEventListener('click', () => setTool('cutout'));
  $('tool-vertex').addEventListener('click', () => setTool('vertex'));

  const host = $('sheet2d');
  const DRAG_PX = 4;
  host.addEventListener('pointerdown', (e) => {
    if (!tool.kind || e.button !== 0 || !state.shown) return;
    const at = sheetPoint(e);
    if (!at) return;
    e.preventDefault();
    host.setPointerCapture(e.pointerId);
    /** @type {ToolDrag} */
    const drag = { id: e.pointerId, start: at.mm, now: at.mm, x: e.clientX, y: e.clientY, moved: false, mmPerPx: at.mmPerPx };
    if (tool.kind === 'vertex') {
      drag.vertex = pickVertex(at.mm, at.mmPerPx);
      if (!drag.vertex) return;
    }
    tool.drag = drag;
    drawTool();
  });
  host.addEventListener('pointermove', (e) => {
    if (!tool.kind) return;
    const at = sheetPoint(e);
    if (!at) return;
    const d = tool.drag;
    if (d && d.id === e.pointerId) {
      d.now = at.mm;
      if (Math.hypot(e.clientX - d.x, e.clientY - d.y) > DRAG_PX) d.moved = true;
    } else {
      tool.hover = at.mm;
    }
    drawTool();
  });
  /** @param {PointerEvent} e */
  const finish = (e) => {
    const d = tool.drag;
    if (!d || d.id !== e.pointerId) return;
    tool.drag = null;
    if (tool.kind === 'cutout') {
      if (d.moved) {
        const [x0, y0] = d.start;
        const [x1, y1] = d.now;
        tool.poly = [];
        drawTool();
        addCutout([[Math.min(x0, x1), Math.min(y0, y1)], [Math.max(x0, x1), Math.min(y0, y1)], [Math.max(x0, x1), Math.max(y0, y1)], [Math.min(x0, x1), Math.max(y0, y1)]]);
        return;
      }
      // A click: a point of a polygon; a click on its first point closes it.
      const close = 6 * d.mmPerPx;
      const first = tool.poly[0];
      const last = tool.poly[tool.poly.length - 1];
      if (tool.poly.length >= 3 && Math.hypot(d.now[0] - first[0], d.now[1] - first[1]) < close) {
        commitPolygon();
        return;
      }
      if (!last || Math.hypot(d.now[0] - last[0], d.now[1] - last[1]) > 1.5 * d.mmPerPx) tool.poly.push(d.now);
      drawTool();
    } else if (tool.kind === 'vertex') {
      drawTool();
      if (d.moved) moveVertex(/** @type {PickedVertex} */ (d.vertex), d.now);
    }
  };
  host.addEventListener('pointerup', finish);
  host.addEventListener('pointercancel', () => {
    tool.drag = null;
    drawTool();
  });
  host.addEventListener('dblclick', (e) => {
    if (tool.kind !== 'cutout') return;
    e.preventDefault();
    if (tool.poly.length >= 3) commitPolygon();
  });
  host.addEventListener('pointerleave', () => {
    tool.hover = null;
    if (!tool.drag) drawTool();
  });

  $('clear-edits').addEventListener('click', () => runEdit({ cutouts: [], moves: [], closedOpenings: [] }));
}
