// @ts-check
// The generator's thread: runs the wasm pipeline so that the page never freezes. The messages
// in and out are described in protocol.js.
//
// `fatal` means this worker cannot be used again (the module failed to load, or the wasm
// trapped); the page then terminates it and starts a new one.

import init, { PlacementModel, cardFile, detectUp, generate, generateSample, modelImages, searchPlacement, searchStep, version } from './pkg/popup.js';
import { decodeImages } from './images.js';

/** @typedef {import('./pkg/popup.js').CardResult} CardResult */
/** @typedef {import('./protocol.js').ToWorker} ToWorker */
/** @typedef {import('./protocol.js').FromWorker} FromWorker */

/** @type {Promise<void> | null} */
let ready = null;
/** The module's memory, once loaded (it only grows: its size is this worker's peak). @type {WebAssembly.Memory | null} */
let memory = null;
/** The size of the wasm memory now, bytes (0 before it is loaded). */
const memoryBytes = () => memory?.buffer.byteLength ?? 0;
/** @type {string | null} */
let broken = null;

/** @param {FromWorker} msg @param {Transferable[]} [transfer] */
const post = (msg, transfer) => (transfer ? self.postMessage(msg, transfer) : self.postMessage(msg));

/** @param {WebAssembly.Module} [module] */
function start(module) {
  if (!ready) {
    const source = module ?? new URL('./pkg/popup_bg.wasm', import.meta.url);
    ready = init({ module_or_path: source }).then(
      (wasm) => {
        memory = wasm.memory;
        post({ type: 'ready', version: version() });
      },
      (err) => {
        broken = `could not load the generator (web/pkg/popup_bg.wasm): ${err?.message ?? err}`;
        post({ type: 'error', id: null, message: broken, kind: 'internal', fatal: true });
      },
    );
  }
  return ready;
}

/**
 * Typed arrays of the result move to the page instead of being copied.
 * @param {CardResult} card
 * @returns {Transferable[]}
 */
function transferables(card) {
  /** @type {ArrayBufferLike[]} */
  const list = [card.ghost.buffer];
  for (const v of Object.values(card.mesh)) if (ArrayBuffer.isView(v)) list.push(v.buffer);
  for (const p of card.patches) for (const ring of p.outline) list.push(ring.buffer);
  return /** @type {Transferable[]} */ ([...new Set(list)]);
}

/** @param {Extract<ToWorker, { type: 'run' }>} msg */
async function run({ id, files, options, detect }) {
  await start();
  if (broken) {
    post({ type: 'error', id, message: broken, kind: 'internal', fatal: true });
    return;
  }
  let lastStage = '';
  let lastPost = 0;
  /** @param {string} stage @param {number} fraction */
  const progress = (stage, fraction) => {
    const now = performance.now();
    if (stage !== lastStage || now - lastPost > 50 || fraction >= 1) {
      lastStage = stage;
      lastPost = now;
      post({ type: 'progress', id, stage, fraction });
    }
  };
  const t0 = performance.now();
  try {
    // A newly opened model's up axis, detected before its first card (a coarse grid).
    const upAxis = detect ? detectUp(files ?? null, options) : undefined;
    if (upAxis) options = { ...options, upAxis };
    // The module has no image decoders: the browser decodes the model's textures first.
    const card = files
      ? generate(files, options, progress, await decodeImages(modelImages(files, options)))
      : generateSample(options, progress);
    post({ type: 'result', id, card, ms: performance.now() - t0, memoryBytes: memoryBytes(), upAxis }, transferables(card));
  } catch (e) {
    failed(id, e);
  }
}

/** @param {Extract<ToWorker, { type: 'search' }>} msg */
async function search({ id, files, options }) {
  await start();
  if (broken) {
    post({ type: 'error', id, message: broken, kind: 'internal', fatal: true });
    return;
  }
  const t0 = performance.now();
  try {
    const found = searchPlacement(files ?? null, options);
    post({ type: 'placement', id, search: found, ms: performance.now() - t0, memoryBytes: memoryBytes() });
  } catch (e) {
    failed(id, e);
  }
}

