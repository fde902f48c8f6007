// @ts-check
// Projects: one JSON file with the model, the settings and the edits (`.popup.json`).
// Pure: no DOM (tests/unit/project.test.mjs).
//
//   {"format": "popup-project", "version": 1,
//    "model": {"sample": true} | {"files": [{"name": "x.glb", "base64": "…"}]},
//    "options": {…, "openings": true, "colour": true, "paper": "#ffffff",
//                "edits": {"cutouts": […], "moves": […], "closedOpenings": […]}}}
//
// Files written before automatic openings (no "openings", no "closedOpenings") open with the
// defaults: openings on, none kept closed.

import { SAMPLE } from './state.js';

/** @typedef {import('./pkg/popup.js').GenerateOptions} GenerateOptions */
/** @typedef {import('./state.js').Model} Model */

/**
 * A project file as this page writes it.
 * @typedef {{
 *   format: 'popup-project', version: 1,
 *   model: { sample: true } | { files: { name: string, base64: string }[] },
 *   options: GenerateOptions,
 * }} ProjectFile
 */

/**
 * The bytes in base64 (the standard alphabet, padded).
 * @param {Uint8Array} bytes
 * @returns {string}
 */
export function toBase64(bytes) {
  const b = /** @type {Uint8Array & { toBase64?: () => string }} */ (bytes);
  if (typeof b.toBase64 === 'function') return b.toBase64();
  let s = '';
  for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode.apply(null, /** @type {number[]} */ (/** @type {unknown} */ (bytes.subarray(i, i + 0x8000))));
  return btoa(s);
}

/**
 * The bytes of a base64 text; throws on text that is not base64.
 * @param {string} text
 * @returns {Uint8Array}
 */
export function fromBase64(text) {
  const U8 = /** @type {typeof Uint8Array & { fromBase64?: (text: string) => Uint8Array }} */ (Uint8Array);
  if (typeof U8.fromBase64 === 'function') return U8.fromBase64(text);
  const bin = atob(text);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}

/**
 * The project of a card on screen: its model (the files, or the sample) and its options.
 * @param {{ model: Model, options: GenerateOptions }} shown
 * @returns {ProjectFile}
 */
export function projectOf(shown) {
  const model = shown.model.files
    ? { files: shown.model.files.map((f) => ({ name: f.name, base64: toBase64(new Uint8Array(f.bytes)) })) }
    : { sample: /** @type {const} */ (true) };
  return { format: 'popup-project', version: 1, model, options: shown.options };
}

/**
 * @param {unknown} v
 * @returns {v is Record<string, unknown>}
 */
const isObject = (v) => v !== null && typeof v === 'object' && !Array.isArray(v);

/**
 * Reads a project file; throws an Error saying what is wrong with it. The sample's model is
 * {@link SAMPLE} itself.
 * @param {string} text
 * @returns {{ model: Model, options: GenerateOptions }}
 */
export function readProject(text) {
  let p;
  try {
    p = JSON.parse(text);
  } catch (err) {
    throw new Error(`this is not a Popup project: the file is not JSON (${/** @type {Error} */ (err).message})`);
  }
  if (!isObject(p) || p.format !== 'popup-project') {
    throw new Error('this is not a Popup project: it needs "format": "popup-project"');
  }
  if (p.version !== 1) {
    throw new Error(`project version ${JSON.stringify(p.version)} is not supported: this page reads version 1`);
  }
  if (!isObject(p.model)) {
    throw new Error('the project has no "model": give {"sample": true} or {"files": [{"name", "base64"}]}');
  }
  let model;
  if (p.model.sample === true) {
    model = SAMPLE;
  } else {
    const list = p.model.files;
    if (!Array.isArray(list) || list.length === 0) {
      throw new Error('the project\'s model has no files: give "files": [{"name", "base64"}] or "sample": true');
    }
    const files = list.map((/** @type {unknown} */ f, /** @type {number} */ i) => {
      if (!isObject(f) || typeof f.name !== 'string' || !f.name || typeof f.base64 !== 'string') {
        throw new Error(`model file ${i + 1} of the project needs a "name" and a "base64" string`);
      }
      let bytes;
      try {
        bytes = fromBase64(f.base64);
      } catch {
        throw new Error(`model file "${f.name}" of the project is not valid base64`);
      }
      return { name: /** @type {string} */ (f.name), bytes };
    });
    const main = files.find((f) => /\.(glb|gltf)$/i.test(f.name));
    if (!main) throw new Error(`the project's model files (${files.map((f) => f.name).join(', ')}) hold no .glb or .gltf`);
    model = { name: main.name, files };
  }
  const options = p.options ?? {};
  if (!isObject(options)) throw new Error('the project\'s "options" must be an object');
  const e = options.edits;
  const list = (/** @type {unknown} */ v) => v === undefined || Array.isArray(v);
  if (e !== undefined && (!isObject(e) || !list(e.cutouts) || !list(e.moves) || !list(e.closedOpenings))) {
    throw new Error('the project\'s "options.edits" must be {"cutouts": [...], "moves": [...], "closedOpenings": [...]}');
  }
  for (const key of ['openings', 'supports', 'strictFeature', 'straightCuts', 'outlines', 'fitGrid']) {
    if (options[key] !== undefined && typeof options[key] !== 'boolean') {
      throw new Error(`the project's "options.${key}" must be true or false`);
    }
  }
  if (options.colour !== undefined && typeof options.colour !== 'boolean') {
    throw new Error('the project\'s "options.colour" must be true or false');
  }
  if (options.paper !== undefined && (typeof options.paper !== 'string' || !/^#[0-9a-fA-F]{6}$/.test(options.paper))) {
    throw new Error('the project\'s "options.paper" must be a colour such as "#ffffff"');
  }
  const perf = /** @type {{ dashMm?: unknown, gapMm?: unknown } | null | undefined} */ (options.perforate);
  if (perf != null && (typeof perf !== 'object' || !Number.isFinite(perf.dashMm) || !Number.isFinite(perf.gapMm))) {
    throw new Error('the project\'s "options.perforate" must be null or {"dashMm": 1.5, "gapMm": 1} (mm)');
  }
  if (options.message !== undefined && typeof options.message !== 'string') {
    throw new Error('the project\'s "options.message" must be text');
  }
  return { model, options: /** @type {GenerateOptions} */ (options) };
}
