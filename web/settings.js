// @ts-check
// Settings: the controls as a plain object of strings, and the options the generator takes.
// Pure: no DOM, so that node:test can check it (tests/unit/settings.test.mjs).

/** @typedef {import('./pkg/popup.js').GenerateOptions} GenerateOptions */
/** @typedef {import('./pkg/popup.js').VertexMove} VertexMove */
/** @typedef {import('./pkg/popup.js').LatticeFrame} LatticeFrame */
/** @typedef {import('./pkg/popup.js').CardResult} CardResult */

/** The ids of the settings controls, which are also the keys of {@link Controls}. */
export const CONTROL_IDS = /** @type {const} */ ([
  'resolution', 'rotate', 'ground', 'backdrop', 'smoothing', 'up-axis', 'sheet', 'orientation',
  'sheet-w', 'sheet-h', 'margin', 'min-feature',
]);

/** @typedef {typeof CONTROL_IDS[number]} ControlId */
/** The values of the settings controls, as the controls hold them (strings). @typedef {Record<ControlId, string>} Controls */

/**
 * Hand edits as the page keeps them: both lists always present.
 * @typedef {{ cutouts: [number, number][][], moves: VertexMove[] }} EditList
 */

/** Sheet presets, portrait, mm. @type {Record<string, [number, number]>} */
export const SHEETS = { a4: [210, 297], a5: [148, 210], a3: [297, 420], letter: [215.9, 279.4] };

/** No edits (frozen: edits are never changed in place, only replaced). @type {EditList} */
export const NO_EDITS = /** @type {EditList} */ (/** @type {unknown} */ (Object.freeze({ cutouts: Object.freeze([]), moves: Object.freeze([]) })));

/** @param {number} a @param {number} b */
export const near = (a, b) => Math.abs(a - b) < 0.05;

/** Rounded to a thousandth (a micrometre, for mm). @param {number} v */
export const round3 = (v) => Math.round(v * 1000) / 1000;

/**
 * The sheet's width and height in mm, turned to the orientation.
 * @param {Pick<Controls, 'sheet' | 'sheet-w' | 'sheet-h' | 'orientation'>} c
 * @returns {[number, number]}
 */
export function sheetSize(c) {
  let [w, h] = c.sheet === 'custom' ? [Number(c['sheet-w']), Number(c['sheet-h'])] : SHEETS[c.sheet];
  const landscape = c.orientation === 'landscape';
  if ((landscape && w < h) || (!landscape && w > h)) [w, h] = [h, w];
  return [w, h];
}

/**
 * The generator's options that the controls set.
 * @param {Controls} c
 */
export function toOptions(c) {
  const [w, h] = sheetSize(c);
  return {
    resolution: Number(c.resolution),
    rotateDeg: Number(c.rotate),
    ground: Number(c.ground),
    backdrop: Number(c.backdrop),
    smoothing: Number(c.smoothing),
    upAxis: /** @type {GenerateOptions['upAxis']} */ (c['up-axis']),
    sheetWidthMm: w,
    sheetHeightMm: h,
    marginMm: Number(c.margin),
    minFeatureMm: Number(c['min-feature']),
  };
}

/**
 * The options of a run: `base` (the card on screen: keeps options no control shows, such as
 * limits), then the controls, then the edits.
 * @param {Controls} controls
 * @param {EditList} edits
 * @param {GenerateOptions | null | undefined} base
 * @returns {GenerateOptions}
 */
export function runOptions(controls, edits, base) {
  /** @type {GenerateOptions} */
  const o = { ...(base ?? {}) };
  delete o.edits;
  Object.assign(o, toOptions(controls));
  o.edits = { cutouts: [...edits.cutouts], moves: [...edits.moves] };
  return o;
}

/**
 * The controls that show `options` (a project's): the sheet becomes a preset when it is one.
 * `defaults` fills in what `options` leaves out (the generator's `defaultOptions()`).
 * @param {GenerateOptions} options
 * @param {GenerateOptions} [defaults]
 * @returns {Controls}
 */
export function controlsFromOptions(options, defaults = {}) {
  const d = { ...defaults, ...options };
  const w = Number(d.sheetWidthMm);
  const h = Number(d.sheetHeightMm);
  let sheet = 'custom';
  for (const [name, [a, b]] of Object.entries(SHEETS)) {
    if ((near(a, w) && near(b, h)) || (near(a, h) && near(b, w))) sheet = name;
  }
  return {
    resolution: String(d.resolution),
    rotate: String(d.rotateDeg),
    ground: String(d.ground),
    backdrop: String(d.backdrop),
    smoothing: String(d.smoothing),
    'up-axis': String(d.upAxis),
    sheet,
    orientation: w > h ? 'landscape' : 'portrait',
    'sheet-w': String(w),
    'sheet-h': String(h),
    margin: String(d.marginMm),
    'min-feature': String(d.minFeatureMm),
  };
}

/**
 * The edits in `options`, both lists present.
 * @param {GenerateOptions | null | undefined} options
 * @returns {EditList}
 */
export function editsOf(options) {
  const e = options?.edits ?? {};
  return { cutouts: e.cutouts ?? [], moves: e.moves ?? [] };
}

/** @param {EditList} e */
export const hasEdits = (e) => e.cutouts.length > 0 || e.moves.length > 0;

/**
 * Edits are in sheet millimetres. When only the sheet or its margin changes, the grid stays
 * and the card is scaled and re-centred: the edits follow it, so they stay on the same cells.
 * `shown` is the card on screen and the options that made it; `sheetFrame` is the generator's
 * (`LatticeFrame` of a grid on a sheet).
 * @param {EditList} edits
 * @param {Controls} controls
 * @param {{ options: GenerateOptions, card: CardResult | null } | null | undefined} shown
 * @param {((nx: number, ny: number, nz: number, widthMm: number, heightMm: number, marginMm: number) => LatticeFrame) | undefined} sheetFrame
 * @returns {EditList}
 */
export function followSheet(edits, controls, shown, sheetFrame) {
  if (!shown || !hasEdits(edits) || !sheetFrame) return edits;
  const o = toOptions(controls);
  const was = shown.options;
  if (near(o.sheetWidthMm, /** @type {number} */ (was.sheetWidthMm)) && near(o.sheetHeightMm, /** @type {number} */ (was.sheetHeightMm)) && o.marginMm === was.marginMm) return edits;
  let to;
  try {
    const g = /** @type {CardResult} */ (shown.card).stats.grid;
    to = sheetFrame(g.nx, g.ny, g.nz, o.sheetWidthMm, o.sheetHeightMm, o.marginMm);
  } catch {
    return edits;
  }
  const from = /** @type {CardResult} */ (shown.card).frame;
  if (!(to?.mmPerCell > 0) || !(from?.mmPerCell > 0)) return edits;
  /** @param {[number, number]} p @returns {[number, number]} */
  const map = ([x, y]) => [
    round3(to.originMm[0] + ((x - from.originMm[0]) / from.mmPerCell) * to.mmPerCell),
    round3(to.originMm[1] + ((y - from.originMm[1]) / from.mmPerCell) * to.mmPerCell),
  ];
  return {
    cutouts: edits.cutouts.map((poly) => poly.map(map)),
    moves: edits.moves.map((m) => ({ ...m, toMm: map(m.toMm) })),
  };
}