/**
 * One of a card's files built on download, from the layout this module holds under `key`; a
 * card it no longer holds is made again first (the same options give the same card).
 * @param {Extract<ToWorker, { type: 'file' }>} msg
 */
async function makeFile({ id, key, kind, files, options }) {
  await start();
  if (broken) {
    post({ type: 'error', id, message: broken, kind: 'internal', fatal: true });
    return;
  }
  try {
    let held = key;
    let bytes = held === null ? undefined : cardFile(held, kind);
    if (!bytes || held === null) {
      const card = files
        ? generate(files, options, undefined, await decodeImages(modelImages(files, options)))
        : generateSample(options);
      held = card.cardKey;
      bytes = cardFile(held, kind);
      if (!bytes) throw Object.assign(new Error('the card made again for its file was not held'), { kind: 'internal' });
    }
    post({ type: 'made-file', id, key: held, bytes, memoryBytes: memoryBytes() }, [bytes.buffer]);
  } catch (e) {
    failed(id, e);
  }
}

/** The model of the pool's search this worker last read (`key`: which search's). @type {{ key: number, model: PlacementModel } | null} */
let placementModel = null;

/** The model of search `key`, read from `files` unless this worker has it already. @param {number} key @param {import('./pkg/popup.js').InputFile[] | null | undefined} files @param {import('./pkg/popup.js').GenerateOptions} options */
function modelFor(key, files, options) {
  if (placementModel?.key !== key) {
    placementModel?.model.free();
    placementModel = null;
    placementModel = { key, model: new PlacementModel(files ?? null, options) };
  }
  return placementModel.model;
}

/** One job of the pool's placement search (pool.js): plan, step or grow. @param {Extract<ToWorker, { type: 'plan' | 'step' | 'grow' }>} msg */
async function searchPart(msg) {
  await start();
  if (broken) {
    post({ type: 'error', id: msg.id, message: broken, kind: 'internal', fatal: true });
    return;
  }
  try {
    if (msg.type === 'plan') {
      const plan = modelFor(msg.key, msg.files, msg.options).plan(msg.options);
      post({ type: 'planned', id: msg.id, plan, memoryBytes: memoryBytes() });
    } else if (msg.type === 'step') {
      post({ type: 'stepped', id: msg.id, step: searchStep(msg.plan, msg.rounds), memoryBytes: memoryBytes() });
    } else {
      const candidate = modelFor(msg.key, msg.files, msg.options).grow(msg.options);
      post({ type: 'grown', id: msg.id, candidate, memoryBytes: memoryBytes() });
    }
  } catch (e) {
    failed(msg.id, e);
  }
}

/** Reports a failed job. @param {number} id @param {unknown} e */
function failed(id, e) {
  const err = /** @type {{ message?: string, kind?: string } | null | undefined} */ (e);
  const panic = /** @type {{ __popupPanic?: string }} */ (/** @type {unknown} */ (self)).__popupPanic;
  if (panic || e instanceof WebAssembly.RuntimeError) {
    // A Rust panic or a trap: a bug. The instance is unusable now.
    broken = `internal error: ${panic ?? /** @type {Error} */ (e).message}`;
    post({ type: 'error', id, message: broken, kind: 'internal', fatal: true });
  } else {
    const message = err?.message ?? String(e);
    const kind = err?.kind ?? (e instanceof RangeError ? 'limit' : 'internal');
    post({ type: 'error', id, message, kind, fatal: false, memoryBytes: memoryBytes() });
  }
}

/** The jobs in the order they came: one at a time (a run waits for its images to decode). */
let queue = Promise.resolve();

self.onmessage = (e) => {
  const msg = /** @type {ToWorker | null | undefined} */ (e.data);
  if (msg?.type === 'init') start(msg.module);
  else if (msg?.type === 'run') queue = queue.then(() => run(msg));
  else if (msg?.type === 'search') queue = queue.then(() => search(msg));
  else if (msg?.type === 'file') queue = queue.then(() => makeFile(msg));
  else if (msg?.type === 'plan' || msg?.type === 'step' || msg?.type === 'grow') queue = queue.then(() => searchPart(msg));
};
