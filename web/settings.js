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
  'sheet-w', 'sheet-h', 'margin', 'min-feature', 'relief', 'step', 'min-island', 'strict-feature', 'straight-cuts',
  'outlines', 'fit-grid', 'openings', 'supports', 'max-folds', 'preset', 'model-colours', 'paper', 'perforate',
  'message', 'message-on', 'message-position', 'message-size', 'message-mode',
]);

/**
 * Perforated folds for machines without a scoring tool (the generator's `perforate`, DESIGN §6):
 * dash and gap in mm, by the control's value; '' is scored fold lines.
 * @type {Record<'card' | 'heavy' | 'paper', { dashMm: number, gapMm: number }>}
 */
export const PERFORATIONS = {
  card: { dashMm: 1.5, gapMm: 1 },
  heavy: { dashMm: 3, gapMm: 1 },
  paper: { dashMm: 1, gapMm: 1.5 },
};

/**
 * The perforation a control value names, or null (fold lines).
 * @param {string | undefined} v
 */
const perforationOf = (v) => (v && Object.hasOwn(PERFORATIONS, v) ? { ...PERFORATIONS[/** @type {keyof typeof PERFORATIONS} */ (v)] } : null);

/** The paper colour when none is given: white. */
export const WHITE = '#ffffff';

/**
 * The presets for the tool in hand (the generator's `presetOptions`, DESIGN §3.9): the controls
 * each sets. Any of them may be changed after; the preset control then reads 'custom'.
 * @type {Record<'hand' | 'cutter' | 'laser', Record<typeof PRESET_KEYS[number], string>>}
 */
export const PRESETS = {
  hand: { resolution: '128', 'min-feature': '2', relief: '1.5', step: '0', 'min-island': '25', 'strict-feature': 'true', 'straight-cuts': 'true', 'max-folds': '150' },
  cutter: { resolution: '160', 'min-feature': '1', relief: '0', step: '0', 'min-island': '4', 'strict-feature': 'true', 'straight-cuts': 'true', 'max-folds': '600' },
  laser: { resolution: '256', 'min-feature': '0.3', relief: '0', step: '0', 'min-island': '0', 'strict-feature': 'false', 'straight-cuts': 'false', 'max-folds': '' },
};

/** The controls a preset sets. */
const PRESET_KEYS = /** @type {const} */ (['resolution', 'min-feature', 'relief', 'step', 'min-island', 'strict-feature', 'straight-cuts', 'max-folds']);

/**
 * The preset whose settings the controls hold, or 'custom'.
 * @param {Partial<Pick<Controls, typeof PRESET_KEYS[number]>>} c
 * @returns {string}
 */
export function presetOf(c) {
  // A number field compares as a number (empty: none); relief and islands left out are 0, a
  // checkbox left out is off.
  const same = (/** @type {string} */ a, /** @type {string | undefined} */ b, /** @type {string} */ k) => {
    if (k === 'max-folds') return String(a) === String(b ?? '');
    if (k === 'strict-feature' || k === 'straight-cuts') return a === (b ?? 'false');
    return Number(a) === Number(b ?? (k === 'relief' || k === 'step' || k === 'min-island' ? '0' : NaN));
  };
  for (const [name, p] of Object.entries(PRESETS)) {
    if (PRESET_KEYS.every((k) => same(p[k], c[k], k))) return name;
  }
  return 'custom';
}

/** The controls that place the model (the placement search sets them). */
export const PLACEMENT_IDS = /** @type {const} */ (['rotate', 'ground', 'backdrop', 'up-axis']);

/**
 * The placement a newly opened model starts from: turned as its file is, standing on its
 * lowest point against a wall at its rearmost point, the up axis detected ('auto'). The
 * other settings (the preset's N, minimum feature and fold budget) stay as the user set them.
 * @type {Readonly<Record<typeof PLACEMENT_IDS[number], string>>}
 */
export const PLAIN_PLACEMENT = Object.freeze({ rotate: '0', ground: '0', backdrop: '0', 'up-axis': 'auto' });

/** @typedef {typeof CONTROL_IDS[number]} ControlId */
/**
 * The values of the settings controls, as the controls hold them (strings; a checkbox is
 * 'true' or 'false'; 'up-axis' is 'auto', 'y' or 'z').
 * @typedef {Record<ControlId, string>} Controls
 */

/** @typedef {'y' | 'z'} UpAxis */
/** @typedef {import('./pkg/popup.js').PlacementCandidate} PlacementCandidate */

/**
 * Hand edits as the page keeps them: all lists always present. `closedOpenings` holds a point
 * (sheet mm) inside each automatic opening kept closed.
 * @typedef {{ cutouts: [number, number][][], moves: VertexMove[], closedOpenings: [number, number][] }} EditList
 */

