// @ts-check
// State: what the page's modules share (the generator, the renderer, the card on screen, the
// history, the 2D tool), and the types they agree on. No DOM at import time.

import { createHistory } from './history.js';

/** @typedef {typeof import('./pkg-webgl/popup_webgl.js')} PopupModule */
/** @typedef {import('./pkg-webgl/popup_webgl.js').Renderer} Renderer */
/** @typedef {import('./pkg/popup.js').CardResult} CardResult */
/** @typedef {import('./pkg/popup.js').InputFile} InputFile */
/** @typedef {import('./pkg/popup.js').GenerateOptions} GenerateOptions */
/** @typedef {import('./settings.js').Controls} Controls */
/** @typedef {import('./settings.js').EditList} EditList */
/** @typedef {import('./generator.js').Generator} Generator */

/**
 * A model: its name and its files (null: the built-in sample), and the up axis the placement
 * search detected (once it has). Runs compare models by identity: the same object is the same
 * model.
 * @typedef {{ name: string, files: InputFile[] | null, detectedUp?: 'y' | 'z' }} Model
 */

/**
 * A card on screen and how it was made; also a state of the history.
 * @typedef {{ model: Model, controls: Controls, edits: EditList, options: GenerateOptions, card: CardResult, ms: number }} Shown
 */

/**
 * A state of the history: a {@link Shown} whose card may have been dropped (null) to save
 * memory; it is regenerated when visited.
 * @typedef {Omit<Shown, 'card'> & { card: CardResult | null }} HistoryEntry
 */

/** @typedef {[number, number]} Point A point on the sheet, mm. */

/**
 * A lattice vertex picked by the vertex tool: (col, row), where it is on the sheet, and
 * whether it is on a cut line (only those can move).
 * @typedef {{ col: number, row: number, at: Point, onCut: boolean }} PickedVertex
 */

/**
 * A press of the 2D tool: where it started and is now (mm and client pixels), whether it has
 * moved far enough to be a drag, and the vertex it holds (vertex tool).
 * @typedef {{ id: number, start: Point, now: Point, x: number, y: number, moved: boolean, mmPerPx: number, vertex?: PickedVertex | null }} ToolDrag
 */

/** @typedef {'cutout' | 'vertex'} ToolKind */

/** The built-in sample: the procedural temple. @type {Model} */
export const SAMPLE = { name: 'Sample: temple', files: null };

export const state = {
  /** The wasm module, once loaded. @type {PopupModule | null} */
  popup: null,
  /** @type {Generator | null} */
  generator: null,
  /** The 3D view, or null without one. @type {Renderer | null} */
  renderer: null,
  backendName: '',
  triedWebGl2: false,
  // What is on screen: the model, the controls that made the card, and the card.
  /** @type {Shown | null} */
  shown: null,
  // The model the next run uses (the shown one, or one just dropped).
  /** @type {Model | null} */
  model: null,
  runSeq: 0,
  angle: 90,
  playing: false,
  highlight: -1,
  /** @type {import('./history.js').History<HistoryEntry>} */
  history: createHistory(),
  planesMode: false,
};

/**
 * The 2D view's editing tool: which one is on, the press in progress, the polygon being
 * drawn, and where the pointer hovers.
 * @type {{ kind: ToolKind | null, drag: ToolDrag | null, poly: Point[], hover?: Point | null }}
 */
export const tool = { kind: null, drag: null, poly: [] };

/**
 * For tests and for the console: `window.__popup`, the card on screen and how it was made.
 */
export function exposeState() {
  /** @type {Window & { __popup?: object }} */ (window).__popup = {
    get card() {
      return state.shown?.card ?? null;
    },
    get options() {
      return state.shown?.options ?? null;
    },
    get edits() {
      return state.shown?.edits ?? null;
    },
    get history() {
      return { index: state.history.index, length: state.history.entries.length };
    },
    /** The worker's wasm memory: after its last job, the peak of all workers, restarts for size. */
    get worker() {
      return state.generator ? { ...state.generator.memory } : null;
    },
  };
}