/** Sheet presets, portrait, mm. @type {Record<string, [number, number]>} */
export const SHEETS = { a4: [210, 297], a5: [148, 210], a3: [297, 420], letter: [215.9, 279.4] };

/** No edits (frozen: edits are never changed in place, only replaced). @type {EditList} */
export const NO_EDITS = /** @type {EditList} */ (/** @type {unknown} */ (Object.freeze({ cutouts: Object.freeze([]), moves: Object.freeze([]), closedOpenings: Object.freeze([]) })));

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
 * The up axis the controls ask for: 'auto' is the axis the placement search detected for the
 * model (`detected`), else Y (what glTF says).
 * @param {string} control the 'up-axis' control
 * @param {UpAxis | null | undefined} [detected]
 * @returns {UpAxis}
 */
export const upAxisOf = (control, detected) => (control === 'z' || control === 'y' ? control : detected ?? 'y');

/**
 * The generator's options that the controls set; `detected` resolves the 'auto' up axis.
 * @param {Controls} c
 * @param {UpAxis | null} [detected]
 */
export function toOptions(c, detected) {
  const [w, h] = sheetSize(c);
  return {
    resolution: Number(c.resolution),
    rotateDeg: Number(c.rotate),
    ground: Number(c.ground),
    backdrop: Number(c.backdrop),
    smoothing: Number(c.smoothing),
    upAxis: upAxisOf(c['up-axis'], detected),
    sheetWidthMm: w,
    sheetHeightMm: h,
    marginMm: Number(c.margin),
    minFeatureMm: Number(c['min-feature']),
    reliefMm: Number(c.relief ?? 0),
    stepMm: Number(c.step ?? 0),
    minIslandMm2: Number(c['min-island'] ?? 0),
    strictFeature: c['strict-feature'] === 'true',
    straightCuts: c['straight-cuts'] === 'true',
    outlines: c.outlines !== 'false',
    fitGrid: c['fit-grid'] === 'true',
    openings: c.openings !== 'false',
    supports: c.supports !== 'false',
    maxFolds: c['max-folds'] === undefined || c['max-folds'] === '' ? null : Number(c['max-folds']),
    colour: c['model-colours'] !== 'false',
    paper: /^#[0-9a-fA-F]{6}$/.test(c.paper ?? '') ? c.paper.toLowerCase() : WHITE,
    perforate: perforationOf(c.perforate),
    message: c.message ?? '',
    messageOn: /** @type {'ground' | 'backdrop'} */ (c['message-on'] === 'backdrop' ? 'backdrop' : 'ground'),
    messagePosition: /** @type {'edge' | 'fold'} */ (c['message-position'] === 'fold' ? 'fold' : 'edge'),
    messageSize: c['message-size'] === undefined || c['message-size'] === '' ? 6 : Number(c['message-size']),
    messageMode: /** @type {'print' | 'stencil'} */ (c['message-mode'] === 'stencil' ? 'stencil' : 'print'),
  };
}

/**
 * The options of a run: `base` (the card on screen: keeps options no control shows, such as
 * limits), then the controls (`detected` resolves the 'auto' up axis), then the edits.
 * @param {Controls} controls
 * @param {EditList} edits
 * @param {GenerateOptions | null | undefined} base
 * @param {UpAxis | null} [detected]
 * @returns {GenerateOptions}
 */
export function runOptions(controls, edits, base, detected) {
  /** @type {GenerateOptions} */
  const o = { ...(base ?? {}) };
  delete o.edits;
  Object.assign(o, toOptions(controls, detected));
  o.edits = { cutouts: [...edits.cutouts], moves: [...edits.moves], closedOpenings: [...(edits.closedOpenings ?? [])] };
  return o;
}

/**
 * The controls that show `options` (a project's): the sheet becomes a preset when it is one.
 * `defaults` fills in what `options` leaves out (the generator's `defaultOptions()`), but for
 * the up axis: none given is 'auto'.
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
  /** @type {Omit<Controls, 'preset'>} */
  const c = {
    resolution: String(d.resolution),
    rotate: String(d.rotateDeg),
    ground: String(d.ground),
    backdrop: String(d.backdrop),
    smoothing: String(d.smoothing),
    'up-axis': options.upAxis === 'y' || options.upAxis === 'z' ? options.upAxis : 'auto',
    sheet,
    orientation: w > h ? 'landscape' : 'portrait',
    'sheet-w': String(w),
    'sheet-h': String(h),
    margin: String(d.marginMm),
    'min-feature': String(d.minFeatureMm),
    relief: String(d.reliefMm ?? 0),
    step: String(d.stepMm ?? 0),
    'min-island': String(d.minIslandMm2 ?? 0),
    'strict-feature': String(d.strictFeature === true),
    'straight-cuts': String(d.straightCuts === true),
    outlines: String(d.outlines !== false),
    'fit-grid': String(d.fitGrid === true),
    openings: String(d.openings !== false),
    supports: String(d.supports !== false),
    'max-folds': d.maxFolds == null ? '' : String(d.maxFolds),
    'model-colours': String(d.colour !== false),
    paper: typeof d.paper === 'string' && /^#[0-9a-fA-F]{6}$/.test(d.paper) ? d.paper.toLowerCase() : WHITE,
    perforate: Object.entries(PERFORATIONS).find(([, p]) => d.perforate?.dashMm === p.dashMm && d.perforate?.gapMm === p.gapMm)?.[0] ?? '',
    message: typeof d.message === 'string' ? d.message : '',
    'message-on': d.messageOn === 'backdrop' ? 'backdrop' : 'ground',
    // A distance in mm (the command line's, JS) is shown as the free edge it is measured from.
    'message-position': d.messagePosition === 'fold' ? 'fold' : 'edge',
    'message-size': String(d.messageSize ?? 6),
    'message-mode': d.messageMode === 'stencil' ? 'stencil' : 'print',
  };
  return { ...c, preset: presetOf(c) };
}

/**
 * The edits in `options`, all lists present.
 * @param {GenerateOptions | null | undefined} options
 * @returns {EditList}
 */
export function editsOf(options) {
  const e = options?.edits ?? {};
  return { cutouts: e.cutouts ?? [], moves: e.moves ?? [], closedOpenings: e.closedOpenings ?? [] };
}

/** @param {EditList} e */
export const hasEdits = (e) => e.cutouts.length > 0 || e.moves.length > 0 || (e.closedOpenings ?? []).length > 0;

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
    closedOpenings: (edits.closedOpenings ?? []).map(map),
  };
}

// ---------------------------------------------------------------------------------------------
// Placement: rotation, ground, backdrop and up axis, as the search proposes them.

/** A rotation in degrees as the slider shows it: (-180, 180]. @param {number} deg */
export function sliderDeg(deg) {
  const r = ((Math.round(deg * 1000) / 1000) % 360 + 360) % 360;
  return r > 180 ? r - 360 : r;
}

/**
 * The placement controls for `candidate`: its rotation (as the slider shows it), ground and
 * backdrop; the up axis 'auto' when the candidate's is the detected one.
 * @param {Pick<PlacementCandidate, 'rotateDeg' | 'ground' | 'backdrop' | 'upAxis'>} candidate
 * @param {UpAxis | null | undefined} detected
 * @returns {Pick<Controls, typeof PLACEMENT_IDS[number]>}
 */
export function candidateControls(candidate, detected) {
  return {
    rotate: String(sliderDeg(candidate.rotateDeg)),
    ground: String(round3(candidate.ground)),
    backdrop: String(round3(candidate.backdrop)),
    'up-axis': candidate.upAxis === detected ? 'auto' : candidate.upAxis,
  };
}

/**
 * Whether options `a` and `b` place the model the same way (rotation modulo 360°).
 * @param {Pick<GenerateOptions, 'rotateDeg' | 'ground' | 'backdrop' | 'upAxis'>} a
 * @param {Pick<GenerateOptions, 'rotateDeg' | 'ground' | 'backdrop' | 'upAxis'>} b
 */
export function samePlacement(a, b) {
  const turn = Math.abs(sliderDeg(Number(a.rotateDeg ?? 0) - Number(b.rotateDeg ?? 0)));
  return turn < 0.05 && Math.abs(Number(a.ground ?? 0) - Number(b.ground ?? 0)) < 1e-6
    && Math.abs(Number(a.backdrop ?? 0) - Number(b.backdrop ?? 0)) < 1e-6 && (a.upAxis ?? 'y') === (b.upAxis ?? 'y');
}

/**
 * Whether the placement controls of `a` and `b` are the same (the user has not touched them).
 * @param {Controls} a
 * @param {Controls} b
 */
export const samePlacementControls = (a, b) => PLACEMENT_IDS.every((id) => a[id] === b[id]);

/**
 * A short label of a candidate: rotation, backdrop, ground and its view deviation.
 * @param {Pick<PlacementCandidate, 'rotateDeg' | 'ground' | 'backdrop' | 'view'>} c
 */
export function candidateLabel(c) {
  return `${sliderDeg(c.rotateDeg)}° · backdrop ${c.backdrop.toFixed(2)} · ground ${c.ground.toFixed(2)} · ${c.view.meanMm.toFixed(1)} mm`;
}
